// Steps per second of the two CI scenes (single grain, packed bed) at 1, 50, 500 and 5000 grains, each
// beside a hash of the final state (benchmarks/scene/state_hash.h), so that speed and determinism are read
// together. How the states are built: benchmarks/scene/scene_states.h (cut in place from the deposited
// grain / from the bed's compact; settled a few untimed steps; then Simulation::step() is timed).
//
// Every benchmark runs a fixed number of steps (Iterations), so the final state, and its hash, is the same
// in every repetition and every run of the same build: the label "hash=..." must not change between runs
// (tests/scene/bench_state_hash_test.cpp checks the property on a small case). items_per_second = steps/s;
// ms_per_step is the CPU time per step. Counters: grains (at the end), contacts (points in the last step's
// problem), active (points with a normal impulse), gs_sweeps (mean Gauss-Seidel sweeps per step),
// gs_max, unconverged (steps that hit gs_max_iterations), breaks (fractures during the timed steps),
// setup_s (wall time of building and settling the state, not timed), gs_residual (relative impulse change
// of the last sweep of the last step), ns_contact_sweep (CPU ns per contact point per Gauss-Seidel sweep),
// cut_s and settle_s (parts of setup_s).
//
// The 5000-grain cases are named *_Large (one timed step, no settling: about half a minute to a minute of
// CPU per step); leave them out with --benchmark_filter=-Large. GsCap/* varies gs_max_iterations on the
// 50-fragment state to show what a step's cost is made of.
//
// Every family but Converged/* steps with Gauss-Seidel at the scene's sweep cap (pinned in load_ci_scene,
// at 1e-6 for the single grain: the CI single-grain scene itself runs prox_newton at 1e-4). Converged/* are
// the same states (same cut, same settling with Gauss-Seidel) whose timed steps solve with solver.method =
// prox_newton to solver.gs_tolerance = 1e-6 (issue 13's target: converged to 1e-6 at no more than 30 ms a
// step at 500 fragments). Counters as above, and newton (mean Newton
// iterations per step) and max_residual (the largest fc3d_error of a timed step): unconverged = 0 and
// max_residual <= 1e-6 say the figure is for converged steps.
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "benchmarks/scene/scene_states.h"
#include "benchmarks/scene/state_hash.h"

namespace {

using namespace crush;
using namespace crush::bench;

struct Case {
  SceneKind kind;
  int grains;
  int settle_steps;  // untimed, after the state is built
  int steps;         // timed (fixed: the hash must not depend on the benchmark's iteration estimate)
  int gs_cap = -1;   // > 0: solver.gs_max_iterations instead of the scene's (GsCap family)
  bool converged = false;  // Converged family: prox_newton to 1e-6 in the timed steps
};

constexpr double kConvergedTolerance = 1e-6;

// Fewer steps for more grains, to keep each default run short.
const std::vector<Case> kCases = {
    {SceneKind::kSingleGrain, 1, 20, 400},   {SceneKind::kSingleGrain, 50, 5, 40},
    {SceneKind::kSingleGrain, 500, 2, 8},    {SceneKind::kSingleGrain, 5000, 0, 1},
    {SceneKind::kPackedBed, 1, 20, 400},     {SceneKind::kPackedBed, 50, 3, 16},
    {SceneKind::kPackedBed, 500, 1, 4},      {SceneKind::kPackedBed, 5000, 0, 1},
};

// What limits a step when Gauss-Seidel runs to its cap: the same 50-fragment single-grain state with
// gs_max_iterations 50, 100, 200 and the scene's 500 (ms_per_step should scale with gs_sweeps; gs_residual
// says how far from solver.gs_tolerance each cap stops).
const std::vector<int> kGsCaps = {50, 100, 200, 500};

void run_case(benchmark::State& state, const Case& c) {
  BenchState bs = make_bench_state(c.kind, c.grains, c.settle_steps, [&c](Scene& s) {
    if (c.gs_cap > 0) s.solver.gs_max_iterations = c.gs_cap;
  });
  if (!bs.sim) {
    state.SkipWithError(bs.why.c_str());
    return;
  }
  if (c.converged) {
    // Only the timed steps change method: the state is the one the GS cases time.
    WorldParams& p = bs.sim->mutable_world().mutable_params();
    p.solver_method = FrictionMethod::kProxNewton;
    p.gs_tolerance = kConvergedTolerance;
  }
  StepTotals t;
  ThreadCpuTimer cpu;
  for (auto _ : state) t.add(bs.sim->step());
  cpu.stop();
  if (c.converged && bs.sim->world().params().solver_method != FrictionMethod::kProxNewton) {
    state.SkipWithError("a phase change during the timed steps reset the solver settings");
    return;
  }
  if (is_stopped(bs.sim->status())) {
    // A stop criterion would make the remaining steps no-ops: the figure would be wrong.
    state.SkipWithError((std::string("the run stopped during the timed steps: ") + to_string(bs.sim->status())).c_str());
    return;
  }
  const double n = static_cast<double>(t.steps);
  state.SetItemsProcessed(state.iterations());
  state.counters["ms_per_step"] = cpu.ms_per(t.steps);
  state.counters["grains"] = static_cast<double>(bs.sim->world().bodies().size());
  state.counters["contacts"] = t.last_contacts;
  state.counters["active"] = t.last_active;
  state.counters["gs_sweeps"] = n > 0 ? static_cast<double>(t.gs_sweeps) / n : 0.0;
  state.counters["gs_max"] = t.max_sweeps;
  state.counters["unconverged"] = static_cast<double>(t.unconverged);
  state.counters["newton"] = n > 0 ? static_cast<double>(t.newton) / n : 0.0;
  state.counters["max_residual"] = t.max_residual;
  state.counters["breaks"] = static_cast<double>(t.breaks);
  state.counters["gs_residual"] = t.last_residual;
  // CPU ns per contact point per sweep: with gs_sweeps at the cap, ms_per_step ~ cap x contacts x this.
  state.counters["ns_contact_sweep"] = t.contact_sweeps > 0 ? 1e6 * cpu.ms_per(t.steps) * n / t.contact_sweeps : 0.0;
  state.counters["setup_s"] = bs.setup_s;
  state.counters["cut_s"] = bs.cut_s;
  state.counters["settle_s"] = bs.settle_s;
  state.SetLabel("hash=" + hash_hex(hash_world(bs.sim->world())));
}

const bool kRegistered = [] {
  for (const Case& c : kCases) {
    std::string name = c.kind == SceneKind::kSingleGrain ? "SingleGrainCI" : "PackedBedCI";
    if (c.grains >= 5000) name += "_Large";
    name += "/grains:" + std::to_string(c.grains);  // Iterations() appends "/iterations:<steps>"
    benchmark::RegisterBenchmark(name.c_str(), [c](benchmark::State& s) { run_case(s, c); })
        ->Iterations(c.steps)
        ->Unit(benchmark::kMillisecond);
  }
  for (const Case& g : kCases) {
    if (g.grains >= 5000) continue;
    Case c = g;
    c.converged = true;
    const std::string name = std::string("Converged/") + (c.kind == SceneKind::kSingleGrain ? "SingleGrainCI" : "PackedBedCI") +
                             "/grains:" + std::to_string(c.grains);
    benchmark::RegisterBenchmark(name.c_str(), [c](benchmark::State& s) { run_case(s, c); })
        ->Iterations(c.steps)
        ->Unit(benchmark::kMillisecond);
  }
  for (int cap : kGsCaps) {
    const Case c{SceneKind::kSingleGrain, 50, 5, 40, cap};
    benchmark::RegisterBenchmark(("GsCap/grains:50/cap:" + std::to_string(cap)).c_str(),
                                 [c](benchmark::State& s) { run_case(s, c); })
        ->Iterations(c.steps)
        ->Unit(benchmark::kMillisecond);
  }
  return true;
}();

}  // namespace
