// "A scene turns on only what it uses; what is off costs nothing" (issue 5), measured: each feature off
// against the same feature on but never acting, on the same state, in the same run. Compare the medians
// of a pair (benchmarks/scene/summarize.py prints the ratios from --benchmark_format=json output).
//
//  Breakage/<grains>/off|never    single-grain CI state (scene_states.h): breakage.enabled = false against
//                                 rule "never" (grain stress of every loaded grain each step, no split).
//  Cylinder/<grains>/absent|scene|far  container.cylinder = false, the scene's 0.125 m wall (7 cm clear of
//                                 the grain), and a 100 m wall.
//  PairSearch/<grains>/broad|brute    sweep-and-prune against all pairs for a handful of fragments.
//  RunnerOutputs/steps:K/off|idle_snapshots|idle_all   whole `crushbench run`s (io::run_scene,
//                                 single_grain_ci, no deposition, K steps) with snapshots off, snapshots on
//                                 at triggers never reached (h = 1 um, F = 1e12 N), and also VTK frames and
//                                 checkpoints every 10^9 steps. All write the same timeseries, final
//                                 snapshot (observers) and summary. Cylinder and PairSearch run with
//                                 breakage off, so that every variant follows the same trajectory.
//
// The Simulation-level pairs run a fixed number of steps, so their "hash=" labels are reproducible; a pair
// whose feature never acts must also give the same hash in both variants (same trajectory), which the
// labels show.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <functional>
#include <iomanip>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "app/io/runner.h"
#include "benchmarks/scene/scene_states.h"
#include "benchmarks/scene/state_hash.h"

namespace {

using namespace crush;
using namespace crush::bench;

void timed_steps(benchmark::State& state, BenchState& bs) {
  if (!bs.sim) {
    state.SkipWithError(bs.why.c_str());
    return;
  }
  StepTotals t;
  ThreadCpuTimer cpu;
  for (auto _ : state) t.add(bs.sim->step());
  cpu.stop();
  if (is_stopped(bs.sim->status())) {
    state.SkipWithError((std::string("stopped during the timed steps: ") + to_string(bs.sim->status())).c_str());
    return;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["ms_per_step"] = cpu.ms_per(t.steps);
  state.counters["grains"] = static_cast<double>(bs.sim->world().bodies().size());
  state.counters["contacts"] = t.last_contacts;
  state.counters["gs_sweeps"] = t.steps > 0 ? static_cast<double>(t.gs_sweeps) / static_cast<double>(t.steps) : 0.0;
  state.counters["breaks"] = static_cast<double>(t.breaks);
  state.SetLabel("hash=" + hash_hex(hash_world(bs.sim->world())));
}

int steps_for(int grains) { return grains <= 1 ? 2000 : grains <= 16 ? 500 : 100; }
constexpr int kSettleSteps = 10;

void register_pair(const std::string& family, int grains, const std::vector<std::string>& variants,
                   const std::function<void(Scene&, int)>& tweak) {
  for (std::size_t v = 0; v < variants.size(); ++v) {
    const std::string name = family + "/grains:" + std::to_string(grains) + "/" + variants[v];
    const int variant = static_cast<int>(v);
    benchmark::RegisterBenchmark(name.c_str(), [grains, variant, tweak](benchmark::State& s) {
      BenchState bs = make_bench_state(SceneKind::kSingleGrain, grains, kSettleSteps,
                                       [&](Scene& sc) { tweak(sc, variant); });
      timed_steps(s, bs);
    })->Iterations(steps_for(grains))->Unit(benchmark::kMicrosecond);
  }
}

// Whole runs of the CI single-grain scene through the runner. A run has per-run costs (build, output
// folder, final snapshot, summary; with VTK or checkpoints on, also one final frame and one checkpoint at
// the end, even when never triggered during the run) and per-step costs. Each variant runs at two step
// counts; the per-step cost of a variant is the slope (t(6000) - t(2000)) / 4000 (summarize.py).
enum class Outputs : int { kOff = 0, kIdleSnapshots, kIdleAll };

// A double as text that reads back to the same bits (a scene override's value).
std::string exact_text(double x) {
  std::ostringstream t;
  t << std::setprecision(17) << x;
  return t.str();
}

void runner_outputs(benchmark::State& state, Outputs outputs, int steps) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() /
                       ("bench_scene_" + std::to_string(::getpid()) + "_" + std::to_string(static_cast<int>(outputs)));
  io::RunOptions o;
  o.scene_path = std::string(CRUSHBENCH_SOURCE_DIR) + "/data/scenes/single_grain_ci.toml";
  o.out_dir = dir.string();
  o.quiet = true;
  o.overrides = {"deposition.enabled=false", "time.max_steps=" + std::to_string(steps), "output.timeseries_every=100",
                 "output.vtk_every=0", "output.checkpoint_every=0",
                 // the pinned solve of load_ci_scene (scene_states.h), as overrides of the scene file
                 "solver.method=\"gauss_seidel\"", "solver.gs_tolerance=" + exact_text(kPinnedSingleGrainTolerance)};
  if (outputs == Outputs::kOff) {
    o.overrides.insert(o.overrides.end(), {"output.snapshot_h_m=[]", "output.snapshot_force_N=[]"});
  } else {
    // Never reached: the plate stops at stop.h_m = 1 cm, and the force stays far below 1e12 N.
    o.overrides.insert(o.overrides.end(), {"output.snapshot_h_m=[1e-6]", "output.snapshot_force_N=[1e12]"});
  }
  if (outputs == Outputs::kIdleAll)
    o.overrides.insert(o.overrides.end(), {"output.vtk_every=1000000000", "output.checkpoint_every=1000000000"});
  int code = 0;
  ThreadCpuTimer cpu;
  for (auto _ : state) {
    try {
      code = io::run_scene(o);
    } catch (const std::exception& e) {
      state.SkipWithError(e.what());
      break;
    }
    if (code != 0) {
      state.SkipWithError(("run_scene exit code " + std::to_string(code)).c_str());
      break;
    }
  }
  cpu.stop();
  std::error_code ec;
  fs::remove_all(dir, ec);
  const std::int64_t total = static_cast<std::int64_t>(state.iterations()) * steps;
  state.SetItemsProcessed(total);
  state.counters["ms_per_step"] = cpu.ms_per(total);  // per-run costs included (see above)
  state.counters["run_steps"] = steps;
}

const bool kRegistered = [] {
  for (int g : {1, 50})
    register_pair("Breakage", g, {"off", "never"}, [](Scene& s, int v) {
      s.breakage.enabled = v == 1;
      s.breakage.rule = "never";
    });
  for (int g : {1, 50})
    register_pair("Cylinder", g, {"absent", "scene", "far"}, [](Scene& s, int v) {
      s.breakage.enabled = false;  // a grain that breaks sends fragments to the wall: a different run
      s.container.cylinder = v != 0;
      if (v == 2) s.container.cylinder_radius_m = 100.0;
    });
  for (int g : {2, 4, 8, 16, 50})
    register_pair("PairSearch", g, {"broad", "brute"}, [](Scene& s, int v) {
      s.breakage.enabled = false;
      s.solver.brute_force_pairs = v == 1;
    });
  for (int steps : {2000, 6000})
    for (const auto& [name, outputs] : {std::pair<const char*, Outputs>{"off", Outputs::kOff},
                                        {"idle_snapshots", Outputs::kIdleSnapshots},
                                        {"idle_all", Outputs::kIdleAll}}) {
      const Outputs out = outputs;
      benchmark::RegisterBenchmark(("RunnerOutputs/steps:" + std::to_string(steps) + "/" + name).c_str(),
                                   [out, steps](benchmark::State& s) { runner_outputs(s, out, steps); })
          ->Unit(benchmark::kMillisecond);
    }
  return true;
}();

}  // namespace
