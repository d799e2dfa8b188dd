// The body form's sparse LUs (FrictionSolverOptions::body_factorisation) on the problems of bench_scene's
// Converged/* steps, paired. The state is built as Converged/* builds it (scene_states.h), the timed steps of
// that case are taken with prox Newton to 1e-6, and World::set_solve_observer keeps every problem those steps
// solve with its warm start and options. Each benchmark then solves all of them again, from the same warm
// starts, with the factorisation forced to KLU, to the supernodal SparseLU, to UMFPACK, or left to kAuto (AMD's
// flop count per row against FrictionSolverOptions::umfpack_flops_per_row). The problems are the same for all,
// so the ratio of their times is the factorisation's (and of the Newton paths it takes, which rounding can
// change).
//
// Counters: ms_per_solve (CPU), solves, newton (mean per solve), supernodal and umfpack (mean factorisations
// of each per solve), unconverged, max_error, contacts (mean points per problem).
//   build/bench_scene --benchmark_filter='^Factorisation/' --benchmark_format=json
#include <benchmark/benchmark.h>

#include <algorithm>
#include <map>
#include <string>
#include <vector>

#include "benchmarks/captured_solves.h"
#include "benchmarks/scene/scene_states.h"
#include "solver/dynamics/friction_solver.h"

namespace {

using namespace crush;
using namespace crush::bench;

struct FactorCase {
  SceneKind kind;
  int grains, settle_steps, steps;   // as the Converged/* case of bench_scene_steps.cpp
};

const std::vector<FactorCase> kFactorCases = {
    {SceneKind::kSingleGrain, 500, 2, 8}, {SceneKind::kSingleGrain, 50, 5, 40}, {SceneKind::kPackedBed, 50, 3, 16}};

// The captured problems of a case (built once per process), or the reason they could not be.
struct CaptureSet {
  std::vector<CapturedSolve> solves;
  std::string why;
};

const CaptureSet& captured(const FactorCase& c) {
  static std::map<std::pair<int, int>, CaptureSet> cache;
  const auto key = std::make_pair(static_cast<int>(c.kind), c.grains);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  CaptureSet& set = cache[key];
  BenchState bs = make_bench_state(c.kind, c.grains, c.settle_steps);
  if (!bs.sim) {
    set.why = bs.why;
    return set;
  }
  WorldParams& p = bs.sim->mutable_world().mutable_params();
  p.solver_method = FrictionMethod::kProxNewton;
  p.gs_tolerance = 1e-6;
  bs.sim->mutable_world().set_solve_observer(capture_into(set.solves));
  for (int s = 0; s < c.steps && !is_stopped(bs.sim->status()); ++s) bs.sim->step();
  bs.sim->mutable_world().set_solve_observer(nullptr);
  if (set.solves.empty()) set.why = "no solves in the timed steps";
  return set;
}

void run_factorisation(benchmark::State& state, const FactorCase& c, BodyFactorisation f) {
  const CaptureSet& set = captured(c);
  if (!set.why.empty()) {
    state.SkipWithError(set.why.c_str());
    return;
  }
  ResolveTotals t;
  ThreadCpuTimer cpu;
  for (auto _ : state) resolve_all(set.solves, f, t);
  cpu.stop();
  const double n = static_cast<double>(state.iterations()) * static_cast<double>(set.solves.size());
  state.counters["ms_per_solve"] = cpu.ms_per(static_cast<std::int64_t>(n));
  state.counters["solves"] = static_cast<double>(set.solves.size());
  state.counters["newton"] = static_cast<double>(t.newton) / n;
  state.counters["supernodal"] = static_cast<double>(t.supernodal) / n;
  state.counters["umfpack"] = static_cast<double>(t.umfpack) / n;
  state.counters["unconverged"] = static_cast<double>(t.unconverged);
  state.counters["max_error"] = t.max_error;
  state.counters["contacts"] = static_cast<double>(t.contacts) / n;
}

const bool kRegistered = [] {
  const std::pair<const char*, BodyFactorisation> kinds[] = {
      {"klu", BodyFactorisation::kKlu}, {"supernodal", BodyFactorisation::kSupernodal}, {"auto", BodyFactorisation::kAuto},
      {"umfpack", BodyFactorisation::kUmfpack}};
  for (const FactorCase& c : kFactorCases)
    for (const auto& [label, f] : kinds) {
      const std::string name = std::string("Factorisation/") + (c.kind == SceneKind::kSingleGrain ? "SingleGrainCI" : "PackedBedCI") +
                               "/grains:" + std::to_string(c.grains) + "/" + label;
      benchmark::RegisterBenchmark(name.c_str(), [c, f = f](benchmark::State& s) { run_factorisation(s, c, f); })
          ->Iterations(1)
          ->Unit(benchmark::kMillisecond);
    }
  return true;
}();

}  // namespace
