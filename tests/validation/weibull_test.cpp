#include "validation/stats/weibull.h"

#include <gtest/gtest.h>

#include <cmath>

#include "solver/common/constants.h"
#include "validation/gsl_samples.h"

namespace crush::stats {
namespace {

using testing::GslRng;

TEST(WeibullMle, SmallSampleMatchesScipy) {
  // scipy.stats.weibull_min.fit(x, floc=0) = (3.0013018043512076, 0, 1.4591219829332305) (scipy 1.10.1,
  // a numerical optimiser: agreement to ~1e-5 is what its tolerance allows).
  const WeibullFit f = fit_weibull({1.2, 0.8, 1.9, 1.4, 0.6, 1.1, 1.6, 0.9, 1.3, 2.2});
  ASSERT_EQ(f.status, Status::kOk) << to_string(f.status);
  EXPECT_NEAR(f.shape, 3.0013018043512076, 1e-4);
  EXPECT_NEAR(f.scale, 1.4591219829332305, 1e-4);
  EXPECT_TRUE(f.ci_shape.contains(f.shape));
  EXPECT_GT(f.ci_shape.lo, 0.0);
}

TEST(WeibullMle, RecoversModulusOfThePaperWithinThreeStandardErrors) {
  // m = 3 (Table I), scale 20 (MPa-like), n = 3000: Fisher SE of m ~ 0.78 * 3 / sqrt(3000) = 0.043.
  GslRng rng(40);
  const WeibullFit f = fit_weibull(rng.weibull(3000, 3.0, 20.0));
  ASSERT_EQ(f.status, Status::kOk);
  EXPECT_LT(std::fabs(f.shape - 3.0), 3.0 * f.se_shape);
  EXPECT_LT(std::fabs(f.scale - 20.0), 3.0 * f.se_scale);
  EXPECT_NEAR(f.se_shape, 3.0 * std::sqrt(6.0 / (kPi * kPi * 3000.0)), 0.05 * f.se_shape);
}

TEST(WeibullMle, ScaleInvarianceAndNoOverflow) {
  // Multiplying the data by 1e200 multiplies the scale by 1e200 and leaves the shape unchanged: the profile
  // equation works on x / max x, so nothing overflows even at shape 50.
  GslRng rng(41);
  std::vector<double> x = rng.weibull(500, 50.0, 1.0);
  const WeibullFit a = fit_weibull(x);
  for (double& v : x) v *= 1e200;
  const WeibullFit b = fit_weibull(x);
  ASSERT_EQ(a.status, Status::kOk);
  ASSERT_EQ(b.status, Status::kOk);
  EXPECT_NEAR(a.shape, b.shape, 1e-9 * a.shape);
  EXPECT_NEAR(b.scale / a.scale, 1e200, 1e-9 * 1e200);
  EXPECT_LT(std::fabs(a.shape - 50.0), 3.0 * a.se_shape);
}

TEST(WeibullMle, IntervalCoverageForModerateSamples) {
  // 400 samples of n = 50, m = 3: the asymptotic interval is not exact at n = 50 (the MLE is biased upwards by
  // ~3%), so its coverage is somewhat below 95%; accept [0.88, 0.98] of 400 (binomial sd 0.011).
  GslRng rng(42);
  int covered = 0;
  for (int run = 0; run < 400; ++run) {
    const WeibullFit f = fit_weibull(rng.weibull(50, 3.0, 1.0));
    ASSERT_EQ(f.status, Status::kOk);
    covered += f.ci_shape.contains(3.0) ? 1 : 0;
  }
  EXPECT_GE(covered, 352);
  EXPECT_LE(covered, 392);
}

TEST(WeibullMle, DegenerateInput) {
  EXPECT_EQ(fit_weibull({}).status, Status::kTooFewPoints);
  EXPECT_EQ(fit_weibull({1.0}).status, Status::kTooFewPoints);
  EXPECT_EQ(fit_weibull({2.0, 2.0, 2.0}).status, Status::kDegenerate);
  EXPECT_EQ(fit_weibull({1.0, 0.0}).status, Status::kNonPositive);
  EXPECT_EQ(fit_weibull({1.0, -2.0}).status, Status::kNonPositive);
  EXPECT_EQ(fit_weibull({1.0, std::nan("")}).status, Status::kInvalidInput);
  EXPECT_DOUBLE_EQ(weibull_cdf(0.0, 3.0, 1.0), 0.0);
  EXPECT_NEAR(weibull_cdf(1.0, 3.0, 1.0), 1.0 - std::exp(-1.0), 1e-15);
}

}  // namespace
}  // namespace crush::stats
