#include "validation/stats/linear_fit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>

#include "validation/gsl_samples.h"

namespace crush::stats {
namespace {

using testing::GslRng;

TEST(LinearFit, PerfectLineIsRecoveredExactly) {
  const std::vector<double> x{0.0, 1.0, 2.0, 3.0, 4.0, 5.0};
  std::vector<double> y;
  for (double v : x) y.push_back(3.0 - 2.0 * v);
  const LineFit f = fit_line(x, y);
  ASSERT_EQ(f.status, Status::kOk) << to_string(f.status);
  EXPECT_NEAR(f.slope, -2.0, 1e-14);
  EXPECT_NEAR(f.intercept, 3.0, 1e-14);
  EXPECT_NEAR(f.se_slope, 0.0, 1e-7);
  EXPECT_NEAR(f.r_squared, 1.0, 1e-14);
  EXPECT_EQ(f.n, 6);
  EXPECT_EQ(f.dof, 4);
}

TEST(LinearFit, MatchesScipyLinregressOnASmallDataSet) {
  // scipy.stats.linregress([1,2,3,4,5], [2.1,3.9,6.2,7.8,10.1]) (scipy 1.10.1): slope 1.99, intercept 0.05,
  // stderr 0.059721576223897795, intercept_stderr 0.19807406022327906, r 0.9986517555689656;
  // scipy.stats.t.ppf(0.975, 3) = 3.182446305284263.
  const LineFit f = fit_line({1, 2, 3, 4, 5}, {2.1, 3.9, 6.2, 7.8, 10.1});
  ASSERT_EQ(f.status, Status::kOk);
  EXPECT_NEAR(f.slope, 1.99, 1e-12);
  EXPECT_NEAR(f.intercept, 0.05, 1e-12);
  EXPECT_NEAR(f.se_slope, 0.059721576223897795, 1e-12);
  EXPECT_NEAR(f.se_intercept, 0.19807406022327906, 1e-12);
  EXPECT_NEAR(f.r_squared, 0.9986517555689656 * 0.9986517555689656, 1e-12);
  EXPECT_NEAR(f.ci_slope.hi - f.slope, 3.182446305284263 * 0.059721576223897795, 1e-9);
  EXPECT_NEAR(f.slope - f.ci_slope.lo, 3.182446305284263 * 0.059721576223897795, 1e-9);
}

TEST(LinearFit, ConfidenceIntervalsCoverTheTruthAtTheirNominalRate) {
  // 400 noisy lines y = 1.5 + 0.7 x + N(0, 0.3), n = 12 each. If the 95% intervals are right, the count that
  // covers the true slope is Binomial(400, 0.95): mean 380, sd 4.4. Accept 380 +- 4 sd.
  GslRng rng(12345);
  int cover_slope = 0;
  int cover_intercept = 0;
  constexpr int kRuns = 400;
  for (int run = 0; run < kRuns; ++run) {
    std::vector<double> x;
    std::vector<double> y;
    for (int i = 0; i < 12; ++i) {
      x.push_back(0.5 * i);
      y.push_back(1.5 + 0.7 * x.back() + gsl_ran_gaussian(rng.get(), 0.3));
    }
    const LineFit f = fit_line(x, y);
    ASSERT_EQ(f.status, Status::kOk);
    cover_slope += f.ci_slope.contains(0.7) ? 1 : 0;
    cover_intercept += f.ci_intercept.contains(1.5) ? 1 : 0;
  }
  EXPECT_NEAR(cover_slope, 380, 4 * 4.36);
  EXPECT_NEAR(cover_intercept, 380, 4 * 4.36);
}

TEST(LinearFit, WeightedWithEqualWeightsEqualsUnweighted) {
  const std::vector<double> x{1, 2, 3, 4, 5};
  const std::vector<double> y{2.1, 3.9, 6.2, 7.8, 10.1};
  const LineFit a = fit_line(x, y);
  const LineFit b = fit_line_weighted(x, y, {2, 2, 2, 2, 2});
  ASSERT_EQ(b.status, Status::kOk);
  EXPECT_NEAR(a.slope, b.slope, 1e-13);
  EXPECT_NEAR(a.se_slope, b.se_slope, 1e-13);
  EXPECT_NEAR(a.se_intercept, b.se_intercept, 1e-13);
  // A zero weight drops a point.
  const LineFit c = fit_line_weighted({1, 2, 3, 4, 5, 6}, {2.1, 3.9, 6.2, 7.8, 10.1, 100.0}, {1, 1, 1, 1, 1, 0});
  ASSERT_EQ(c.status, Status::kOk);
  EXPECT_NEAR(c.slope, 1.99, 1e-12);
  EXPECT_EQ(c.n, 5);
}

// The weighted fit moved from hand-written centred sums to gsl_fit_wlinear + gsl_stats_wtss. Its values equal
// those of the former arithmetic (kept here as the oracle, as it was) to 1e-12 relative on random data of
// three scales, with zero weights, for both weight kinds; a larger difference would be a different formula,
// not rounding (the two round the same sums in another order: ~1e-15 relative here).
struct LegacyFit {
  double intercept, slope, se_intercept, se_slope, cov, r_squared, residual_std;
};
LegacyFit legacy_weighted(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& w,
                          bool inverse_variance) {
  double sum_w = 0.0, sum_wx = 0.0, sum_wy = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (w[i] == 0.0) continue;
    ++n;
    sum_w += w[i];
    sum_wx += w[i] * x[i];
    sum_wy += w[i] * y[i];
  }
  const double x_mean = sum_wx / sum_w, y_mean = sum_wy / sum_w;
  double sxx = 0.0, sxy = 0.0, syy = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (w[i] == 0.0) continue;
    const double dx = x[i] - x_mean, dy = y[i] - y_mean;
    sxx += w[i] * dx * dx;
    sxy += w[i] * dx * dy;
    syy += w[i] * dy * dy;
  }
  LegacyFit f{};
  f.slope = sxy / sxx;
  f.intercept = y_mean - f.slope * x_mean;
  double ss_res = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (w[i] == 0.0) continue;
    const double r = y[i] - f.intercept - f.slope * x[i];
    ss_res += w[i] * r * r;
  }
  const double dof = n - 2.0;
  const double s2 = inverse_variance ? 1.0 : ss_res / dof;
  f.residual_std = std::sqrt(ss_res / dof);
  f.se_slope = std::sqrt(s2 / sxx);
  f.se_intercept = std::sqrt(s2 * (1.0 / sum_w + x_mean * x_mean / sxx));
  f.cov = -x_mean * s2 / sxx;
  f.r_squared = 1.0 - ss_res / syy;
  return f;
}

TEST(LinearFit, WeightedFitByGslEqualsTheFormerArithmeticTo1e12) {
  GslRng rng(4242);
  int compared = 0;
  double worst = 0.0;
  for (double scale : {1e-3, 1.0, 1e4}) {
    for (int trial = 0; trial < 20; ++trial) {
      const int n = 5 + trial;
      std::vector<double> x, y, w;
      for (int i = 0; i < n; ++i) {
        x.push_back(scale * (0.3 * i + gsl_rng_uniform(rng.get())));
        y.push_back(scale * (2.0 - 0.7 * x.back() / scale + 0.2 * gsl_ran_gaussian(rng.get(), 1.0)));
        w.push_back(i % 7 == 3 ? 0.0 : 0.1 + 5.0 * gsl_rng_uniform(rng.get()));
      }
      for (const WeightKind kind : {WeightKind::kRelative, WeightKind::kInverseVariance}) {
        const LineFit g = fit_line_weighted(x, y, w, kind);
        ASSERT_EQ(g.status, Status::kOk);
        const LegacyFit l = legacy_weighted(x, y, w, kind == WeightKind::kInverseVariance);
        const auto rel = [&](double a, double b) {
          const double r = std::fabs(a - b) / std::fmax(std::fabs(b), 1e-300);
          worst = std::fmax(worst, r);
          return r;
        };
        EXPECT_LE(rel(g.intercept, l.intercept), 1e-12) << scale << " " << trial;
        EXPECT_LE(rel(g.slope, l.slope), 1e-12) << scale << " " << trial;
        EXPECT_LE(rel(g.se_intercept, l.se_intercept), 1e-12) << scale << " " << trial;
        EXPECT_LE(rel(g.se_slope, l.se_slope), 1e-12) << scale << " " << trial;
        EXPECT_LE(rel(g.cov_intercept_slope, l.cov), 1e-12) << scale << " " << trial;
        EXPECT_LE(rel(g.r_squared, l.r_squared), 1e-12) << scale << " " << trial;
        EXPECT_LE(rel(g.residual_std, l.residual_std), 1e-12) << scale << " " << trial;
        ++compared;
      }
    }
  }
  EXPECT_EQ(compared, 120);
  std::cout << "largest relative difference over 120 fits x 7 values: " << worst << "\n";
}

TEST(LinearFit, InverseVarianceWeightsRecoverHeteroscedasticLine) {
  // sigma_i grows with x; with w = 1/sigma^2 the slope SE is known exactly, and the estimate should lie within
  // 3 SE of the truth (probability 0.997 for a correct SE).
  GslRng rng(777);
  std::vector<double> x;
  std::vector<double> y;
  std::vector<double> w;
  for (int i = 0; i < 200; ++i) {
    const double xi = 0.05 * i;
    const double sigma = 0.1 + 0.2 * xi;
    x.push_back(xi);
    y.push_back(-1.0 + 2.5 * xi + gsl_ran_gaussian(rng.get(), sigma));
    w.push_back(1.0 / (sigma * sigma));
  }
  const LineFit f = fit_line_weighted(x, y, w, WeightKind::kInverseVariance);
  ASSERT_EQ(f.status, Status::kOk);
  EXPECT_LT(std::fabs(f.slope - 2.5), 3.0 * f.se_slope);
  EXPECT_LT(std::fabs(f.intercept + 1.0), 3.0 * f.se_intercept);
  // Chi^2 / dof of correct weights is about 1 (sd sqrt(2/198) = 0.1).
  EXPECT_NEAR(f.residual_std * f.residual_std, 1.0, 0.3);
}

TEST(LinearFit, DegenerateInputHasNamedStatus) {
  EXPECT_EQ(fit_line({}, {}).status, Status::kTooFewPoints);
  EXPECT_EQ(fit_line({1.0}, {2.0}).status, Status::kTooFewPoints);
  EXPECT_EQ(fit_line({1.0, 2.0}, {2.0, 3.0}).status, Status::kTooFewPoints);
  EXPECT_EQ(fit_line({2.0, 2.0, 2.0}, {1.0, 2.0, 3.0}).status, Status::kDegenerate);
  EXPECT_EQ(fit_line({1.0, 2.0, 3.0}, {1.0, 2.0}).status, Status::kInvalidInput);
  EXPECT_EQ(fit_line({1.0, 2.0, std::nan("")}, {1.0, 2.0, 3.0}).status, Status::kInvalidInput);
  EXPECT_EQ(fit_line({1.0, 2.0, 3.0}, {1.0, 2.0, 3.0}, 1.5).status, Status::kInvalidInput);
  EXPECT_EQ(fit_line_weighted({1.0, 2.0, 3.0}, {1.0, 2.0, 3.0}, {1.0, -1.0, 1.0}).status, Status::kInvalidInput);
  // All y equal: a valid horizontal line, R^2 defined as 1.
  const LineFit flat = fit_line({1.0, 2.0, 3.0}, {4.0, 4.0, 4.0});
  ASSERT_EQ(flat.status, Status::kOk);
  EXPECT_DOUBLE_EQ(flat.slope, 0.0);
  EXPECT_DOUBLE_EQ(flat.r_squared, 1.0);
}

TEST(PowerLawLogLog, Fig3CriticalForceLawIsExact) {
  // Fig. 3 form F_c(d) = 2.0 d^1 and sigma_c(d) = 98.0 d^-1, sampled without noise.
  std::vector<double> d{1.0, 1.5, 2.0, 3.0, 4.0, 6.0};
  std::vector<double> force;
  std::vector<double> stress;
  for (double v : d) {
    force.push_back(2.0 * v);
    stress.push_back(98.0 / v);
  }
  const PowerFit f = fit_power_law_loglog(d, force);
  ASSERT_EQ(f.status, Status::kOk);
  EXPECT_NEAR(f.exponent, 1.0, 1e-13);
  EXPECT_NEAR(f.prefactor, 2.0, 1e-12);
  const PowerFit s = fit_power_law_loglog(d, stress);
  ASSERT_EQ(s.status, Status::kOk);
  EXPECT_NEAR(s.exponent, -1.0, 1e-13);
  EXPECT_NEAR(s.prefactor, 98.0, 1e-10);
}

TEST(PowerLawLogLog, NoisyPowerLawWithinThreeStandardErrors) {
  // y = 98 x^-1 times log-normal noise (sigma 0.1 in ln): the log-log fit is then exact OLS with normal
  // errors, so the truth is within 3 SE with probability 0.997; the prefactor CI must bracket 98.
  GslRng rng(2024);
  std::vector<double> x;
  std::vector<double> y;
  for (int i = 0; i < 60; ++i) {
    x.push_back(0.5 + 0.1 * i);
    y.push_back(98.0 / x.back() * std::exp(gsl_ran_gaussian(rng.get(), 0.1)));
  }
  const PowerFit f = fit_power_law_loglog(x, y);
  ASSERT_EQ(f.status, Status::kOk);
  EXPECT_LT(std::fabs(f.exponent + 1.0), 3.0 * f.se_exponent);
  EXPECT_LT(f.ci_prefactor.lo, f.prefactor);
  EXPECT_GT(f.ci_prefactor.hi, f.prefactor);
  EXPECT_LT(std::fabs(std::log(f.prefactor / 98.0)), 3.0 * f.line.se_intercept);
}

TEST(PowerLawLogLog, NonPositiveValuesAreRejected) {
  EXPECT_EQ(fit_power_law_loglog({1.0, 0.0, 3.0}, {1.0, 2.0, 3.0}).status, Status::kNonPositive);
  EXPECT_EQ(fit_power_law_loglog({1.0, 2.0, 3.0}, {1.0, -2.0, 3.0}).status, Status::kNonPositive);
  EXPECT_EQ(fit_power_law_loglog({}, {}).status, Status::kTooFewPoints);
}

TEST(ExponentialFit, Fig12CoordinationLawIsExact) {
  // <z> = 4.0 exp(1.55 d/d_max) on [0.3, 1.0] (the form of Fig. 12, c = 1.55 at F = 78 kN).
  std::vector<double> d;
  std::vector<double> z;
  for (int i = 0; i <= 7; ++i) {
    d.push_back(0.3 + 0.1 * i);
    z.push_back(4.0 * std::exp(1.55 * d.back()));
  }
  const ExponentialFit f = fit_exponential(d, z);
  ASSERT_EQ(f.status, Status::kOk);
  EXPECT_NEAR(f.rate, 1.55, 1e-12);
  EXPECT_NEAR(f.amplitude, 4.0, 1e-12);
  EXPECT_NEAR(f.r_squared, 1.0, 1e-12);
}

TEST(ExponentialFit, NoisyFractureAreaWithinThreeStandardErrors) {
  // A(u_z) = 0.01 exp(2.2 u_z) on u_z in [2.5, 4] with 5% multiplicative noise.
  GslRng rng(99);
  std::vector<double> u;
  std::vector<double> a;
  for (int i = 0; i < 40; ++i) {
    u.push_back(2.5 + 1.5 * i / 39.0);
    a.push_back(0.01 * std::exp(2.2 * u.back()) * std::exp(gsl_ran_gaussian(rng.get(), 0.05)));
  }
  const ExponentialFit f = fit_exponential(u, a);
  ASSERT_EQ(f.status, Status::kOk);
  EXPECT_LT(std::fabs(f.rate - 2.2), 3.0 * f.se_rate);
  EXPECT_TRUE(f.ci_rate.contains(f.rate));
  EXPECT_EQ(fit_exponential({1.0, 2.0, 3.0}, {1.0, 0.0, 3.0}).status, Status::kNonPositive);
  EXPECT_EQ(fit_exponential({1.0, 1.0, 1.0}, {1.0, 2.0, 3.0}).status, Status::kDegenerate);
}

}  // namespace
}  // namespace crush::stats
