// The fixed cost of a solve on the tiny Siconos problems (issue 13: 1-5 contacts, solved in one or a few
// sweeps, where a solve costs about a microsecond and the per-call overhead - allocations, validation,
// preparing the diagonal blocks, error evaluations - is most of it).
//   BM_SmallSolve/<method>/<file>   solve_friction_contact from r = 0, with r and u fresh every iteration,
//                                   as `crushbench fclib-profile` times it (its allocations included)
// Counters: iterations (sweeps or Newton iterations), error, contacts, converged. The .dat problems of
// ../shared/fclib/siconos-dat/ with 1-9 contacts (kFiles), each read on first use; absent files are skipped.
//
// Run: build/bench_nscd --benchmark_filter='BM_SmallSolve' --benchmark_repetitions=5
//        --benchmark_report_aggregates_only=true
// For an instruction count (the VM has no hardware counters):
//   valgrind --tool=callgrind '--toggle-collect=crush::solve_friction_contact(*' build/bench_nscd
//     --benchmark_filter='BM_SmallSolve/gauss_seidel/FC3D_Example1$' --benchmark_min_time=0.01
// and divide by the calls of solve_friction_contact that callgrind_annotate --tree=caller reports.
#include <filesystem>
#include <map>
#include <memory>
#include <string>

#include <benchmark/benchmark.h>

#include "reference/problem_file.h"
#include "reference/siconos_dat.h"
#include "solver/dynamics/friction_solver.h"
#include "benchmarks/nscd/nscd_bench_util.h"

namespace crush {
namespace {

constexpr double kTolerance = 1e-8;
constexpr int kMaxIterations = 100000;
const char* const kFiles[] = {"Confeti-ex13-4contact-Fc3D-SBM", "FC3D_Example1", "FC3D_Example1_SBM", "FrictionContact3D_1c",
                              "FrictionContact3D_RR_1c", "NESpheres_10_1", "Rover1039", "Rover1040", "Rover11035",
                              "Rover4144", "Rover4396", "Rover4493", "Rover9770"};

void BM_SmallSolve(benchmark::State& state, const std::string& path, FrictionMethod method) {
  const ProblemFile* file = bench::problem_or_skip(state, path);
  if (!file) return;
  const ProblemFile& f = *file;
  FrictionSolverOptions opt;
  opt.method = method;
  opt.tolerance = kTolerance;
  opt.max_sweeps = kMaxIterations;
  opt.max_newton_iterations = kMaxIterations;
  FrictionSolverResult res;
  for (auto _ : state) {
    Eigen::VectorXd r, u;   // fresh, as the profile's child does per repetition
    res = solve_friction_contact(f.problem, opt, r, u);
    benchmark::DoNotOptimize(r.data());
    benchmark::DoNotOptimize(u.data());
  }
  state.counters["iterations"] = res.newton_iterations > 0 ? res.newton_iterations : res.sweeps;
  state.counters["error"] = res.error;
  state.counters["contacts"] = f.problem.contacts;
  state.counters["converged"] = res.status == FrictionSolveStatus::kConverged ? 1 : 0;
}

const bool registered = [] {
  const std::string dir = std::string(CRUSHBENCH_SOURCE_DIR) + "/../shared/fclib/siconos-dat/";
  for (const char* stem : kFiles) {
    const std::string path = dir + stem + ".dat";
    if (!std::filesystem::exists(path)) continue;
    for (FrictionMethod m : friction_methods()) {
      benchmark::RegisterBenchmark(("BM_SmallSolve/" + std::string(to_string(m)) + "/" + stem).c_str(), BM_SmallSolve,
                                   path, m)
          ->Unit(benchmark::kNanosecond);
    }
  }
  return true;
}();

}  // namespace
}  // namespace crush
