// Time to reach the tolerance (1e-8 on the Siconos 4.4 error measure) on each FCLIB problem of
// ../shared/fclib/ and each Siconos text problem of ../shared/fclib/siconos-dat/, for each of our methods
// (friction_methods(), through solve_friction_contact as every caller runs them) and for Siconos NSGS, in
// the same process.
//   BM_Crush/<method>/Fclib/<file>          our method (block-sparse W); items = contact updates (sweeps x
//                                           contacts), so for Gauss-Seidel 1 / items_per_second is the cost
//                                           per contact per sweep
//   BM_SiconosNsgs/Fclib/<file>/sparse      Siconos NSGS, W in its sparse-block format, its default stopping
//                                           test (a lighter estimate than the error it is judged by)
//   BM_SiconosNsgs/Fclib/<file>/sparse_full same with full error evaluation every iteration (same test as ours)
//   BM_SiconosNsgs/Fclib/<file>/dense       Siconos NSGS on dense W (one iteration only: it is slow)
//   BM_Crush/<method>/Dat/<file>, BM_SiconosNsgs/Dat/<file>/sparse_full: the same on the .dat problems
//                                           (NSGS' default test is left out there: on Capsules-i101 it runs
//                                           its 100 000-iteration cap, 12 s, for a 1e-6 request)
// Counters: iterations (sweeps or Newton iterations), error (the Siconos measure of the returned r,
// computed by Siconos' fc3d_compute_error for Siconos and by ours for ours), contacts, converged. Files
// that are absent are skipped. The whole profile with NSN_AC and PROX, crash-contained, is
// `crushbench fclib-profile` (README).
//
// Run: build/bench_nscd --benchmark_filter='Fclib|Dat' --benchmark_min_time=0.1   (this Google Benchmark takes seconds)
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "reference/fclib_io.h"
#include "reference/problem_file.h"
#include "reference/siconos_dat.h"
#include "reference/siconos_fc3d.h"
#include "solver/dynamics/friction_contact.h"
#include "solver/dynamics/friction_solver.h"
#include "benchmarks/nscd/nscd_bench_util.h"

namespace crush {
namespace {

constexpr double kTolerance = 1e-8;
constexpr int kMaxIterations = 100000;

const std::vector<std::string>& fclib_files() {
  static const std::vector<std::string> files = {"Capsules-i125-1213.hdf5", "LMGC_100_PR_PerioBox-i00361-60-03000.hdf5",
                                                 "Box_Stacks-i0122-82-5.hdf5"};
  return files;
}

std::string shared_dir() { return std::string(CRUSHBENCH_SOURCE_DIR) + "/../shared/fclib/"; }

bool present(const std::string& path) {
  std::ifstream f(path);
  return f.good();
}

void BM_Crush(benchmark::State& state, const std::string& path, FrictionMethod method) {
  const ProblemFile* file = bench::problem_or_skip(state, path);
  if (!file) return;
  const ProblemFile& f = *file;
  FrictionSolverOptions opt;
  opt.method = method;
  opt.tolerance = kTolerance;
  opt.max_sweeps = kMaxIterations;
  Eigen::VectorXd r, u;
  FrictionSolverResult res;
  long long updates = 0;
  for (auto _ : state) {
    res = solve_friction_contact(f.problem, opt, r, u);
    benchmark::DoNotOptimize(r.data());
    updates += static_cast<long long>(res.sweeps) * f.problem.contacts;
  }
  state.SetItemsProcessed(updates);
  state.counters["iterations"] = res.newton_iterations > 0 ? res.newton_iterations : res.sweeps;
  state.counters["error"] = res.error;
  state.counters["contacts"] = f.problem.contacts;
  state.counters["converged"] = res.status == FrictionSolveStatus::kConverged ? 1 : 0;
}

void BM_SiconosNsgs(benchmark::State& state, const std::string& path, SiconosStorage storage, bool full_error) {
  const ProblemFile* file = bench::problem_or_skip(state, path);
  if (!file) return;
  const ProblemFile& f = *file;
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

void register_ours(const std::string& prefix, const std::string& path) {
  for (FrictionMethod m : friction_methods()) {
    benchmark::RegisterBenchmark(("BM_Crush/" + std::string(to_string(m)) + "/" + prefix).c_str(), BM_Crush, path, m)
        ->Unit(benchmark::kMillisecond);
  }
}

const bool registered = [] {
  int found = 0;
  for (const std::string& name : fclib_files()) {
    const std::string path = shared_dir() + name;
    if (!present(path)) continue;
    ++found;
    const std::string stem = name.substr(0, name.find('-'));
    register_ours("Fclib/" + stem, path);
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
  for (const std::string& path : list_problem_files(shared_dir() + "siconos-dat")) {
    ++found;
    std::string stem = std::filesystem::path(path).filename().string();
    for (const char* ext : {".hdf5.dat", ".dat"}) {
      const std::string e(ext);
      if (stem.size() > e.size() && stem.compare(stem.size() - e.size(), e.size(), e) == 0) {
        stem.resize(stem.size() - e.size());
        break;
      }
    }
    register_ours("Dat/" + stem, path);
    benchmark::RegisterBenchmark(("BM_SiconosNsgs/Dat/" + stem + "/sparse_full").c_str(), BM_SiconosNsgs, path,
                                 SiconosStorage::kSparseBlock, true)
        ->Unit(benchmark::kMillisecond);
  }
  if (found == 0) benchmark::RegisterBenchmark("BM_FclibFilesAbsent", BM_FclibFilesAbsent);
  return true;
}();

}  // namespace
}  // namespace crush
