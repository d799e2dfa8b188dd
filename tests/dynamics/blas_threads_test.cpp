// The BLAS under UMFPACK runs on one thread (solver/dynamics/blas_threads.h).
#include "solver/dynamics/blas_threads.h"

#include <gtest/gtest.h>

#include <thread>

#include "solver/dynamics/friction_solver.h"
#include "tests/dynamics/friction_test_problems.h"

namespace crush {
namespace {

using test::random_body_form;

// Solves a random body-form problem by prox Newton with the options `set` adds, to 1e-9 (converged), and
// returns the result; the BLAS's thread count is then read by the caller.
template <class Set>
FrictionSolverResult solve_random(std::uint64_t seed, const Set& set) {
  Rng rng(seed);
  const FrictionContactProblem p = random_body_form(rng, 12, 200, 0.4);
  FrictionSolverOptions o;
  o.method = FrictionMethod::kProxNewton;
  o.tolerance = 1e-9;
  set(o);
  Eigen::VectorXd r, u;
  const FrictionSolverResult res = solve_friction_contact(p, o, r, u);
  EXPECT_EQ(res.status, FrictionSolveStatus::kConverged) << res.error;
  return res;
}

// A body-form solve factorised by UMFPACK leaves an OpenBLAS on one thread. Without the call in UmfpackLu, the
// pthread OpenBLAS that install-deps brings keeps one thread per core (2 here), and this fails. With another
// BLAS there is nothing to check.
TEST(BlasThreads, UmfpackSolveLeavesOpenBlasOnOneThread) {
  const FrictionSolverResult res = solve_random(31, [](FrictionSolverOptions& o) {
    o.body_inner = BodyInnerSolver::kAlartCurnier;
    o.body_factorisation = BodyFactorisation::kUmfpack;
  });
  EXPECT_GT(res.umfpack_factorisations, 0);
  const int threads = detail::openblas_threads();
  if (threads < 0) GTEST_SKIP() << "the BLAS of this process is not OpenBLAS";
  EXPECT_EQ(threads, 1) << "hardware threads: " << std::thread::hardware_concurrency();
  EXPECT_TRUE(detail::use_single_threaded_blas());   // idempotent: found again, still one thread
  EXPECT_EQ(detail::openblas_threads(), 1);
}

// The same for CHOLMOD, which the augmented Lagrangian's Hessians take above a threshold (0 here). Under ctest
// each test runs in its own process (gtest_discover_tests), so this one sees only CHOLMOD's call (without it,
// it fails as the one above does).
TEST(BlasThreads, CholmodSolveLeavesOpenBlasOnOneThread) {
  const FrictionSolverResult res = solve_random(37, [](FrictionSolverOptions& o) {
    o.body_inner = BodyInnerSolver::kPrimalAugmentedLagrangian;
    o.primal_factorisation = PrimalFactorisation::kAuto;
    o.cholmod_flops_per_row = 0.0;
  });
  EXPECT_GT(res.cholmod_factorisations, 0);
  EXPECT_EQ(res.umfpack_factorisations, 0);
  const int threads = detail::openblas_threads();
  if (threads < 0) GTEST_SKIP() << "the BLAS of this process is not OpenBLAS";
  EXPECT_EQ(threads, 1) << "hardware threads: " << std::thread::hardware_concurrency();
}

}  // namespace
}  // namespace crush
