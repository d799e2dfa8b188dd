// Dolan-More arithmetic (reference/perf_profile.h) on synthetic timings: ratios, ties, failures, a solver
// that solves nothing, problems no solver solves, the time floor and malformed tables.
#include "reference/perf_profile.h"

#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

namespace crush {
namespace {

const double kFail = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

TEST(PerformanceProfile, RatiosToTheBestTime) {
  // 3 problems x 2 solvers.
  const PerformanceProfile p = performance_profile({{1.0, 2.0}, {4.0, 1.0}, {3.0, 3.0}});
  ASSERT_EQ(p.problems, 3);
  ASSERT_EQ(p.solvers, 2);
  EXPECT_DOUBLE_EQ(p.ratio[0][0], 1.0);
  EXPECT_DOUBLE_EQ(p.ratio[1][0], 2.0);
  EXPECT_DOUBLE_EQ(p.ratio[0][1], 4.0);
  EXPECT_DOUBLE_EQ(p.ratio[1][1], 1.0);
  // A tie: both are the best.
  EXPECT_DOUBLE_EQ(p.ratio[0][2], 1.0);
  EXPECT_DOUBLE_EQ(p.ratio[1][2], 1.0);
  EXPECT_DOUBLE_EQ(p.rho(0, 1.0), 2.0 / 3.0);   // fastest on problem 0 and tied on 2
  EXPECT_DOUBLE_EQ(p.rho(1, 1.0), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(p.rho(0, 3.999), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(p.rho(0, 4.0), 1.0);          // <= tau, inclusive
  EXPECT_DOUBLE_EQ(p.rho(1, 2.0), 1.0);
  EXPECT_EQ(p.solved[0], 3);
  EXPECT_EQ(p.unsolved_by_all, 0);
  EXPECT_EQ(p.sorted_ratios(0), (std::vector<double>{1.0, 1.0, 4.0}));
}

TEST(PerformanceProfile, FailuresAndASolverThatSolvesNothing) {
  // Solver 2 fails everywhere (NaN, +inf, negative); problem 2 is solved by nobody.
  const PerformanceProfile p =
      performance_profile({{2.0, kFail, kFail}, {kFail, 5.0, kInf}, {kFail, kFail, -1.0}, {1.0, 3.0, kFail}});
  ASSERT_EQ(p.problems, 4);
  EXPECT_EQ(p.unsolved_by_all, 1);
  EXPECT_EQ(p.solved, (std::vector<int>{2, 2, 0}));
  // Problem 1: only solver 1 solved it, so it is the best there (ratio 1) however slow.
  EXPECT_DOUBLE_EQ(p.ratio[1][1], 1.0);
  EXPECT_TRUE(std::isinf(p.ratio[0][1]));
  EXPECT_DOUBLE_EQ(p.ratio[1][3], 3.0);
  for (double tau : {1.0, 10.0, 1e6, kInf}) {
    EXPECT_EQ(p.rho(2, tau), 0.0) << tau;
  }
  EXPECT_TRUE(p.sorted_ratios(2).empty());
  // The unsolved problem stays in the denominator: the curves end at 2/4, not 2/3.
  EXPECT_DOUBLE_EQ(p.rho(0, 1e6), 0.5);
  EXPECT_DOUBLE_EQ(p.rho(1, 1e6), 0.5);
  EXPECT_DOUBLE_EQ(p.rho(0, 1.0), 0.5);   // best on problems 0 and 3
  EXPECT_DOUBLE_EQ(p.rho(1, 1.0), 0.25);  // best (alone) on problem 1
  for (const auto& row : p.ratio) EXPECT_TRUE(std::isinf(row[2]));
}

TEST(PerformanceProfile, RhoIsNonDecreasingAndEndsAtTheSolvedFraction) {
  const std::vector<std::vector<double>> t = {{0.1, 0.2, 0.3}, {0.5, kFail, 0.05}, {2.0, 1.0, kFail}, {kFail, 7.0, 0.7}};
  const PerformanceProfile p = performance_profile(t);
  for (int s = 0; s < p.solvers; ++s) {
    double prev = 0.0;
    for (double tau = 1.0; tau < 1e4; tau *= 1.3) {
      const double r = p.rho(s, tau);
      EXPECT_GE(r, prev);
      prev = r;
    }
    EXPECT_DOUBLE_EQ(p.rho(s, kInf), static_cast<double>(p.solved[static_cast<std::size_t>(s)]) / p.problems);
  }
}

TEST(PerformanceProfile, TimeFloorAvoidsDivisionByZero) {
  const PerformanceProfile p = performance_profile({{0.0, 2e-9}}, 1e-9);
  EXPECT_DOUBLE_EQ(p.ratio[0][0], 1.0);
  EXPECT_DOUBLE_EQ(p.ratio[1][0], 2.0);
  EXPECT_EQ(p.solved[0], 1);   // a zero time is a solve (faster than the clock), not a failure
}

TEST(PerformanceProfile, EmptyAndRaggedTables) {
  const PerformanceProfile empty = performance_profile({});
  EXPECT_EQ(empty.problems, 0);
  EXPECT_EQ(empty.rho(0, 2.0), 0.0);
  const PerformanceProfile ragged = performance_profile({{1.0, 2.0}, {1.0}});
  EXPECT_EQ(ragged.problems, 0);
  EXPECT_EQ(ragged.solvers, 0);
  EXPECT_EQ(ragged.rho(0, 2.0), 0.0);
}

}  // namespace
}  // namespace crush
