#include "validation/stats/lognormal.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "validation/gsl_samples.h"

namespace crush::stats {
namespace {

using testing::GslRng;

TEST(LogNormalMle, SmallSampleByHand) {
  // numpy: mean(log x) = -0.034631760057453755, std(log x) (divisor n) = 0.6979405094095962.
  const LogNormalFit f = fit_lognormal({0.61, 1.32, 0.27, 2.05, 0.88, 1.71, 0.45, 3.10, 1.05, 0.72});
  ASSERT_EQ(f.status, Status::kOk) << to_string(f.status);
  EXPECT_NEAR(f.mu, -0.034631760057453755, 1e-14);
  EXPECT_NEAR(f.sigma, 0.6979405094095962, 1e-14);
  EXPECT_NEAR(f.se_mu, f.sigma / std::sqrt(10.0), 1e-15);
  EXPECT_TRUE(f.ci_mu.contains(f.mu));
  EXPECT_TRUE(f.ci_sigma.contains(f.sigma));
  EXPECT_TRUE(std::isfinite(f.log_likelihood));
}

TEST(LogNormalMle, RecoversParametersWithinThreeStandardErrors) {
  // n = 5000 from LN(-1.2, 0.45): the MLE is normal to good accuracy, so |error| < 3 SE has probability 0.997.
  GslRng rng(1);
  const LogNormalFit f = fit_lognormal(rng.lognormal(5000, -1.2, 0.45));
  ASSERT_EQ(f.status, Status::kOk);
  EXPECT_LT(std::fabs(f.mu + 1.2), 3.0 * f.se_mu);
  EXPECT_LT(std::fabs(f.sigma - 0.45), 3.0 * f.se_sigma);
}

TEST(LogNormalMle, ExactIntervalsCoverAtTheNominalRate) {
  // 400 samples of n = 15: coverage count ~ Binomial(400, 0.95) (mean 380, sd 4.36); accept 4 sd.
  GslRng rng(2);
  int cover_mu = 0;
  int cover_sigma = 0;
  for (int run = 0; run < 400; ++run) {
    const LogNormalFit f = fit_lognormal(rng.lognormal(15, 0.3, 0.8));
    ASSERT_EQ(f.status, Status::kOk);
    cover_mu += f.ci_mu.contains(0.3) ? 1 : 0;
    cover_sigma += f.ci_sigma.contains(0.8) ? 1 : 0;
  }
  EXPECT_NEAR(cover_mu, 380, 4 * 4.36);
  EXPECT_NEAR(cover_sigma, 380, 4 * 4.36);
}

TEST(LogNormalMle, VolumeWeightedFitShiftsMuByThreeSigmaSquared) {
  // d ~ LN(mu, s) by number => d^3-weighted LN(mu + 3 s^2, s). Kish n_eff ~ n exp(-9 s^2) = 20000 * 0.44;
  // accept 4 Kish standard errors.
  GslRng rng(3);
  const double mu = -1.5;
  const double s = 0.3;
  const std::vector<double> d = rng.lognormal(20000, mu, s);
  std::vector<double> v;
  for (double e : d) v.push_back(e * e * e);
  const LogNormalFit f = fit_lognormal_weighted(d, v);
  ASSERT_EQ(f.status, Status::kOk);
  EXPECT_NEAR(f.effective_n, 20000.0 * std::exp(-9.0 * s * s), 0.1 * 20000.0 * std::exp(-9.0 * s * s));
  EXPECT_LT(std::fabs(f.mu - (mu + 3.0 * s * s)), 4.0 * f.se_mu);
  EXPECT_LT(std::fabs(f.sigma - s), 4.0 * f.se_sigma);
  EXPECT_TRUE(std::isnan(f.log_likelihood));  // not defined for weighted fits
}

TEST(LogNormalMle, DegenerateInput) {
  EXPECT_EQ(fit_lognormal({}).status, Status::kTooFewPoints);
  EXPECT_EQ(fit_lognormal({1.0}).status, Status::kTooFewPoints);
  EXPECT_EQ(fit_lognormal({2.0, 2.0, 2.0}).status, Status::kDegenerate);
  EXPECT_EQ(fit_lognormal({1.0, 0.0, 2.0}).status, Status::kNonPositive);
  EXPECT_EQ(fit_lognormal({1.0, -3.0}).status, Status::kNonPositive);
  EXPECT_EQ(fit_lognormal({1.0, std::nan("")}).status, Status::kInvalidInput);
  EXPECT_EQ(fit_lognormal_weighted({1.0, 2.0}, {1.0}).status, Status::kInvalidInput);
  EXPECT_EQ(fit_lognormal_weighted({1.0, 2.0}, {0.0, 0.0}).status, Status::kDegenerate);
  EXPECT_EQ(fit_lognormal_weighted({1.0, 2.0, 3.0}, {1.0, 0.0, 0.0}).status, Status::kDegenerate);
}

TEST(LogNormalTests, AcceptsLogNormalRejectsPowerLaw) {
  // Fixed seeds. On its own model AD (case 3) and KS should not reject at 1%; on a Pareto sample AD must.
  GslRng rng(4);
  const std::vector<double> ln = rng.lognormal(2000, -0.7, 0.5);
  const LogNormalFit f = fit_lognormal(ln);
  ASSERT_EQ(f.status, Status::kOk);
  const KsResult ks = lognormal_ks_test(ln, f.mu, f.sigma);
  ASSERT_EQ(ks.status, Status::kOk);
  EXPECT_GT(ks.p_value, 0.01);
  const AdResult ad = lognormal_ad_test_estimated(ln);
  ASSERT_EQ(ad.status, Status::kOk);
  EXPECT_GT(ad.p_value, 0.01);
  const AdResult ad_pl = lognormal_ad_test_estimated(rng.power_law(2000, 2.5, 0.2));
  ASSERT_EQ(ad_pl.status, Status::kOk);
  EXPECT_LT(ad_pl.p_value, 1e-3);
  EXPECT_EQ(lognormal_ks_test(ln, 0.0, -1.0).status, Status::kInvalidInput);
}

TEST(TruncatedLogNormal, DensityIntegratesToOneOnItsRange) {
  // Trapezoid in ln x on [0.5, 5] with 20000 steps: error ~ 1e-9.
  const double lo = 0.5;
  const double hi = 5.0;
  const int steps = 20000;
  const double h = std::log(hi / lo) / steps;
  double integral = 0.0;
  for (int i = 0; i <= steps; ++i) {
    const double x = (i == steps) ? hi : lo * std::exp(h * i);  // exact end: rounding must not leave the range
    const double f = std::exp(lognormal_truncated_log_pdf(x, 0.3, 0.9, lo, hi)) * x;  // dx = x d(ln x)
    integral += (i == 0 || i == steps) ? 0.5 * f : f;
  }
  EXPECT_NEAR(integral * h, 1.0, 1e-8);
  EXPECT_EQ(lognormal_truncated_log_pdf(0.4, 0.3, 0.9, lo, hi), -std::numeric_limits<double>::infinity());
  // Far tail of the normalisation: finite where a naive Phi(b) - Phi(a) would be 0 - 0.
  EXPECT_TRUE(std::isfinite(lognormal_truncated_log_pdf(1e6, 0.0, 0.5, 1e5, 1e7)));
}

TEST(TruncatedLogNormal, RecoversParametersFromATruncatedSample) {
  // LN(0, 0.8) kept on [0.5, 4] (about 72% of the mass); ~14000 points in range. The spread of the truncated
  // MLE over seeds, measured while developing with 20 seeds, was sd(mu) = 0.013, sd(sigma) = 0.014; accept
  // 0.06 for both (over 4 sd). The untruncated fit of the same points is visibly biased (sigma too small).
  GslRng rng(5);
  const std::vector<double> all = rng.lognormal(20000, 0.0, 0.8);
  const TruncatedLogNormalFit t = fit_lognormal_truncated(all, 0.5, 4.0);
  ASSERT_EQ(t.status, Status::kOk) << to_string(t.status);
  EXPECT_NEAR(t.mu, 0.0, 0.06);
  EXPECT_NEAR(t.sigma, 0.8, 0.06);
  std::vector<double> inside;
  for (double v : all) {
    if (v >= 0.5 && v <= 4.0) inside.push_back(v);
  }
  EXPECT_EQ(t.n, static_cast<int>(inside.size()));
  EXPECT_LT(fit_lognormal(inside).sigma, 0.7);
}

TEST(TruncatedLogNormal, PowerLawDataEndsOnTheMedianConstraint) {
  // On Pareto data the free fit runs off towards a power law (mu -> -inf); with the constraint it stops at
  // mu = ln x_min and says so.
  GslRng rng(6);
  const std::vector<double> pl = rng.power_law(5000, 2.5, 1.0);
  const TruncatedLogNormalFit c = fit_lognormal_truncated(pl, 1.0, std::numeric_limits<double>::infinity());
  ASSERT_EQ(c.status, Status::kAtBoundary) << to_string(c.status);
  EXPECT_DOUBLE_EQ(c.mu, 0.0);
  const TruncatedLogNormalFit f = fit_lognormal_truncated(pl, 1.0, std::numeric_limits<double>::infinity(), false);
  if (f.status == Status::kOk) {
    EXPECT_LT(f.mu, 0.0);  // if the free fit stops at all, its median is below x_min
  }
}

TEST(TruncatedLogNormal, DegenerateInput) {
  EXPECT_EQ(fit_lognormal_truncated({1.0, 2.0}, 0.0, 3.0).status, Status::kNonPositive);
  EXPECT_EQ(fit_lognormal_truncated({1.0, 2.0}, 3.0, 1.0).status, Status::kInvalidInput);
  EXPECT_EQ(fit_lognormal_truncated({1.0, 2.0, 10.0}, 1.5, 3.0).status, Status::kTooFewPoints);
  EXPECT_EQ(fit_lognormal_truncated({2.0, 2.0, 2.0}, 1.0, 3.0).status, Status::kDegenerate);
}

}  // namespace
}  // namespace crush::stats
