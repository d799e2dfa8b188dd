#include "validation/stats/power_law.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "validation/gsl_samples.h"

namespace crush::stats {
namespace {

using testing::GslRng;

// Inverse-CDF draw from x^-alpha on [x_min, x_max] (any alpha, x_max finite).
std::vector<double> truncated_power_law(const GslRng& rng, std::size_t n, double alpha, double x_min,
                                        double x_max) {
  return rng.draw(n, [=](gsl_rng* r) {
    const double u = gsl_rng_uniform(r);
    if (alpha == 1.0) return x_min * std::pow(x_max / x_min, u);
    const double a = std::pow(x_min, 1.0 - alpha);
    const double b = std::pow(x_max, 1.0 - alpha);
    return std::pow(a + u * (b - a), 1.0 / (1.0 - alpha));
  });
}

double integrate_pdf(double alpha, double x_min, double x_max) {
  // Trapezoid in ln x, 20000 steps: error ~ 1e-9 for these smooth integrands.
  const int steps = 20000;
  const double h = std::log(x_max / x_min) / steps;
  double s = 0.0;
  for (int i = 0; i <= steps; ++i) {
    const double x = (i == steps) ? x_max : x_min * std::exp(h * i);  // exact end: rounding must not leave the range
    const double f = std::exp(power_law_log_pdf(x, alpha, x_min, x_max)) * x;
    s += (i == 0 || i == steps) ? 0.5 * f : f;
  }
  return s * h;
}

TEST(PowerLawMle, HandComputedCase) {
  // x = 1, e, e^2 with x_min = 1: sum ln(x/x_min) = 3, alpha = 1 + 3/3 = 2, SE = 1/sqrt(3).
  const PowerLawFit f = fit_power_law({1.0, std::exp(1.0), std::exp(2.0), 0.5}, 1.0);
  ASSERT_EQ(f.status, Status::kOk);
  EXPECT_EQ(f.n, 3);  // 0.5 is below x_min and ignored
  EXPECT_NEAR(f.alpha, 2.0, 1e-14);
  EXPECT_NEAR(f.se_alpha, 1.0 / std::sqrt(3.0), 1e-14);
}

TEST(PowerLawMle, RecoversParetoExponentWithinThreeStandardErrors) {
  // Clauset's alpha_hat is asymptotically normal with SE (alpha - 1)/sqrt(n): |error| < 3 SE w.p. 0.997.
  GslRng rng(10);
  const PowerLawFit f = fit_power_law(rng.power_law(5000, 2.5, 1.0), 1.0);
  ASSERT_EQ(f.status, Status::kOk);
  EXPECT_LT(std::fabs(f.alpha - 2.5), 3.0 * f.se_alpha);
  EXPECT_TRUE(f.ci_alpha.contains(f.alpha));
  EXPECT_LT(f.ks_distance, 0.03);  // KS distance of 5000 points to their own law: ~ 1/sqrt(n) scale
}

TEST(PowerLawMle, TruncatedFitRecoversExponentsOnBothSidesOfOne) {
  // Samples from x^-alpha on [1, 10] for alpha = 2.5, 1 (the series branch) and 0.5 (only possible with a
  // cut-off). SE from the Fisher information; accept 3 SE.
  for (double alpha : {2.5, 1.0, 0.5}) {
    GslRng rng(11);
    const PowerLawFit f = fit_power_law(truncated_power_law(rng, 4000, alpha, 1.0, 10.0), 1.0, 10.0);
    ASSERT_EQ(f.status, Status::kOk) << alpha;
    EXPECT_LT(std::fabs(f.alpha - alpha), 3.0 * f.se_alpha) << alpha << " got " << f.alpha;
  }
  // The untruncated estimator on the same truncated data is biased high (it explains the missing tail by a
  // steeper law); the bias is many SE.
  GslRng rng(11);
  const std::vector<double> x = truncated_power_law(rng, 4000, 2.5, 1.0, 10.0);
  const PowerLawFit wrong = fit_power_law(x, 1.0);
  const PowerLawFit right = fit_power_law(x, 1.0, 10.0);
  EXPECT_GT(wrong.alpha - right.alpha, 5.0 * right.se_alpha);
}

TEST(PowerLawMle, TruncatedSeApproachesUntruncatedForAWideRange) {
  // With x_max / x_min = 1e12 the cut-off is irrelevant for alpha = 2.5: same alpha and SE to < 1e-6.
  GslRng rng(12);
  const std::vector<double> x = rng.power_law(3000, 2.5, 1.0);
  const PowerLawFit a = fit_power_law(x, 1.0);
  const PowerLawFit b = fit_power_law(x, 1.0, 1e12);
  ASSERT_EQ(b.status, Status::kOk);
  // Points beyond 1e12 are astronomically unlikely (P ~ 1e-18), so both fits see the same data.
  EXPECT_EQ(a.n, b.n);
  EXPECT_NEAR(a.alpha, b.alpha, 1e-6);
  EXPECT_NEAR(a.se_alpha, b.se_alpha, 1e-6);
}

TEST(PowerLawDistribution, PdfNormalisedAndCdfConsistent) {
  for (double alpha : {2.5, 1.0, 1.0 + 1e-7, 0.5, -1.0}) {
    EXPECT_NEAR(integrate_pdf(alpha, 0.2, 5.0), 1.0, 1e-8) << alpha;
    EXPECT_DOUBLE_EQ(power_law_cdf(0.2, alpha, 0.2, 5.0), 0.0);
    EXPECT_DOUBLE_EQ(power_law_cdf(5.0, alpha, 0.2, 5.0), 1.0);
  }
  // CDF continuous across the series switch at alpha = 1: close to the exact u / U just beside it.
  EXPECT_NEAR(power_law_cdf(1.0, 1.0 + 1e-9, 0.2, 5.0), std::log(5.0) / std::log(25.0), 1e-9);
  EXPECT_NEAR(power_law_cdf(1.0, 1.0 - 1e-2, 0.2, 5.0),
              (std::pow(1.0, 0.01) - std::pow(0.2, 0.01)) / (std::pow(5.0, 0.01) - std::pow(0.2, 0.01)), 1e-12);
  EXPECT_NEAR(power_law_cdf(2.0, 2.5, 1.0), 1.0 - std::pow(2.0, -1.5), 1e-15);
  // The truncated law on the long range [1, 1e6]; the trapezoid error there is ~ h^2/12 * 1.5^2 = 9e-8 with
  // h = ln(1e6)/20000.
  EXPECT_NEAR(integrate_pdf(2.5, 1.0, 1e6), 1.0, 3e-7);
}

TEST(PowerLawMle, DegenerateInput) {
  EXPECT_EQ(fit_power_law({1.0, 2.0}, 0.0).status, Status::kNonPositive);
  EXPECT_EQ(fit_power_law({1.0, 2.0}, -1.0).status, Status::kNonPositive);
  EXPECT_EQ(fit_power_law({}, 1.0).status, Status::kTooFewPoints);
  EXPECT_EQ(fit_power_law({2.0}, 1.0).status, Status::kTooFewPoints);
  EXPECT_EQ(fit_power_law({1.0, 1.0, 1.0}, 1.0).status, Status::kDegenerate);
  EXPECT_EQ(fit_power_law({3.0, 3.0, 3.0}, 1.0, 3.0).status, Status::kDegenerate);
  EXPECT_EQ(fit_power_law({1.0, 2.0}, 2.0, 1.0).status, Status::kInvalidInput);
  EXPECT_EQ(fit_power_law({1.0, std::nan("")}, 1.0).status, Status::kInvalidInput);
}

TEST(PowerLawXmin, KsSelectionFindsTheStartOfTheTail) {
  // 2000 uniform points on [0.2, 1] below 4000 Pareto(alpha = 2.5) points above 1: the density jumps at 1,
  // so the KS-optimal x_min should be close to 1 and alpha within 3 SE of 2.5.
  GslRng rng(13);
  std::vector<double> x = rng.power_law(4000, 2.5, 1.0);
  for (double u : rng.uniform(2000)) x.push_back(0.2 + 0.8 * u);
  const PowerLawFit f = fit_power_law_select_xmin(x);
  ASSERT_EQ(f.status, Status::kOk);
  EXPECT_GT(f.x_min, 0.9);
  EXPECT_LT(f.x_min, 1.3);
  EXPECT_LT(std::fabs(f.alpha - 2.5), 3.0 * f.se_alpha);
  // Deterministic: the same input gives the same bits.
  const PowerLawFit g = fit_power_law_select_xmin(x);
  EXPECT_EQ(std::memcmp(&f.alpha, &g.alpha, sizeof(double)), 0);
  EXPECT_EQ(fit_power_law_select_xmin({1.0, 2.0, 3.0}).status, Status::kTooFewPoints);
  XminSelectionOptions bad;
  bad.min_tail = 1;
  EXPECT_EQ(fit_power_law_select_xmin(x, bad).status, Status::kInvalidInput);
}

TEST(LogBinnedPowerLaw, QuantileSampleGivesTheExponent) {
  // A noise-free "sample": x_i = F^-1((i - 1/2)/n) of x^-2.5 on [1, inf). The binned density then follows the
  // law up to discretisation (~1/count per bin): alpha within 0.01 on [1, 30] with 12 bins.
  std::vector<double> x;
  const int n = 200000;
  for (int i = 0; i < n; ++i) x.push_back(std::pow(1.0 - (i + 0.5) / n, -1.0 / 1.5));
  const LogBinnedPowerLawFit f = fit_power_law_log_binned(x, 1.0, 30.0, 12);
  ASSERT_EQ(f.status, Status::kOk);
  EXPECT_EQ(f.bins_used, 12);
  EXPECT_NEAR(f.alpha, 2.5, 0.01);
  EXPECT_GT(f.r_squared, 0.9999);
  // The density is normalised by the whole sample: at the first bin it is about (alpha - 1) x^-alpha.
  EXPECT_NEAR(f.density.density.front(), 1.5 * std::pow(f.density.centre.front(), -2.5), 0.02);
}

TEST(LogBinnedPowerLaw, RandomSampleAgreesWithMle) {
  // Paper-like: 30000 fragments, density fitted for d > 0.2 (here x in [1, 30]); both estimators within 3 of
  // their SE of the truth (the LS SE comes from the scatter of the bins, which it estimates with 10 dof).
  GslRng rng(14);
  const std::vector<double> x = rng.power_law(30000, 2.5, 1.0);
  const LogBinnedPowerLawFit ls = fit_power_law_log_binned(x, 1.0, 30.0, 12);
  ASSERT_EQ(ls.status, Status::kOk);
  EXPECT_LT(std::fabs(ls.alpha - 2.5), 3.0 * ls.se_alpha);
  EXPECT_TRUE(ls.ci_alpha.contains(ls.alpha));
  EXPECT_LT(ls.ci_alpha.lo, ls.ci_alpha.hi);
  EXPECT_DOUBLE_EQ(ls.slope, -ls.alpha);
  EXPECT_DOUBLE_EQ(ls.ci_slope.lo, -ls.ci_alpha.hi);
  const PowerLawFit mle = fit_power_law(x, 1.0);
  EXPECT_LT(std::fabs(mle.alpha - 2.5), 3.0 * mle.se_alpha);
}

TEST(LogBinnedPowerLaw, DegenerateInput) {
  EXPECT_EQ(fit_power_law_log_binned({1.0, 2.0}, 0.0, 3.0, 5).status, Status::kNonPositive);
  EXPECT_EQ(fit_power_law_log_binned({}, 1.0, 3.0, 5).status, Status::kTooFewPoints);
  EXPECT_EQ(fit_power_law_log_binned({1.1, 1.2, 2.9}, 1.0, 3.0, 5).status, Status::kTooFewPoints);  // 2 bins
  EXPECT_EQ(fit_power_law_log_binned({1.0, 2.0}, 3.0, 1.0, 5).status, Status::kInvalidInput);
  EXPECT_EQ(fit_power_law_log_binned({1.0, 2.0}, 1.0, 3.0, 0).status, Status::kInvalidInput);
  const LogBinnedDensity d = log_binned_density({1.0, 3.0, 5.0}, 1.0, 3.0, 2);
  ASSERT_EQ(d.status, Status::kOk);
  EXPECT_EQ(d.n_total, 3);
  EXPECT_EQ(d.count, (std::vector<int>{1, 1}));  // x = hi goes into the last bin; 5 is outside
}

}  // namespace
}  // namespace crush::stats
