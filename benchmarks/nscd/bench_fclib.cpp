// Time to reach the tolerance (1e-8 on the Siconos 4.4 error measure) on each FCLIB problem of
// ../shared/fclib/, for our nonlinear Gauss-Seidel and for Siconos NSGS in the same process.
//   BM_CrushGaussSeidel/<file>        our GS (block-sparse W); items = contact updates (sweeps x contacts),
//                                     so 1 / items_per_second is the cost per contact per sweep
//   BM_SiconosNsgs/<file>/sparse      Siconos NSGS, W in its sparse-block format, its default stopping test
//   BM_SiconosNsgs/<file>/sparse_full same with full error evaluation every iteration (same test as ours)
//   BM_SiconosNsgs/<file>/dense       Siconos NSGS on dense W (one iteration only: it is slow)
// Counters: iterations (sweeps), error (the Siconos measure of the returned r, computed by Siconos'
// fc3d_compute_error for Siconos and by ours for ours), contacts. Files that are absent are skipped.
//
// Run: build/bench_nscd --benchmark_filter=Fclib --benchmark_min_time=1x   (or leave the default)
#include <fstream>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "reference/fclib_io.h"
#include "reference/siconos_fc3d.h"
#include "solver/dynamics/friction_contact.h"

namespace crush {
namespace {

constexpr double kTolerance = 1e-8;
constexpr int kMaxIterations = 100000;

const std::vector<std::string>& fclib_files() {
  static const std::vector<std::string> files = {"Capsules-i125-1213.hdf5", "LMGC_100_PR_PerioBox-i00361-60-03000.hdf5",
                                                 "Box_Stacks-i0122-82-5.hdf5"};
  return files;
}

std::string fclib_path(const std::string& name) { return std::string(CRUSHBENCH_SOURCE_DIR) + "/../shared/fclib/" + name; }

bool present(const std::string& path) {
  std::ifstream f(path);
  return f.good();
}

void BM_CrushGaussSeidel(benchmark::State& state, const std::string& path) {
  const FclibFile f = read_fclib(path);
  if (f.status != FclibStatus::kOk) {
    state.SkipWithError(("cannot read " + path).c_str());
    return;
  }
  GaussSeidelOptions opt;
  opt.tolerance = kTolerance;
  opt.max_sweeps = kMaxIterations;
  Eigen::VectorXd r, u;
  GaussSeidelResult res;
  long long updates = 0;
  for (auto _ : state) {
    res = solve_gauss_seidel(f.problem, opt, r, u);
    benchmark::DoNotOptimize(r.data());
    updates += static_cast<long long>(res.sweeps) * f.problem.contacts;
  }
  state.SetItemsProcessed(updates);
  state.counters["iterations"] = res.sweeps;
  state.counters["error"] = res.error;
  state.counters["contacts"] = f.problem.contacts;
  state.counters["converged"] = res.status == GaussSeidelStatus::kConverged ? 1 : 0;
}

void BM_SiconosNsgs(benchmark::State& state, const std::string& path, SiconosStorage storage, bool full_error) {
  const FclibFile f = read_fclib(path);
  if (f.status != FclibStatus::kOk) {
    state.SkipWithError(("cannot read " + path).c_str());
    return;
  }
  SiconosOptions opt;
  opt.solver = SiconosSolver::kNsgs;
  opt.storage = storage;
  opt.tolerance = kTolerance;
  opt.max_iterations = kMaxIterations;
  opt.full_error_evaluation = full_error;
  Eigen::VectorXd r, u;
  SiconosResult res;
  long long updates = 0;
  for (auto _ : state) {
    res = solve_with_siconos(f.problem, opt, r, u);
    benchmark::DoNotOptimize(r.data());
    updates += static_cast<long long>(res.iterations) * f.problem.contacts;
  }
  state.SetItemsProcessed(updates);
  state.counters["iterations"] = res.iterations;
  state.counters["error"] = siconos_compute_error(f.problem, r);
  state.counters["contacts"] = f.problem.contacts;
  state.counters["converged"] = res.status == SiconosStatus::kConverged ? 1 : 0;
}

void BM_FclibFilesAbsent(benchmark::State& state) {
  for (auto _ : state) {
  }
  state.SkipWithError("no FCLIB file in ../shared/fclib/ beside the checkout: nothing to measure");
}

const bool registered = [] {
  int found = 0;
  for (const std::string& name : fclib_files()) {
    const std::string path = fclib_path(name);
    if (!present(path)) continue;
    ++found;
    const std::string stem = name.substr(0, name.find('-'));
    benchmark::RegisterBenchmark(("BM_CrushGaussSeidel/Fclib/" + stem).c_str(), BM_CrushGaussSeidel, path)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("BM_SiconosNsgs/Fclib/" + stem + "/sparse").c_str(), BM_SiconosNsgs, path,
                                 SiconosStorage::kSparseBlock, false)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("BM_SiconosNsgs/Fclib/" + stem + "/sparse_full").c_str(), BM_SiconosNsgs, path,
                                 SiconosStorage::kSparseBlock, true)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("BM_SiconosNsgs/Fclib/" + stem + "/dense").c_str(), BM_SiconosNsgs, path,
                                 SiconosStorage::kDense, false)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(1);
  }
  if (found == 0) benchmark::RegisterBenchmark("BM_FclibFilesAbsent", BM_FclibFilesAbsent);
  return true;
}();

}  // namespace
}  // namespace crush
