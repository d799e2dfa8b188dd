// The profile's solves (reference/fclib_profile.h): a solver that segfaults, aborts, exits, sleeps past the
// limit or returns the wrong size is recorded as that solver's failure with its reason, and the solves
// after it run normally; every answer is judged by our fc3d_error against the tolerance; the solver list
// holds every method of friction_methods() and Siconos NSGS, NSN_AC and PROX.
#include "reference/fclib_profile.h"

#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "solver/common/rng.h"
#include "solver/dynamics/blas_threads.h"
#include "solver/dynamics/friction_solver.h"

namespace crush {
namespace {

FrictionContactProblem small_problem(int m, std::uint64_t seed) {
  Rng rng(seed);
  const int n = 3 * m;
  Eigen::MatrixXd A(n, n + 6);
  for (int i = 0; i < A.size(); ++i) A.data()[i] = rng.uniform(-1.0, 1.0);
  FrictionContactProblem p;
  p.contacts = m;
  p.W_blocks = to_block_sparse(A * A.transpose() / n + Eigen::MatrixXd::Identity(n, n));
  p.q.resize(n);
  for (int c = 0; c < m; ++c) {
    p.q(3 * c) = rng.uniform(-1.0, -0.1);   // approaching: the solution has forces
    p.q(3 * c + 1) = rng.uniform(-0.5, 0.5);
    p.q(3 * c + 2) = rng.uniform(-0.5, 0.5);
    p.mu.push_back(rng.uniform(0.2, 0.8));
  }
  return p;
}

ProfileRunOptions quick() {
  ProfileRunOptions o;
  o.limits.wall_seconds = 1.5;
  o.limits.cpu_seconds = 5.0;
  o.limits.memory_bytes = std::size_t{2} << 30;
  o.min_seconds = 0.0;
  o.max_repetitions = 1;
  return o;
}

const ProfileSolver& by_name(const std::vector<ProfileSolver>& all, const std::string& name) {
  const auto it = std::find_if(all.begin(), all.end(), [&](const ProfileSolver& s) { return s.name == name; });
  EXPECT_NE(it, all.end()) << name;
  return *it;
}

TEST(FclibProfile, SolverListHasEveryMethodAndTheThreePeers) {
  const auto all = profile_solvers();
  // Every method, and prox Newton once more per non-default inner solver.
  ASSERT_EQ(all.size(), friction_methods().size() + 2 + 3);
  const std::vector<std::string> ours = {"crush_gauss_seidel", "crush_prox_newton", "crush_prox_newton_ac",
                                         "crush_prox_newton_al"};
  for (std::size_t k = 0; k < ours.size(); ++k) EXPECT_EQ(all[k].name, ours[k]);
  EXPECT_EQ(all[all.size() - 3].name, "siconos_nsgs");
  EXPECT_EQ(all[all.size() - 2].name, "siconos_nsn_ac");
  EXPECT_EQ(all[all.size() - 1].name, "siconos_prox");
}

TEST(FclibProfile, EverySolverSolvesASmallProblemJudgedByOurError) {
  const FrictionContactProblem p = small_problem(6, 3);
  for (const ProfileSolver& s : profile_solvers()) {
    SCOPED_TRACE(s.name);
    const ProfileRecord r = run_profile_solve(p, s, 1e-8, quick());
    EXPECT_EQ(r.outcome, ProfileOutcome::kSolved) << r.reason;
    EXPECT_LE(r.error, 1e-8);
    EXPECT_GE(r.error, 0.0);
    EXPECT_GT(r.iterations, 0);
    EXPECT_GE(r.seconds, 0.0);
    EXPECT_EQ(r.repetitions, 1);
    EXPECT_TRUE(r.reason.empty());
  }
}

TEST(FclibProfile, CrashesExitsAndTimeoutsAreFailuresAndTheRunGoesOn) {
  const FrictionContactProblem p = small_problem(4, 5);
  ProfileSolver segv{"segfaults", [](const FrictionContactProblem&, double) -> SolveAttempt {
                       ::raise(SIGSEGV);
                       return {};
                     }};
  ProfileSolver aborts{"aborts", [](const FrictionContactProblem&, double) -> SolveAttempt { std::abort(); }};
  ProfileSolver exits{"exits", [](const FrictionContactProblem&, double) -> SolveAttempt { std::exit(1); }};
  ProfileSolver sleeps{"sleeps", [](const FrictionContactProblem&, double) -> SolveAttempt {
                         std::this_thread::sleep_for(std::chrono::seconds(60));
                         return {};
                       }};
  ProfileSolver wrong_size{"wrong_size", [](const FrictionContactProblem&, double) {
                             SolveAttempt a;
                             a.r = Eigen::VectorXd::Zero(2);
                             a.solver_status = "converged";
                             return a;
                           }};
  ProfileSolver lazy{"returns_zero", [](const FrictionContactProblem& q, double) {
                       SolveAttempt a;
                       a.r = Eigen::VectorXd::Zero(3 * q.contacts);
                       a.solver_status = "converged";   // a false claim: judged by fc3d_error, not by this
                       return a;
                     }};
  const ProfileRecord r_segv = run_profile_solve(p, segv, 1e-6, quick());
  EXPECT_EQ(r_segv.outcome, ProfileOutcome::kCrashed);
  // Under AddressSanitizer (make sanitize, abort_on_error=1) its SEGV handler ends the child with SIGABRT.
#if defined(__SANITIZE_ADDRESS__)
  EXPECT_TRUE(r_segv.reason.find("SIGSEGV") != std::string::npos || r_segv.reason.find("SIGABRT") != std::string::npos)
      << r_segv.reason;
#else
  EXPECT_NE(r_segv.reason.find("SIGSEGV"), std::string::npos) << r_segv.reason;
#endif
  EXPECT_LT(r_segv.seconds, 0.0);
  const ProfileRecord r_abort = run_profile_solve(p, aborts, 1e-6, quick());
  EXPECT_EQ(r_abort.outcome, ProfileOutcome::kCrashed);
  EXPECT_NE(r_abort.reason.find("SIGABRT"), std::string::npos) << r_abort.reason;
  const ProfileRecord r_exit = run_profile_solve(p, exits, 1e-6, quick());
  EXPECT_EQ(r_exit.outcome, ProfileOutcome::kExited);
  EXPECT_NE(r_exit.reason.find("code 1"), std::string::npos) << r_exit.reason;
  const ProfileRecord r_sleep = run_profile_solve(p, sleeps, 1e-6, quick());
  EXPECT_EQ(r_sleep.outcome, ProfileOutcome::kTimeout);
  const ProfileRecord r_size = run_profile_solve(p, wrong_size, 1e-6, quick());
  EXPECT_EQ(r_size.outcome, ProfileOutcome::kInvalid);
  const ProfileRecord r_zero = run_profile_solve(p, lazy, 1e-6, quick());
  EXPECT_EQ(r_zero.outcome, ProfileOutcome::kNotConverged);
  EXPECT_DOUBLE_EQ(r_zero.error, fc3d_error(p, Eigen::VectorXd::Zero(3 * p.contacts)));
  EXPECT_NE(r_zero.reason.find("fc3d_error"), std::string::npos);
  // After all of that, a real solver on the same problem.
  const ProfileRecord good = run_profile_solve(p, by_name(profile_solvers(), "crush_gauss_seidel"), 1e-6, quick());
  EXPECT_EQ(good.outcome, ProfileOutcome::kSolved) << good.reason;
}

TEST(FclibProfile, ShortSolvesAreRepeatedAndTheMedianReported) {
  const FrictionContactProblem p = small_problem(3, 7);
  ProfileRunOptions o = quick();
  o.min_seconds = 10.0;      // never reached by these tiny solves ...
  o.max_repetitions = 9;     // ... so the cap decides
  const ProfileRecord r = run_profile_solve(p, by_name(profile_solvers(), "crush_gauss_seidel"), 1e-8, o);
  EXPECT_EQ(r.outcome, ProfileOutcome::kSolved) << r.reason;
  EXPECT_EQ(r.repetitions, 9);
}

// Every profile solve runs with the BLAS on one thread (Siconos' NSN_AC and PROX factorise through it). The
// solver below reports the child's OpenBLAS thread count as its iterations; without the call in
// run_profile_solve's child the pthread OpenBLAS keeps one thread per core (2 here) and this fails.
TEST(FclibProfile, SolvesRunTheBlasOnOneThread) {
  const FrictionContactProblem p = small_problem(3, 11);
  const ProfileSolver gs = by_name(profile_solvers(), "crush_gauss_seidel");
  const ProfileSolver reports{"reports_blas_threads", [&gs](const FrictionContactProblem& q, double tol) {
                                SolveAttempt a = gs.solve(q, tol);
                                a.iterations = detail::openblas_threads();
                                return a;
                              }};
  const ProfileRecord r = run_profile_solve(p, reports, 1e-8, quick());
  ASSERT_EQ(r.outcome, ProfileOutcome::kSolved) << r.reason;
  if (r.iterations < 0) GTEST_SKIP() << "the BLAS of this process is not OpenBLAS";
  EXPECT_EQ(r.iterations, 1) << "hardware threads: " << std::thread::hardware_concurrency();
}

TEST(FclibProfile, CapReachedIsNotConvergedWithTheErrorReached) {
  const FrictionContactProblem p = small_problem(8, 9);
  ProfileSolverCaps caps;
  caps.max_iterations = 1;
  const ProfileRecord r = run_profile_solve(p, by_name(profile_solvers(caps), "crush_gauss_seidel"), 1e-12, quick());
  EXPECT_EQ(r.outcome, ProfileOutcome::kNotConverged);
  EXPECT_GT(r.error, 1e-12);
  EXPECT_EQ(r.iterations, 1);
  EXPECT_NE(r.reason.find("max_sweeps"), std::string::npos) << r.reason;
}

}  // namespace
}  // namespace crush
