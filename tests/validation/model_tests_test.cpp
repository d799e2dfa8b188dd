// Lilliefors (parametric-bootstrap) p-value of a fitted log-normal, and exponential against linear on the
// same response: each accepts data drawn from its model and rejects data drawn from another (fixed seeds).
#include "validation/stats/model_tests.h"

#include <gtest/gtest.h>

#include <cmath>

#include "validation/gsl_samples.h"
#include "validation/stats/goodness_of_fit.h"
#include "validation/stats/lognormal.h"

namespace crush::stats {
namespace {

using testing::GslRng;

std::vector<double> cubes(const std::vector<double>& x) {
  std::vector<double> w;
  for (double v : x) w.push_back(v * v * v);
  return w;
}

TEST(Lilliefors, LogNormalSampleIsNotRejected) {
  GslRng rng(31);
  const std::vector<double> x = rng.lognormal(400, std::log(0.1), 0.5);
  const LillieforsResult r = lilliefors_lognormal_weighted(x, std::vector<double>(x.size(), 1.0), 499, 14);
  ASSERT_EQ(r.status, Status::kOk) << to_string(r.status);
  EXPECT_GT(r.p_value, 0.05) << r.statistic;
  EXPECT_EQ(r.replicates, 499);
}

// A uniform sample on [0.05, 0.15] is not log-normal: the bootstrap rejects it at 400 points, while the
// plain Kolmogorov p-value with the fitted parameters (too large) does not.
TEST(Lilliefors, UniformSampleIsRejectedWhereThePlainKsIsNot) {
  GslRng rng(32);
  std::vector<double> x;
  for (int i = 0; i < 400; ++i) x.push_back(0.05 + 0.1 * gsl_rng_uniform(rng.get()));
  const std::vector<double> w(x.size(), 1.0);
  const LillieforsResult r = lilliefors_lognormal_weighted(x, w, 499, 14);
  ASSERT_EQ(r.status, Status::kOk);
  EXPECT_LT(r.p_value, 0.05) << r.statistic;
  const LogNormalFit f = fit_lognormal_weighted(x, w);
  const KsResult plain = ks_test_weighted(x, w, [&](double v) { return lognormal_cdf(v, f.mu, f.sigma); });
  EXPECT_GT(plain.p_value, r.p_value);  // the naive p-value is the larger one
}

TEST(Lilliefors, VolumeWeightedTwoSizesAreRejected) {
  std::vector<double> x;
  for (int i = 0; i < 200; ++i) x.push_back((i < 160 ? 0.05 : 0.1) * (1.0 + 0.01 * ((i * 37) % 11 - 5) / 5.0));
  const LillieforsResult r = lilliefors_lognormal_weighted(x, cubes(x), 199, 14);
  ASSERT_EQ(r.status, Status::kOk);
  EXPECT_LT(r.p_value, 0.05);
}

TEST(Lilliefors, SameSeedSameP) {
  GslRng rng(33);
  const std::vector<double> x = rng.lognormal(100, 0.0, 1.0);
  const std::vector<double> w(x.size(), 1.0);
  EXPECT_EQ(lilliefors_lognormal_weighted(x, w, 99, 7).p_value, lilliefors_lognormal_weighted(x, w, 99, 7).p_value);
}

TEST(Lilliefors, BadInputIsAStatus) {
  EXPECT_EQ(lilliefors_lognormal_weighted({1.0}, {1.0, 2.0}).status, Status::kInvalidInput);
  EXPECT_NE(lilliefors_lognormal_weighted({1.0}, {1.0}).status, Status::kOk);
  EXPECT_NE(lilliefors_lognormal_weighted({-1.0, 2.0, 3.0}, {1.0, 1.0, 1.0}).status, Status::kOk);
}

std::vector<double> grid(double lo, double hi, int n) {
  std::vector<double> u;
  for (int i = 0; i < n; ++i) u.push_back(lo + (hi - lo) * i / (n - 1));
  return u;
}

TEST(ExponentialAgainstLinear, ExponentialDataPreferTheExponential) {
  GslRng rng(41);
  const std::vector<double> u = grid(2.5, 4.0, 31);
  std::vector<double> a;
  for (double v : u) a.push_back(5.0 * std::exp(1.3 * v) * (1.0 + 0.02 * gsl_ran_gaussian(rng.get(), 1.0)));
  const ExpLinComparison r = compare_exponential_linear(u, a);
  ASSERT_EQ(r.status, Status::kOk);
  EXPECT_NEAR(r.rate, 1.3, 0.05);
  EXPECT_GT(r.delta_aic, 10.0);
}

TEST(ExponentialAgainstLinear, LinearDataPreferTheLine) {
  GslRng rng(42);
  const std::vector<double> u = grid(2.5, 4.0, 31);
  std::vector<double> a;
  for (double v : u) a.push_back(40.0 * (v - 1.4) + 0.5 * gsl_ran_gaussian(rng.get(), 1.0));
  const ExpLinComparison r = compare_exponential_linear(u, a);
  ASSERT_EQ(r.status, Status::kOk);
  EXPECT_LT(r.delta_aic, -2.0);
  EXPECT_NEAR(r.slope, 40.0, 1.0);
}

// The same response: a constant A (the old carried-over-window bug) is fitted exactly by both: no preference.
TEST(ExponentialAgainstLinear, ConstantResponseIsDegenerate) {
  const std::vector<double> u = grid(2.5, 4.0, 31);
  const ExpLinComparison r = compare_exponential_linear(u, std::vector<double>(u.size(), 7.0));
  EXPECT_EQ(r.status, Status::kDegenerate);
  EXPECT_EQ(compare_exponential_linear({1.0, 2.0}, {1.0, 2.0}).status, Status::kTooFewPoints);
}

}  // namespace
}  // namespace crush::stats
