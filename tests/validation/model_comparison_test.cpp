#include "validation/stats/model_comparison.h"

#include <gtest/gtest.h>

#include <cmath>

#include "validation/gsl_samples.h"

namespace crush::stats {
namespace {

using testing::GslRng;

TEST(Vuong, PrefersLogNormalOnLogNormalData) {
  // Single-grain-like sizes: LN(mu = ln 0.3, sigma = 0.5), 5000 fragments, range [0.1, 1] (d / d_max).
  GslRng rng(20);
  const std::vector<double> x = rng.lognormal(5000, std::log(0.3), 0.5);
  const VuongResult r = compare_lognormal_power_law(x, 0.1, 1.0);
  ASSERT_EQ(r.status, Status::kOk) << to_string(r.status);
  EXPECT_EQ(r.preferred, PreferredModel::kLogNormal) << r.normalized_ratio;
  EXPECT_GT(r.normalized_ratio, 3.0);
  EXPECT_LT(r.p_value, 1e-3);
  EXPECT_EQ(r.lognormal.status, Status::kOk);
  EXPECT_NEAR(r.lognormal.mu, std::log(0.3), 0.05);  // sd of mu_hat ~ 0.5/sqrt(5000) = 0.007
}

TEST(Vuong, PrefersPowerLawOnPowerLawData) {
  // Packed-bed-like sizes: x^-2.5 from x_min = 0.2 (the paper fits d > 0.2 d_max), 5000 fragments, x_max = inf.
  GslRng rng(21);
  const std::vector<double> x = rng.power_law(5000, 2.5, 0.2);
  const VuongResult r = compare_lognormal_power_law(x, 0.2);
  ASSERT_EQ(r.status, Status::kOk) << to_string(r.status);
  EXPECT_EQ(r.preferred, PreferredModel::kPowerLaw) << r.normalized_ratio;
  EXPECT_LT(r.normalized_ratio, -3.0);
  EXPECT_EQ(r.lognormal.status, Status::kAtBoundary);  // the log-normal's median is pinned at x_min
  EXPECT_LT(std::fabs(r.power_law.alpha - 2.5), 3.0 * r.power_law.se_alpha);
}

TEST(Vuong, WithoutTheMedianConstraintPowerLawDataLeaveTheTestVoid) {
  // The documented reason for the constraint: a free truncated log-normal on power-law data degenerates into a
  // power law (mu far below ln x_min), the two models coincide and Vuong's z is ~ 0 (undecided). Measured
  // while developing on this seed: mu = -7e4, z = -0.31.
  GslRng rng(21);
  const std::vector<double> x = rng.power_law(5000, 2.5, 0.2);
  VuongOptions free_fit;
  free_fit.constrain_lognormal_median = false;
  const VuongResult r = compare_lognormal_power_law(x, 0.2, kInfinity, free_fit);
  if (r.status == Status::kOk) {
    EXPECT_EQ(r.preferred, PreferredModel::kUndecided) << r.normalized_ratio;
    EXPECT_LT(r.lognormal.mu, std::log(0.2) - 10.0);
  } else {
    EXPECT_EQ(r.status, Status::kNotConverged);
  }
}

TEST(Vuong, PowerLawPreferredAlsoWithAnUpperCutoff) {
  // x^-2.5 truncated to [0.2, 1] (the paper's d / d_max <= 1), drawn by rejection from the Pareto sampler.
  GslRng rng(22);
  std::vector<double> x;
  while (x.size() < 5000) {
    const double v = gsl_ran_pareto(rng.get(), 1.5, 0.2);
    if (v <= 1.0) x.push_back(v);
  }
  const VuongResult r = compare_lognormal_power_law(x, 0.2, 1.0);
  ASSERT_EQ(r.status, Status::kOk) << to_string(r.status);
  EXPECT_EQ(r.preferred, PreferredModel::kPowerLaw) << r.normalized_ratio;
  EXPECT_LT(std::fabs(r.power_law.alpha - 2.5), 3.0 * r.power_law.se_alpha);
}

TEST(Vuong, SmallSamplesAreUndecidedNotWrong) {
  // 30 log-normal points over a narrow range: the two laws are hard to tell apart; the test must not claim a
  // strong preference for the wrong model (p for the power law would need z < -1.96).
  GslRng rng(23);
  const VuongResult r = compare_lognormal_power_law(rng.lognormal(30, 0.0, 1.0), 0.05, 20.0);
  ASSERT_EQ(r.status, Status::kOk) << to_string(r.status);
  EXPECT_NE(r.preferred, PreferredModel::kPowerLaw);
}

TEST(Vuong, DegenerateInput) {
  EXPECT_EQ(compare_lognormal_power_law({1.0, 2.0, 3.0}, 0.0).status, Status::kNonPositive);
  EXPECT_EQ(compare_lognormal_power_law({1.0, 2.0, 3.0}, 1.0).status, Status::kTooFewPoints);
  EXPECT_EQ(compare_lognormal_power_law({}, 1.0).status, Status::kTooFewPoints);
  EXPECT_EQ(compare_lognormal_power_law(std::vector<double>(20, 2.0), 2.0).status, Status::kDegenerate);
  VuongOptions bad;
  bad.significance = 2.0;
  EXPECT_EQ(compare_lognormal_power_law({1.0, 2.0}, 1.0, kInfinity, bad).status, Status::kInvalidInput);
  EXPECT_EQ(to_string(PreferredModel::kUndecided), "undecided");
}

}  // namespace
}  // namespace crush::stats
