// Anderson acceleration of prox Newton's augmented Lagrangian steps (FrictionSolverOptions::anderson_memory,
// scene key solver.newton_anderson_memory) on our exported packed-bed problems (data/fclib/), from r = 0:
//
//   BM_AndersonExported/<file>/<inner>/tol_exp:<e>/memory:<k>
//
// inner: hybrid (Alart-Curnier, then the augmented Lagrangian after four stalls; the default) or
// augmented_lagrangian; tolerance 10^-e; at most 3000 Newton iterations. Counters: error, newton, converged,
// anderson_steps (extrapolations taken), anderson_rejections.
//
// Run: build/bench_nscd --benchmark_filter=BM_AndersonExported --benchmark_format=json   (about 2 minutes)
//
// The hybrid inner solve's return to Alart-Curnier when the augmented Lagrangian stagnates
// (FrictionSolverOptions::hybrid_cycle, prox_newton.h), on the same files and two steps of seed 4's CI bed
// loaded with prox Newton (one before and one after the first fracture, both left at the 200-Newton cap by
// that run), from r = 0, at most 3000 Newton iterations:
//
//   BM_HybridCycle/<file>/tol_exp:<e>/cycle:<0|1>
//
// Counters: error, newton, converged, phase_switches.
//
// Run: build/bench_nscd --benchmark_filter=BM_HybridCycle --benchmark_format=json   (about a minute)
#include <cmath>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "reference/fclib_io.h"
#include "solver/dynamics/friction_solver.h"
#include "benchmarks/nscd/nscd_bench_util.h"

namespace crush {
namespace {

const FclibFile& exported(const std::string& path) {
  static std::map<std::string, FclibFile> cache;
  auto it = cache.find(path);
  if (it == cache.end()) it = cache.emplace(path, read_fclib(path)).first;
  return it->second;
}

// The file's problem in body form, or nullptr after marking the benchmark skipped.
const FclibFile* body_form_or_skip(benchmark::State& state, const std::string& path) {
  const FclibFile& f = exported(path);
  if (f.status == FclibStatus::kOk && !f.problem.body_form.empty()) return &f;
  state.SkipWithError(("cannot read " + path + " in body form").c_str());
  return nullptr;
}

// prox Newton to 10^-range(0), at most 3000 Newton iterations.
FrictionSolverOptions prox_options(const benchmark::State& state) {
  FrictionSolverOptions opt;
  opt.method = FrictionMethod::kProxNewton;
  opt.tolerance = std::pow(10.0, -static_cast<double>(state.range(0)));
  opt.max_newton_iterations = 3000;
  return opt;
}

void BM_AndersonExported(benchmark::State& state, const std::string& path, BodyInnerSolver inner) {
  const FclibFile* fp = body_form_or_skip(state, path);
  if (!fp) return;
  const FclibFile& f = *fp;
  FrictionSolverOptions opt = prox_options(state);
  opt.body_inner = inner;
  opt.anderson_memory = static_cast<int>(state.range(1));
  Eigen::VectorXd r, u;
  const FrictionSolverResult res = bench::solve_each_iteration(state, f.problem, opt, r, u);
  state.counters["anderson_steps"] = res.anderson_steps;
  state.counters["anderson_rejections"] = res.anderson_rejections;
  state.counters["contacts"] = f.problem.contacts;
}

void BM_HybridCycle(benchmark::State& state, const std::string& path) {
  const FclibFile* fp = body_form_or_skip(state, path);
  if (!fp) return;
  const FclibFile& f = *fp;
  FrictionSolverOptions opt = prox_options(state);
  opt.hybrid_cycle = state.range(1) != 0;
  Eigen::VectorXd r, u;
  const FrictionSolverResult res = bench::solve_each_iteration(state, f.problem, opt, r, u);
  state.counters["phase_switches"] = res.phase_switches;
  state.counters["contacts"] = f.problem.contacts;
}

const int registered = [] {
  const std::string dir = std::string(CRUSHBENCH_SOURCE_DIR) + "/data/fclib/";
  const std::vector<std::string> files = {"packed_bed_ci_step6250.hdf5", "packed_bed_ci_step6432.hdf5",
                                          "packed_bed_ci_step6733.hdf5", "packed_bed_100_deposited_step4617.hdf5"};
  const std::vector<std::pair<const char*, BodyInnerSolver>> inners = {
      {"hybrid", BodyInnerSolver::kHybrid}, {"augmented_lagrangian", BodyInnerSolver::kPrimalAugmentedLagrangian}};
  for (const std::string& f : files) {
    if (!std::ifstream(dir + f).good()) continue;
    for (const auto& [name, inner] : inners) {
      auto* b = benchmark::RegisterBenchmark(("BM_AndersonExported/" + f + "/" + name).c_str(), BM_AndersonExported, dir + f, inner);
      b->ArgNames({"tol_exp", "memory"})->Iterations(1)->Unit(benchmark::kMillisecond);
      for (int e : {6, 8})
        for (int k : {0, 5}) b->Args({e, k});
    }
  }
  for (const std::string& f : {"packed_bed_ci_step6432.hdf5", "packed_bed_ci_step6733.hdf5",
                               "packed_bed_100_deposited_step4617.hdf5", "packed_bed_ci_prox_seed4_step4340.hdf5",
                               "packed_bed_ci_prox_seed4_step4736.hdf5"}) {
    if (!std::ifstream(dir + f).good()) continue;
    auto* b = benchmark::RegisterBenchmark(("BM_HybridCycle/" + f).c_str(), BM_HybridCycle, dir + f);
    b->ArgNames({"tol_exp", "cycle"})->Iterations(1)->Unit(benchmark::kMillisecond);
    for (int e : {6, 8})
      for (int c : {0, 1}) b->Args({e, c});
  }
  return 0;
}();

}  // namespace
}  // namespace crush
