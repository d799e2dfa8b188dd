// Coloured Gauss-Seidel (SweepOrder::kColoured, friction_contact.h) against the serial orders, on the
// body form of our exported packed-bed problems (data/fclib/) and on a scene step. Wall time (the coloured
// sweeps run on threads), so compare medians of repetitions and ratios within one run (this machine is
// shared and noisy); benchmarks/results/vm/coloured_gs/README.md has the command and the figures.
//
//   BM_GsSweeps/<problem>/<order>/threads:<t>   a solve of exactly kFixedSweeps sweeps from r = 0
//       (tolerance 0): the cost of a sweep. Counters: contacts, colours, overflow (contacts of hub bodies,
//       solved serially), s_contact_sweep (wall seconds per contact per sweep), error (fc3d_error after the
//       sweeps: the orders do not reach the same iterate).
//   BM_GsSweepsToTolerance/<problem>/<order>/tol:<1e-4|1e-6>   sweeps from r = 0 to the tolerance (cap
//       kToleranceCap; converged = 0 says the cap was hit), on one thread (the sweeps are the same on any).
//   BM_GsSceneStep/<scene>/grains:<n>/<order>/threads:<t>   Simulation::step() of the bench_scene state
//       (benchmarks/scene/scene_states.h; settled with the scene's symmetric order, then the timed steps
//       use the order and threads named). Counters as bench_scene's (gs_sweeps, unconverged, contacts);
//       the label is the state hash after the timed steps (equal for threads 1 and 2 of one order).
#include <benchmark/benchmark.h>

#include <chrono>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "benchmarks/scene/scene_states.h"
#include "benchmarks/scene/state_hash.h"
#include "reference/fclib_io.h"
#include "solver/dynamics/contact_colouring.h"
#include "solver/dynamics/friction_solver.h"

namespace crush {
namespace {

constexpr int kFixedSweeps = 50;
constexpr int kToleranceCap = 20000;

struct Problem {
  const char* name;
  const char* file;
};
const std::vector<Problem> kProblems = {
    {"ci_step7300", "packed_bed_ci_step7300.hdf5"},          // the fragmented CI bed
    {"bed100_deposited", "packed_bed_100_deposited_step4617.hdf5"},   // a deposited 100-grain bed
};

const FclibFile& load(const std::string& file) {
  static std::map<std::string, std::unique_ptr<FclibFile>> cache;
  auto& slot = cache[file];
  if (!slot) slot = std::make_unique<FclibFile>(read_fclib(std::string(CRUSHBENCH_SOURCE_DIR) + "/data/fclib/" + file));
  return *slot;
}

struct Variant {
  const char* name;
  SweepOrder order;
  int threads;
  int hub_degree = kColouringHubDegree;
};
// coloured_hub0: every contact in the overflow set, i.e. the symmetric order (the same iterates, bit for bit)
// run by the coloured code: its cost over symmetric/threads:1 is the coloured machinery's own.
const std::vector<Variant> kVariants = {{"symmetric", SweepOrder::kSymmetric, 1},
                                        {"forward", SweepOrder::kForward, 1},
                                        {"coloured", SweepOrder::kColoured, 1},
                                        {"coloured", SweepOrder::kColoured, 2},
                                        {"coloured_hub0", SweepOrder::kColoured, 1, 0}};

bool usable(benchmark::State& state, const FclibFile& f) {
  if (f.status != FclibStatus::kOk || f.problem.body_form.empty()) {
    state.SkipWithError("cannot read the problem with its body form");
    return false;
  }
  return true;
}

void BM_GsSweeps(benchmark::State& state, const std::string& file, Variant v) {
  const FclibFile& f = load(file);
  if (!usable(state, f)) return;
  GaussSeidelOptions o;   // solve_gauss_seidel: what solve_friction_contact runs for Gauss-Seidel
  o.order = v.order;
  o.threads = v.threads;
  o.colouring_hub_degree = v.hub_degree;
  o.tolerance = 0.0;
  o.max_sweeps = kFixedSweeps;
  Eigen::VectorXd r, u;
  GaussSeidelResult res;
  for (auto _ : state) {
    res = solve_gauss_seidel(f.problem, o, r, u);
    benchmark::DoNotOptimize(r.data());
  }
  const ContactColouring col = colour_contacts(f.problem.body_form, f.problem.contacts, v.hub_degree);
  state.counters["contacts"] = f.problem.contacts;
  state.counters["bodies"] = f.problem.body_form.bodies;
  state.counters["colours"] = col.colours();
  state.counters["overflow"] = static_cast<double>(col.overflow.size());
  int hubs = 0;
  for (char h : col.hub) hubs += h ? 1 : 0;
  state.counters["hubs"] = hubs;   // bodies with more than the hub degree's contacts
  // Contacts in colours large enough to be split over threads (kMinParallelColourSize, 64), and those
  // colours: the rest of a sweep runs on one thread.
  int split = 0, split_colours = 0;
  for (int k = 0; k < col.colours(); ++k)
    if (col.colour_size(k) >= 64) {
      split += col.colour_size(k);
      ++split_colours;
    }
  state.counters["split_contacts"] = split;
  state.counters["split_colours"] = split_colours;
  state.counters["largest_colour"] = col.colours() > 0 ? col.colour_size(0) : 0;
  state.counters["sweeps"] = res.sweeps;
  state.counters["error"] = res.error;
  // Wall seconds per contact per sweep (real time: the benchmarks use UseRealTime).
  state.counters["s_contact_sweep"] = benchmark::Counter(static_cast<double>(res.sweeps) * f.problem.contacts,
                                                        benchmark::Counter::kIsIterationInvariantRate |
                                                            benchmark::Counter::kInvert);
}

void BM_GsSweepsToTolerance(benchmark::State& state, const std::string& file, SweepOrder order, double tolerance) {
  const FclibFile& f = load(file);
  if (!usable(state, f)) return;
  FrictionSolverOptions o;
  o.order = order;
  o.threads = 1;   // the sweep count is the same for any thread count (tests/dynamics/coloured_gauss_seidel_test.cpp)
  o.tolerance = tolerance;
  o.max_sweeps = kToleranceCap;
  Eigen::VectorXd r, u;
  FrictionSolverResult res;
  for (auto _ : state) {
    res = solve_friction_contact(f.problem, o, r, u);
    benchmark::DoNotOptimize(r.data());
  }
  state.counters["contacts"] = f.problem.contacts;
  state.counters["sweeps"] = res.sweeps;
  state.counters["error"] = res.error;
  state.counters["converged"] = res.status == FrictionSolveStatus::kConverged ? 1 : 0;
}

void BM_GsSceneStep(benchmark::State& state, bench::SceneKind kind, int grains, int settle, Variant v) {
  bench::BenchState bs = bench::make_bench_state(kind, grains, settle);
  if (!bs.sim) {
    state.SkipWithError(bs.why.c_str());
    return;
  }
  WorldParams& p = bs.sim->mutable_world().mutable_params();
  p.gs_order = v.order;
  p.threads = v.threads;
  bench::StepTotals t;
  for (auto _ : state) t.add(bs.sim->step());
  if (is_stopped(bs.sim->status())) {
    state.SkipWithError("the run stopped during the timed steps");
    return;
  }
  if (bs.sim->world().params().gs_order != v.order || bs.sim->world().params().threads != v.threads) {
    state.SkipWithError("a phase change during the timed steps reset the solver settings");
    return;
  }
  const double n = static_cast<double>(t.steps);
  state.counters["contacts"] = t.last_contacts;
  state.counters["gs_sweeps"] = n > 0 ? static_cast<double>(t.gs_sweeps) / n : 0.0;
  state.counters["unconverged"] = static_cast<double>(t.unconverged);
  state.counters["max_residual"] = t.max_residual;
  state.counters["setup_s"] = bs.setup_s;
  state.SetLabel("hash=" + bench::hash_hex(bench::hash_world(bs.sim->world())));
}

const bool kRegistered = [] {
  for (const Problem& pr : kProblems) {
    for (const Variant& v : kVariants) {
      const std::string name = std::string("BM_GsSweeps/") + pr.name + "/" + v.name + "/threads:" + std::to_string(v.threads);
      benchmark::RegisterBenchmark(name.c_str(), BM_GsSweeps, std::string(pr.file), v)
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime()
          ->MeasureProcessCPUTime();
    }
  }
  for (const Problem& pr : kProblems)
    for (double tol : {1e-4, 1e-6})
      for (const Variant& v : {kVariants[0], kVariants[1], kVariants[2]}) {
        const std::string name = std::string("BM_GsSweepsToTolerance/") + pr.name + "/" + v.name + "/tol:" +
                                 (tol == 1e-4 ? "1e-4" : "1e-6");
        benchmark::RegisterBenchmark(name.c_str(), BM_GsSweepsToTolerance, std::string(pr.file), v.order, tol)
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime()
            ->Iterations(1);
      }
  struct SceneCase {
    const char* name;
    bench::SceneKind kind;
    int grains, settle, steps;
  };
  for (const SceneCase& sc : {SceneCase{"SingleGrainCI", bench::SceneKind::kSingleGrain, 500, 2, 4},
                              SceneCase{"PackedBedCI", bench::SceneKind::kPackedBed, 500, 1, 4}})
    for (const Variant& v : {kVariants[0], kVariants[2], kVariants[3]}) {
      const std::string name = std::string("BM_GsSceneStep/") + sc.name + "/grains:" + std::to_string(sc.grains) + "/" +
                               v.name + "/threads:" + std::to_string(v.threads);
      benchmark::RegisterBenchmark(name.c_str(), BM_GsSceneStep, sc.kind, sc.grains, sc.settle, v)
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime()
          ->Iterations(sc.steps);
    }
  return true;
}();

}  // namespace
}  // namespace crush
