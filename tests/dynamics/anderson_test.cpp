#include "solver/dynamics/anderson.h"

#include <gtest/gtest.h>

#include <cmath>

namespace crush::detail {
namespace {

// A linear contraction x <- A x + b with A = diag(0.9, 0.5, -0.7): fixed point x* = (I - A)^-1 b.
Eigen::VectorXd linear_map(const Eigen::VectorXd& x) {
  Eigen::VectorXd g(3);
  g << 0.9 * x(0) + 1.0, 0.5 * x(1) - 2.0, -0.7 * x(2) + 0.5;
  return g;
}

Eigen::VectorXd fixed_point() {
  Eigen::VectorXd x(3);
  x << 1.0 / 0.1, -2.0 / 0.5, 0.5 / 1.7;
  return x;
}

TEST(AndersonAcceleration, FirstProposalIsThePlainImage) {
  AndersonAcceleration aa(5);
  const Eigen::VectorXd x = Eigen::VectorXd::Zero(3);
  const Eigen::VectorXd g = linear_map(x);
  Eigen::VectorXd out;
  EXPECT_FALSE(aa.propose(x, g, out));
  EXPECT_EQ(out, g);
  EXPECT_EQ(aa.history(), 0);
}

TEST(AndersonAcceleration, MemoryZeroNeverExtrapolates) {
  AndersonAcceleration aa(0);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(3), out;
  for (int k = 0; k < 5; ++k) {
    const Eigen::VectorXd g = linear_map(x);
    EXPECT_FALSE(aa.propose(x, g, out));
    EXPECT_EQ(out, g);
    x = out;
  }
  EXPECT_EQ(aa.history(), 0);
}

// On a linear map in R^3, type-II Anderson with memory >= 3 is GMRES in disguise: exact (to rounding) after
// at most n + 1 = 4 extrapolations. Plain iteration is still 0.9^5 ~ 0.6 of its first error off then.
TEST(AndersonAcceleration, SolvesALinearMapInNPlusOneSteps) {
  AndersonAcceleration aa(3);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(3), plain = x, out;
  for (int k = 0; k < 5; ++k) {
    aa.propose(x, linear_map(x), out);
    x = out;
    plain = linear_map(plain);
  }
  EXPECT_LT((x - fixed_point()).norm(), 1e-10 * fixed_point().norm());
  EXPECT_GT((plain - fixed_point()).norm(), 0.5 * fixed_point().norm());
}

TEST(AndersonAcceleration, HistoryIsBoundedByTheMemory) {
  AndersonAcceleration aa(2);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(3), out;
  for (int k = 0; k < 6; ++k) {
    aa.propose(x, linear_map(x), out);
    x = 0.5 * (x + out);   // any sequence of iterates
  }
  EXPECT_EQ(aa.history(), 2);
}

TEST(AndersonAcceleration, ResetAndSizeChangeForgetTheHistory) {
  AndersonAcceleration aa(4);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(3), out;
  for (int k = 0; k < 3; ++k) {
    aa.propose(x, linear_map(x), out);
    x = out;
  }
  ASSERT_GT(aa.history(), 0);
  aa.reset();
  const Eigen::VectorXd g = linear_map(x);
  EXPECT_FALSE(aa.propose(x, g, out));
  EXPECT_EQ(out, g);
  aa.propose(out, linear_map(out), out);
  ASSERT_GT(aa.history(), 0);
  const Eigen::VectorXd y = Eigen::VectorXd::Ones(2), gy = 2.0 * y;
  EXPECT_FALSE(aa.propose(y, gy, out));
  EXPECT_EQ(out, gy);
  EXPECT_EQ(aa.history(), 0);
}

// A repeated pair gives zero differences, a least-squares problem without a finite answer: the proposal is
// the plain image (never NaN).
TEST(AndersonAcceleration, DegenerateHistoryGivesThePlainImage) {
  AndersonAcceleration aa(3);
  const Eigen::VectorXd x = Eigen::VectorXd::Zero(3), g = linear_map(x);
  Eigen::VectorXd out;
  aa.propose(x, g, out);
  aa.propose(x, g, out);   // zero differences: gamma is 0 or not finite, either way the plain image
  ASSERT_TRUE(out.allFinite());
  EXPECT_EQ(out, g);
}

TEST(AndersonAcceleration, SameInputsSameBits) {
  Eigen::VectorXd a_out, b_out;
  for (Eigen::VectorXd* out : {&a_out, &b_out}) {
    AndersonAcceleration aa(3);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(3);
    for (int k = 0; k < 4; ++k) {
      aa.propose(x, linear_map(x), *out);
      x = *out;
    }
  }
  EXPECT_EQ(a_out, b_out);
}

}  // namespace
}  // namespace crush::detail
