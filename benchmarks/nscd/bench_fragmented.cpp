// What keeps the fragmented CI-bed step (data/fclib/packed_bed_ci_step7300.hdf5: 700 bodies, 6130 points,
// mu = 0.4, inverse masses 1 to 1.7e4 per kg) from converging: two remedies that change the problem, each
// measured by how far it lets the solvers go and what it costs the original problem.
//
//   BM_FragmentedMassFloor/<method>/invm_floor:<f>   every body whose inverse mass exceeds f gets M^-1
//       scaled down to f (density scaling of the light fragments; q is kept), then the problem is solved to
//       1e-6: method gauss_seidel (5000 sweeps) or prox_newton (hybrid, 600 Newton iterations). f = 0 is
//       the problem as exported. Counters: error, sweeps, newton, converged, bodies_scaled.
//   BM_FragmentedCompliance/beta_x1e4:<k>            a compliance beta W_cc,NN I (beta = k / 1e4) added to
//       every diagonal block of the local form W (each contact a spring whose stiffness is scaled to its
//       effective mass), solved by Gauss-Seidel to 1e-8 (5000 sweeps). Counters: error (of the compliant
//       problem), sweeps, converged, error_original (fc3d_error of that r in the problem as exported) and
//       min_un_original (the most negative normal velocity W r + q it leaves there, m/s: closing contacts).
//
// Run: build/bench_nscd --benchmark_filter='BM_Fragmented' --benchmark_format=json   (about 2 minutes)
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

const FclibFile& fragmented_step() {
  static const FclibFile file = read_fclib(std::string(CRUSHBENCH_SOURCE_DIR) + "/data/fclib/packed_bed_ci_step7300.hdf5");
  return file;
}

void BM_FragmentedMassFloor(benchmark::State& state, FrictionMethod method) {
  const FclibFile& f = fragmented_step();
  if (f.status != FclibStatus::kOk || f.problem.body_form.empty()) {
    state.SkipWithError("cannot read data/fclib/packed_bed_ci_step7300.hdf5 in body form");
    return;
  }
  const double floor = static_cast<double>(state.range(0));
  FrictionContactProblem p = f.problem;
  int scaled = 0;
  if (floor > 0.0)
    for (Mat6& inv_m : p.body_form.inverse_mass)
      if (inv_m(0, 0) > floor) {
        inv_m *= floor / inv_m(0, 0);
        ++scaled;
      }
  FrictionSolverOptions opt;
  opt.method = method;
  opt.tolerance = 1e-6;
  opt.max_sweeps = 5000;
  opt.max_newton_iterations = 600;
  opt.body_inner = BodyInnerSolver::kHybrid;
  opt.anderson_memory = 0;   // as the kept table (benchmarks/results/vm/fragmented_step/) was measured
  Eigen::VectorXd r, u;
  bench::solve_each_iteration(state, p, opt, r, u);
  state.counters["bodies_scaled"] = scaled;
}

void BM_FragmentedCompliance(benchmark::State& state) {
  const FclibFile& f = fragmented_step();
  if (f.status != FclibStatus::kOk || f.problem.body_form.empty()) {
    state.SkipWithError("cannot read data/fclib/packed_bed_ci_step7300.hdf5 in body form");
    return;
  }
  const double beta = 1e-4 * static_cast<double>(state.range(0));
  const FrictionContactProblem& p0 = f.problem;
  const int m = p0.contacts;
  FrictionContactProblem p;
  p.contacts = m;
  p.q = p0.q;
  p.mu = p0.mu;
  p.W_blocks = to_block_sparse(p0.body_form, m);
  BlockSparseMatrix3& W = p.W_blocks;
  for (int i = 0; i < m; ++i)
    for (int k = W.row_start[static_cast<std::size_t>(i)]; k < W.row_start[static_cast<std::size_t>(i) + 1]; ++k)
      if (W.col[static_cast<std::size_t>(k)] == i) {
        Mat3& block = W.blocks[static_cast<std::size_t>(k)];
        block += beta * block(0, 0) * Mat3::Identity();
      }
  FrictionSolverOptions opt;
  opt.method = FrictionMethod::kGaussSeidel;
  opt.tolerance = 1e-8;
  opt.max_sweeps = 5000;
  Eigen::VectorXd r, u;
  bench::solve_each_iteration(state, p, opt, r, u);
  Eigen::VectorXd u0;
  const double e0 = fc3d_error(p0, r, &u0);
  double min_un = 0.0;
  for (int c = 0; c < m; ++c) min_un = std::min(min_un, u0(3 * c));
  state.counters["error_original"] = e0;
  state.counters["min_un_original"] = min_un;
  state.counters["beta"] = beta;
}

const int registered = [] {
  if (!std::ifstream(std::string(CRUSHBENCH_SOURCE_DIR) + "/data/fclib/packed_bed_ci_step7300.hdf5").good()) return 0;
  for (const auto& [name, method] : {std::pair<const char*, FrictionMethod>{"gauss_seidel", FrictionMethod::kGaussSeidel},
                                     std::pair<const char*, FrictionMethod>{"prox_newton", FrictionMethod::kProxNewton}}) {
    auto* b = benchmark::RegisterBenchmark((std::string("BM_FragmentedMassFloor/") + name).c_str(), BM_FragmentedMassFloor, method);
    b->ArgName("invm_floor")->Iterations(1)->Unit(benchmark::kMillisecond);
    for (int f : {0, 1000, 100, 20}) b->Arg(f);
  }
  auto* c = benchmark::RegisterBenchmark("BM_FragmentedCompliance", BM_FragmentedCompliance);
  c->ArgName("beta_x1e4")->Iterations(1)->Unit(benchmark::kMillisecond);
  for (int k : {0, 10, 100, 1000, 10000}) c->Arg(k);
  return 0;
}();

}  // namespace
}  // namespace crush
