// One full NSCD step in a deposited packing of N grains (contact detection + Gauss-Seidel + update), the
// cost per contact per Gauss-Seidel sweep inside the world, and sweeps to tolerance against the
// packing's coordination number.
//
// The packing: N random 20-vertex hulls of 1 cm (size_m 5 mm) poured into a cylinder whose radius grows
// as sqrt(N) (about five grain layers at every N), deposited under gravity with the pour's own cheap
// settings (deposition.dt 5e-4 s, Gauss-Seidel 1e-3 with at most 100 sweeps: the pour is not measured;
// README, "Choices the paper leaves open", the Gauss-Seidel entry), until the mean kinetic energy per grain is below 1e-7 J or the
// deposition time limit (1 s; 0.3 s for N = 10 000: the counter ke_per_grain says how far it settled). The
// 10 000-grain pour meets the energy criterion before its limit (at 0.239 s, 478 pour steps, ~46 000 points;
// about 3 minutes here, up to ~0.8 s a pour step near the end), so all three packings are deposited alike.
// Built once per N and reused by every benchmark and repetition.
//
// The measured steps use the packed bed's loading settings: dt 5e-5 s, tolerance 1e-6 relative, at most
// 1000 sweeps, warm start on. Counters: contacts (points), coordination (mean grain-grain contacting
// neighbours per grain), gs_sweeps (mean per step), not_converged (fraction of steps at the cap).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>

#include "benchmarks/captured_solves.h"
#include "solver/dynamics/friction_solver.h"
#include "solver/scene/simulation.h"

namespace {

using namespace crush;

struct Packing {
  std::unique_ptr<World> world;
  double setup_s = 0.0;
  double ke_per_grain = 0.0;
  bool ok = false;
};

Packing& packing(int n) {
  static std::map<int, Packing> cache;
  auto it = cache.find(n);
  if (it != cache.end()) return it->second;
  Packing& p = cache[n];
  Scene s;
  s.grain.vertices = 20;
  s.grain.size_m = 0.005;
  s.grain.count = n;
  s.grain.placement = Placement::kRandom;
  s.container.cylinder_radius_m = 0.0045 * std::sqrt(static_cast<double>(n) / 5.0) + 0.01;
  s.solver.friction = 0.4;
  s.solver.gs_tolerance = 1e-6;
  s.solver.gs_max_iterations = 1000;
  s.time.dt = 5e-5;
  s.deposition.enabled = true;
  s.deposition.dt = 5e-4;
  s.deposition.gs_tolerance = 1e-3;
  s.deposition.gs_max_iterations = 100;
  s.deposition.kinetic_energy_per_grain = 1e-7;
  s.deposition.settle_steps = 20;
  s.deposition.max_time = n >= 10000 ? 0.3 : 1.0;
  const auto t0 = std::chrono::steady_clock::now();
  BuildResult built = Simulation::build(s);
  if (!built.ok()) return p;
  std::unique_ptr<Simulation> sim = std::move(built.simulation);
  while (sim->phase() == Phase::kDeposition) {
    if (sim->step().stats.status == StepStatus::kNonFiniteState) return p;
  }
  p.setup_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  p.world = std::make_unique<World>(sim->world());  // now at the loading settings (dt 5e-5, 1e-6, 1000)
  p.ke_per_grain = p.world->kinetic_energy() / n;
  p.ok = true;
  return p;
}

double coordination(const World& w) {
  std::set<std::pair<int, int>> pairs;
  for (const Contact& c : w.contacts())
    if (!is_wall(c.a) && c.impulse.x() > 0.0) pairs.emplace(c.a, c.b);
  return 2.0 * static_cast<double>(pairs.size()) / static_cast<double>(std::max<std::size_t>(1, w.bodies().size()));
}

// The timed steps of a packing's world at the loading settings, with `method` solving them; its counters.
// The first step at the loading settings is taken outside the timing by `warmup` (the timed method unless
// given).
void deposited_packing_steps(benchmark::State& state, FrictionMethod method,
                             std::optional<FrictionMethod> warmup = std::nullopt) {
  const int n = static_cast<int>(state.range(0));
  Packing& p = packing(n);
  if (!p.ok) {
    state.SkipWithError("packing build failed");
    return;
  }
  World w = *p.world;
  w.mutable_params().solver_method = warmup.value_or(method);
  w.step();  // first step at the loading settings outside the timing (warm start from the pour)
  w.mutable_params().solver_method = method;
  double sweeps = 0.0, newton = 0.0, capped = 0.0, contacts = 0.0, residual = 0.0;
  for (auto _ : state) {
    const StepStats st = w.step();
    sweeps += st.iterations;
    newton += st.newton_iterations;
    capped += st.status == StepStatus::kNotConverged ? 1.0 : 0.0;
    contacts += st.contacts;
    residual = std::max(residual, st.residual);
  }
  const double it = static_cast<double>(state.iterations());
  state.SetItemsProcessed(state.iterations());  // items/s = steps/s
  state.counters["grains"] = n;
  state.counters["contacts"] = contacts / it;
  state.counters["gs_sweeps"] = sweeps / it;
  if (method == FrictionMethod::kProxNewton) state.counters["newton"] = newton / it;
  state.counters["not_converged"] = capped / it;
  if (warmup) state.counters["max_residual"] = residual;
  state.counters["coordination"] = coordination(w);
  state.counters["ke_per_grain_J"] = p.ke_per_grain;
  state.counters["setup_s"] = p.setup_s;
}

void BM_DepositedPackingStep(benchmark::State& state) { deposited_packing_steps(state, FrictionMethod::kGaussSeidel); }
BENCHMARK(BM_DepositedPackingStep)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond)->Iterations(3);

// The same step converged: solver.method = prox_newton at the same 1e-6 (Gauss-Seidel warm-up, then
// proximal Newton steps, at most 200 Newton iterations a step, the scene default), from the same state. The
// cost per step against the point count that issue 13 asks for (~5 x 10^2 and ~5 x 10^3 points here; the
// 10 000-grain packing, ~5 x 10^4 points, in BM_DepositedPackingStepConvergedOnce below). Counters as above,
// plus newton (Newton iterations per step; gs_sweeps are the warm-up's).
void BM_DepositedPackingStepConverged(benchmark::State& state) {
  deposited_packing_steps(state, FrictionMethod::kProxNewton);
}
BENCHMARK(BM_DepositedPackingStepConverged)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond)->Iterations(3);

// The converged step at 10 000 grains (~4.6 x 10^4 points), capped to what a run on this machine allows: a
// Newton iteration there costs 6 s CPU on average (its first ones ~14 s) and a step runs into the
// 200-Newton cap, so the three timed steps and the untimed one of BM_DepositedPackingStepConverged would
// take hours. One timed prox_newton step (the scene's 200-Newton cap) after an untimed first step by
// Gauss-Seidel (1e-6, 1000 sweeps), so that it starts from the state of BM_DepositedPackingStep's first
// timed step; 100 and 1000 grains beside it for comparison. A step at the Newton cap counts in
// not_converged; max_residual is its fc3d_error.
void BM_DepositedPackingStepConvergedOnce(benchmark::State& state) {
  deposited_packing_steps(state, FrictionMethod::kProxNewton, FrictionMethod::kGaussSeidel);
}
BENCHMARK(BM_DepositedPackingStepConvergedOnce)
    ->Arg(100)
    ->Arg(1000)
    ->Arg(10000)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

// The problems of the first `steps` prox Newton steps at the loading settings of the n-grain packing, with their
// warm starts and options (built once per run).
const std::vector<bench::CapturedSolve>* captured_steps(int n, int steps) {
  static std::map<std::pair<int, int>, std::vector<bench::CapturedSolve>> cache;
  Packing& p = packing(n);
  if (!p.ok) return nullptr;
  auto it = cache.find({n, steps});
  if (it == cache.end()) {
    std::vector<bench::CapturedSolve> solves;
    World w = *p.world;
    w.mutable_params().solver_method = FrictionMethod::kProxNewton;
    w.set_solve_observer(bench::capture_into(solves));
    for (int step = 0; step < steps; ++step) w.step();
    it = cache.emplace(std::make_pair(n, steps), std::move(solves)).first;
  }
  return &it->second;
}

// The counters both paired benchmarks report: solves, newton (mean per solve), unconverged, contacts (mean
// points); returns the number of solves the means divide by.
double resolve_counters(benchmark::State& state, const bench::ResolveTotals& t, std::size_t captured) {
  const double solves = static_cast<double>(state.iterations()) * static_cast<double>(captured);
  state.counters["solves"] = static_cast<double>(captured);
  state.counters["newton"] = static_cast<double>(t.newton) / solves;
  state.counters["unconverged"] = static_cast<double>(t.unconverged);
  state.counters["contacts"] = static_cast<double>(t.contacts) / solves;
  return solves;
}

// The body form's sparse LUs (FrictionSolverOptions::body_factorisation) on a packing's converged steps,
// paired: the problems of BM_DepositedPackingStepConverged's steps (prox Newton at 1e-6: the untimed first
// step and the three timed ones, captured once per N by World::set_solve_observer with their warm starts and
// options) are each solved again with the LU forced to KLU (range(1) = 1), to the supernodal SparseLU (2), to
// UMFPACK (3), or left to kAuto (0; by AMD's flop count per row, FrictionSolverOptions::umfpack_flops_per_row).
// CPU time per solve; counters: solves, newton (mean per solve), supernodal and umfpack (mean factorisations
// of each per solve), unconverged, contacts (mean points).
void BM_DepositedPackingFactorisation(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const std::vector<bench::CapturedSolve>* captured = captured_steps(n, 4);
  if (!captured) {
    state.SkipWithError("packing build failed");
    return;
  }
  const auto f = static_cast<BodyFactorisation>(state.range(1));
  bench::ResolveTotals t;
  for (auto _ : state) bench::resolve_all(*captured, f, t);
  const double solves = resolve_counters(state, t, captured->size());
  state.counters["supernodal"] = static_cast<double>(t.supernodal) / solves;
  state.counters["umfpack"] = static_cast<double>(t.umfpack) / solves;
}
BENCHMARK(BM_DepositedPackingFactorisation)
    ->ArgsProduct({{100, 1000}, {1, 2, 0, 3}})
    ->ArgNames({"grains", "lu"})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

// The augmented Lagrangian's Cholesky (FrictionSolverOptions::primal_factorisation: 1 SimplicialLDLT, 2 CHOLMOD's
// supernodal LLT, 0 kAuto) on the problem of the first prox Newton step of a deposited packing, paired: solved
// again from its warm start with the augmented Lagrangian as the only inner solver (every factorisation is then
// one of its Hessians) and at most 30 Newton iterations (the same problem for each; 30 keeps the 3000-grain case
// to about a minute). Counters as BM_DepositedPackingFactorisation's, and s_per_newton (CPU) and cholmod
// (CHOLMOD factorisations per solve).
//   build/bench_nscd --benchmark_filter=BM_DepositedPackingPrimalFactorisation --benchmark_repetitions=3
//     --benchmark_enable_random_interleaving=true --benchmark_format=json   (one line)
void BM_DepositedPackingPrimalFactorisation(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const std::vector<bench::CapturedSolve>* captured = captured_steps(n, 1);
  if (!captured) {
    state.SkipWithError("packing build failed");
    return;
  }
  const auto f = static_cast<PrimalFactorisation>(state.range(1));
  bench::ResolveTotals t;
  const auto set = [f](FrictionSolverOptions& o) {
    o.body_inner = BodyInnerSolver::kPrimalAugmentedLagrangian;
    o.primal_factorisation = f;
    o.max_newton_iterations = 30;
  };
  for (auto _ : state) bench::resolve_all(*captured, set, t);
  const double solves = resolve_counters(state, t, captured->size());
  state.counters["cholmod"] = static_cast<double>(t.cholmod) / solves;
  // CPU seconds per Newton iteration (a rate over the benchmark's CPU time, inverted).
  state.counters["s_per_newton"] = benchmark::Counter(static_cast<double>(t.newton), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["max_error"] = t.max_error;
}
BENCHMARK(BM_DepositedPackingPrimalFactorisation)
    ->ArgsProduct({{100, 1000, 3000}, {1, 2, 0}})
    ->ArgNames({"grains", "cholesky"})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

// Cost of one Gauss-Seidel sweep per contact point inside the world: the same step taken from the same
// state with 1 and with 1 + K sweeps (tolerance 0, so the cap decides), (t_{1+K} - t_1) / (K contacts).
void BM_WorldSweepCostPerContact(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  Packing& p = packing(n);
  if (!p.ok) {
    state.SkipWithError("packing build failed");
    return;
  }
  constexpr int kExtra = 50;
  double per_contact_ns = 0.0;
  int contacts = 0;
  for (auto _ : state) {
    double t[2] = {0.0, 0.0};
    for (int k = 0; k < 2; ++k) {
      World w = *p.world;
      w.mutable_params().gs_tolerance = 0.0;
      w.mutable_params().gs_max_iterations = k == 0 ? 1 : 1 + kExtra;
      const auto t0 = std::chrono::steady_clock::now();
      const StepStats st = w.step();
      t[k] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      contacts = st.contacts;
    }
    per_contact_ns = 1e9 * (t[1] - t[0]) / (kExtra * std::max(1, contacts));
    state.SetIterationTime(t[1] - t[0]);
  }
  state.counters["ns_per_contact_sweep"] = per_contact_ns;
  state.counters["contacts"] = contacts;
}
BENCHMARK(BM_WorldSweepCostPerContact)->Arg(100)->Arg(1000)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(3);

// Sweeps to tolerance, cold (from zero impulses) and warm, against coordination: the same packings at
// 1e-4 and 1e-6, so the counters show how convergence degrades as the packing grows and densifies.
void BM_SweepsToTolerance(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const double tol = state.range(1) == 4 ? 1e-4 : 1e-6;
  const bool warm = state.range(2) != 0;
  Packing& p = packing(n);
  if (!p.ok) {
    state.SkipWithError("packing build failed");
    return;
  }
  StepStats st;
  double coord = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    World w = *p.world;
    w.mutable_params().gs_tolerance = tol;
    w.mutable_params().gs_max_iterations = 20000;
    w.mutable_params().warm_start = warm;
    state.ResumeTiming();
    st = w.step();
    coord = coordination(w);
  }
  state.counters["gs_sweeps"] = st.iterations;
  state.counters["converged"] = st.status == StepStatus::kOk ? 1.0 : 0.0;
  state.counters["contacts"] = st.contacts;
  state.counters["coordination"] = coord;
}
BENCHMARK(BM_SweepsToTolerance)
    ->ArgsProduct({{100, 1000}, {4, 6}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

}  // namespace
