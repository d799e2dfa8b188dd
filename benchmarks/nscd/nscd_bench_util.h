#pragma once
// What several bench_nscd benchmarks share: a problem file read once per run, and a solve per benchmark
// iteration with its result's counters.
#include <map>
#include <memory>
#include <string>

#include <benchmark/benchmark.h>

#include "reference/problem_file.h"
#include "reference/siconos_dat.h"
#include "solver/dynamics/friction_solver.h"

namespace crush::bench {

// Each problem is read once (the .dat reader runs Siconos in a child process) and kept for the run.
inline const ProblemFile& cached_problem(const std::string& path) {
  static std::map<std::string, std::unique_ptr<ProblemFile>> cache;
  auto& slot = cache[path];
  if (!slot) slot = std::make_unique<ProblemFile>(read_problem_file(path, default_siconos_dat_limits()));
  return *slot;
}

// The cached problem, or nullptr after marking the benchmark skipped with the reader's status.
inline const ProblemFile* problem_or_skip(benchmark::State& state, const std::string& path) {
  const ProblemFile& f = cached_problem(path);
  if (f.ok) return &f;
  state.SkipWithError(("cannot read " + path + ": " + f.status).c_str());
  return nullptr;
}

// One solve_friction_contact per benchmark iteration (r and u kept between them, as the caller passed
// them); returns the last result and sets the counters error, sweeps, newton and converged.
inline FrictionSolverResult solve_each_iteration(benchmark::State& state, const FrictionContactProblem& p,
                                                 const FrictionSolverOptions& opt, Eigen::VectorXd& r,
                                                 Eigen::VectorXd& u) {
  FrictionSolverResult res;
  for (auto _ : state) {
    res = solve_friction_contact(p, opt, r, u);
    benchmark::DoNotOptimize(r.data());
  }
  state.counters["error"] = res.error;
  state.counters["sweeps"] = res.sweeps;
  state.counters["newton"] = res.newton_iterations;
  state.counters["converged"] = res.status == FrictionSolveStatus::kConverged ? 1 : 0;
  return res;
}

}  // namespace crush::bench
