// What keeps the converged solve of a fragmented bed out of reach: the friction coefficient.
//
// The CI bed's fragmented step (data/fclib/packed_bed_ci_step7300.hdf5: 700 bodies, 6130 points, mu = 0.4,
// inverse masses from 1 to 1.7e4) is not solved to 1e-4 by any of our methods or Siconos' in 10 s
// (benchmarks/results/vm/fclib_profile/). The same problem with every mu_c capped at mu_max is solved:
// this benchmark runs prox Newton (each inner solve) to 1e-6 on the problem with mu_c <- min(mu_c, mu_max)
// for mu_max = 0 ... 0.4, and on the deposited 100-grain bed and a loading step for comparison, so the
// measurement that names friction as the obstacle can be rerun.
//   BM_FrictionCap/<file>/<inner>/mu_max_x100:<k>
// Counters: error (fc3d_error of the returned r), newton (Newton iterations used, cap kNewtonCap),
// converged (1 when error <= 1e-6), mu_max.
//
// Run: build/bench_nscd --benchmark_filter='BM_FrictionCap' --benchmark_format=json   (about 2 minutes)
#include <algorithm>
#include <fstream>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "reference/fclib_io.h"
#include "solver/dynamics/friction_solver.h"
#include "benchmarks/nscd/nscd_bench_util.h"

namespace crush {
namespace {

constexpr double kTolerance = 1e-6;
constexpr int kNewtonCap = 600;

void BM_FrictionCap(benchmark::State& state, const std::string& path, BodyInnerSolver inner) {
  static std::string cached_path;
  static FclibFile cached;
  if (cached_path != path) {
    cached = read_fclib(path);
    cached_path = path;
  }
  if (cached.status != FclibStatus::kOk) {
    state.SkipWithError(("cannot read " + path).c_str());
    return;
  }
  const double mu_max = 0.01 * static_cast<double>(state.range(0));
  FrictionContactProblem p = cached.problem;
  for (double& mu : p.mu) mu = std::min(mu, mu_max);
  FrictionSolverOptions opt;
  opt.method = FrictionMethod::kProxNewton;
  opt.tolerance = kTolerance;
  opt.max_newton_iterations = kNewtonCap;
  opt.body_inner = inner;
  opt.anderson_memory = 0;   // as the kept table (benchmarks/results/vm/friction_cap/) was measured
  Eigen::VectorXd r, u;
  bench::solve_each_iteration(state, p, opt, r, u);
  state.counters["mu_max"] = mu_max;
  state.counters["contacts"] = p.contacts;
}

const int registered = [] {
  const std::string dir = std::string(CRUSHBENCH_SOURCE_DIR) + "/data/fclib/";
  const std::vector<std::string> files = {"packed_bed_ci_step7300.hdf5", "packed_bed_100_deposited_step4617.hdf5",
                                          "packed_bed_ci_step6733.hdf5"};
  const std::vector<std::pair<const char*, BodyInnerSolver>> inners = {
      {"augmented_lagrangian", BodyInnerSolver::kPrimalAugmentedLagrangian}, {"hybrid", BodyInnerSolver::kHybrid}};
  for (const std::string& f : files) {
    if (!std::ifstream(dir + f).good()) continue;
    for (const auto& [name, inner] : inners) {
      auto* b = benchmark::RegisterBenchmark(("BM_FrictionCap/" + f + "/" + name).c_str(), BM_FrictionCap, dir + f, inner);
      b->ArgName("mu_max_x100")->Iterations(1)->Unit(benchmark::kMillisecond);
      for (int k : {0, 5, 10, 15, 20, 30, 40}) b->Arg(k);
    }
  }
  return 0;
}();

}  // namespace
}  // namespace crush
