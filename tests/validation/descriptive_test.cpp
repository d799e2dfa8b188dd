#include "validation/stats/descriptive.h"

#include <gtest/gtest.h>

#include <cmath>

#include "validation/gsl_samples.h"

namespace crush::stats {
namespace {

using testing::GslRng;

TEST(MeanStd, KnownSmallSet) {
  // {2,4,4,4,5,5,7,9}: mean 5, sample sd sqrt(32/7). scipy: t.ppf(0.975, 7) = 2.3646242510102993,
  // chi2.ppf(0.975, 7) = 16.012764274629326, chi2.ppf(0.025, 7) = 1.689869180677355.
  const MeanStd m = mean_std({2, 4, 4, 4, 5, 5, 7, 9});
  ASSERT_EQ(m.status, Status::kOk);
  const double sd = std::sqrt(32.0 / 7.0);
  EXPECT_NEAR(m.mean, 5.0, 1e-14);
  EXPECT_NEAR(m.std_dev, sd, 1e-14);
  EXPECT_NEAR(m.ci_mean.hi, 5.0 + 2.3646242510102993 * sd / std::sqrt(8.0), 1e-9);
  EXPECT_NEAR(m.ci_std_dev.lo, sd * std::sqrt(7.0 / 16.012764274629326), 1e-9);
  EXPECT_NEAR(m.ci_std_dev.hi, sd * std::sqrt(7.0 / 1.689869180677355), 1e-9);
}

TEST(MeanStd, DegenerateCases) {
  EXPECT_EQ(mean_std({}).status, Status::kTooFewPoints);
  EXPECT_EQ(mean_std({1.0}).status, Status::kTooFewPoints);
  EXPECT_EQ(mean_std({1.0, std::nan("")}).status, Status::kInvalidInput);
  const MeanStd same = mean_std({3.0, 3.0, 3.0});
  ASSERT_EQ(same.status, Status::kOk);
  EXPECT_DOUBLE_EQ(same.std_dev, 0.0);
  EXPECT_DOUBLE_EQ(same.ci_mean.width(), 0.0);
}

TEST(MeanStd, GaussianSampleWithinThreeStandardErrors) {
  GslRng rng(31);
  const MeanStd m = mean_std(rng.gaussian(5000, 2.0, 0.5));
  ASSERT_EQ(m.status, Status::kOk);
  EXPECT_LT(std::fabs(m.mean - 2.0), 3.0 * m.se_mean);
  // sd of the sample sd is about sigma / sqrt(2 n) = 0.005: accept 3 of those.
  EXPECT_NEAR(m.std_dev, 0.5, 3.0 * 0.5 / std::sqrt(2.0 * 5000.0));
  EXPECT_TRUE(m.ci_std_dev.contains(m.std_dev));
}

TEST(Quantile, MatchesNumpyDefault) {
  // numpy.quantile([1,2,3,4], 0.25) = 1.75; numpy.quantile([3,1,4,1,5,9,2,6], 0.9) = 6.9.
  EXPECT_NEAR(quantile({1, 2, 3, 4}, 0.25).value, 1.75, 1e-14);
  EXPECT_NEAR(quantile({3, 1, 4, 1, 5, 9, 2, 6}, 0.9).value, 6.9, 1e-12);
  EXPECT_DOUBLE_EQ(quantile({7.0}, 0.3).value, 7.0);
  EXPECT_EQ(quantile({}, 0.5).status, Status::kTooFewPoints);
  EXPECT_EQ(quantile({1.0}, 1.5).status, Status::kInvalidInput);
}

TEST(WeightedEcdf, UnitWeightsGiveTheOrdinaryEcdf) {
  const WeightedEcdf e = weighted_ecdf({3.0, 1.0, 2.0, 4.0});
  ASSERT_EQ(e.status, Status::kOk);
  EXPECT_EQ(e.x, (std::vector<double>{1.0, 2.0, 3.0, 4.0}));
  EXPECT_DOUBLE_EQ(e.cdf[0], 0.25);
  EXPECT_DOUBLE_EQ(e.cdf[3], 1.0);
  EXPECT_DOUBLE_EQ(e.evaluate(0.5), 0.0);
  EXPECT_DOUBLE_EQ(e.evaluate(2.0), 0.5);
  EXPECT_DOUBLE_EQ(e.evaluate(2.5), 0.5);
  EXPECT_DOUBLE_EQ(e.evaluate(9.0), 1.0);
  EXPECT_DOUBLE_EQ(e.effective_n, 4.0);
  // Hazen plotting positions 0.125, 0.375, 0.625, 0.875: the median interpolates 2 and 3.
  EXPECT_DOUBLE_EQ(e.quantile(0.5), 2.5);
  EXPECT_DOUBLE_EQ(e.quantile(0.05), 1.0);
  EXPECT_DOUBLE_EQ(e.quantile(0.99), 4.0);
}

TEST(WeightedEcdf, WeightsAndBadInput) {
  const WeightedEcdf e = weighted_ecdf({1.0, 2.0, 3.0}, {1.0, 2.0, 1.0});
  ASSERT_EQ(e.status, Status::kOk);
  EXPECT_DOUBLE_EQ(e.cdf[0], 0.25);
  EXPECT_DOUBLE_EQ(e.cdf[1], 0.75);
  EXPECT_DOUBLE_EQ(e.quantile(0.5), 2.0);  // position of x = 2 is 0.75 - 0.5/2 = 0.5
  EXPECT_NEAR(e.effective_n, 16.0 / 6.0, 1e-14);
  EXPECT_EQ(weighted_ecdf({}).status, Status::kTooFewPoints);
  EXPECT_EQ(weighted_ecdf({1.0, 2.0}, {0.0, 0.0}).status, Status::kDegenerate);
  EXPECT_EQ(weighted_ecdf({1.0, 2.0}, {1.0, -1.0}).status, Status::kInvalidInput);
  EXPECT_EQ(weighted_ecdf({1.0, 2.0}, {1.0}).status, Status::kInvalidInput);
}

TEST(CumulativeVolumeFraction, TwoFragmentsByHand) {
  // d = 1 and 2: volumes 1 and 8 (d^3), so CVF(0.5) = 1/9 and CVF(1) = 1 on the axis d / d_max.
  const WeightedEcdf c = cumulative_volume_fraction({2.0, 1.0});
  ASSERT_EQ(c.status, Status::kOk);
  EXPECT_DOUBLE_EQ(c.x[0], 0.5);
  EXPECT_DOUBLE_EQ(c.x[1], 1.0);
  EXPECT_NEAR(c.cdf[0], 1.0 / 9.0, 1e-15);
  // Given volumes and a given d_max.
  const WeightedEcdf g = cumulative_volume_fraction({1.0, 2.0}, {3.0, 1.0}, 4.0);
  ASSERT_EQ(g.status, Status::kOk);
  EXPECT_DOUBLE_EQ(g.x[1], 0.5);
  EXPECT_DOUBLE_EQ(g.cdf[0], 0.75);
  EXPECT_EQ(cumulative_volume_fraction({1.0, 0.0}).status, Status::kNonPositive);
  EXPECT_EQ(cumulative_volume_fraction({}).status, Status::kTooFewPoints);
}

TEST(CumulativeVolumeFraction, LogNormalVolumeMedianIsShiftedByThreeSigmaSquared) {
  // If ln d ~ N(mu, s^2) by number, the d^3-weighted distribution is N(mu + 3 s^2, s^2), so the CVF median is
  // exp(mu + 3 s^2). n = 20000, s = 0.4: Kish n_eff is about n exp(-9 s^2) = 4700, the SE of the median in ln
  // about 1.25 s / sqrt(4700) = 0.007; accept 4 SE = 0.03.
  GslRng rng(5);
  const double mu = -1.0;
  const double s = 0.4;
  const std::vector<double> d = rng.lognormal(20000, mu, s);
  const WeightedEcdf c = cumulative_volume_fraction(d, {}, 1.0);
  ASSERT_EQ(c.status, Status::kOk);
  EXPECT_NEAR(std::log(c.quantile(0.5)), mu + 3.0 * s * s, 0.03);
  EXPECT_NEAR(c.effective_n, 20000.0 * std::exp(-9.0 * s * s), 0.15 * 20000.0 * std::exp(-9.0 * s * s));
}

}  // namespace
}  // namespace crush::stats
