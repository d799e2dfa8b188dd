#include "validation/stats/data_collapse.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "validation/gsl_samples.h"

namespace crush::stats {
namespace {

using testing::GslRng;

// Plate heights of Fig. 4 (cm) and the paper's collapse exponent as the truth of the synthetic data.
const std::vector<double> kHeights{3.0, 1.125, 0.875, 0.625};
constexpr double kGamma0 = 0.7;

// Log-normal samples with ln-scale mean mu_k = mu0 + gamma0 ln h_k (constant sigma): rescaling by h^-gamma0
// makes them identically distributed, so gamma0 is the true collapse exponent.
std::vector<CollapseSample> lognormal_family(unsigned long seed, std::size_t n, bool volume_weights) {
  GslRng rng(seed);
  std::vector<CollapseSample> samples;
  for (double h : kHeights) {
    CollapseSample s;
    s.h = h;
    s.x = rng.lognormal(n, std::log(0.1) + kGamma0 * std::log(h), 0.4);
    if (volume_weights) {
      for (double d : s.x) s.w.push_back(d * d * d);
    }
    samples.push_back(s);
  }
  return samples;
}

TEST(DataCollapse, ExactlyScaledCopiesGiveTheExponentExactly) {
  GslRng rng(50);
  const std::vector<double> base = rng.lognormal(500, 0.0, 0.5);
  std::vector<CollapseSample> samples;
  for (double h : kHeights) {
    CollapseSample s;
    s.h = h;
    for (double b : base) s.x.push_back(b * std::pow(h, kGamma0));
    samples.push_back(s);
  }
  const CollapseResult r = fit_collapse_exponent(samples);
  ASSERT_EQ(r.status, Status::kOk) << to_string(r.status);
  EXPECT_NEAR(r.gamma, kGamma0, 1e-5);  // Brent's tolerance is 1e-6 (+ rel.)
  EXPECT_NEAR(r.gamma_closed_form, kGamma0, 1e-12);
  EXPECT_NEAR(r.spread, 0.0, 1e-12);
}

TEST(DataCollapse, LogNormalFamilyRecoversGammaWithinFourBootstrapErrors) {
  // 4 heights x 3000 fragments. The bootstrap SE (200 replicates) estimates the sampling sd of gamma_hat;
  // with it, |gamma_hat - gamma0| < 4 SE fails with probability < 1e-4 for a correct SE. The SE itself must be
  // of the expected size: ln-quantile noise ~ 1.3 * 0.4 / sqrt(3000) = 0.01 spread over sd(ln h) = 0.6 with
  // 4 samples gives ~ 0.01; accept [0.002, 0.05].
  const std::vector<CollapseSample> samples = lognormal_family(51, 3000, false);
  CollapseOptions o;
  o.bootstrap_replicates = 200;
  o.bootstrap_seed = 7;
  const CollapseResult r = fit_collapse_exponent(samples, o);
  ASSERT_EQ(r.status, Status::kOk) << to_string(r.status);
  EXPECT_EQ(r.bootstrap_used, 200);
  EXPECT_GT(r.se_gamma, 0.002);
  EXPECT_LT(r.se_gamma, 0.05);
  EXPECT_LT(std::fabs(r.gamma - kGamma0), 4.0 * r.se_gamma);
  EXPECT_TRUE(r.ci_gamma.contains(r.gamma));
  // Brent on the scan-bracketed objective finds the exact minimiser of the quadratic.
  EXPECT_NEAR(r.gamma, r.gamma_closed_form, 1e-5);
  EXPECT_GT(r.iterations, 0);
}

TEST(DataCollapse, BootstrapIsDeterministicForAGivenSeed) {
  const std::vector<CollapseSample> samples = lognormal_family(55, 500, false);
  CollapseOptions o;
  o.bootstrap_replicates = 30;
  o.bootstrap_seed = 11;
  const CollapseResult a = fit_collapse_exponent(samples, o);
  const CollapseResult b = fit_collapse_exponent(samples, o);
  ASSERT_EQ(a.status, Status::kOk);
  EXPECT_EQ(std::memcmp(&a.se_gamma, &b.se_gamma, sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(&a.ci_gamma.lo, &b.ci_gamma.lo, sizeof(double)), 0);
  o.bootstrap_seed = 12;
  const CollapseResult c = fit_collapse_exponent(samples, o);
  EXPECT_NE(a.se_gamma, c.se_gamma);  // another seed, other resamples
  EXPECT_EQ(std::memcmp(&a.gamma, &c.gamma, sizeof(double)), 0);  // the point estimate does not use the rng
}

TEST(DataCollapse, VolumeWeightedDistributionsGiveTheSameExponent) {
  // With d^3 weights each sample is LN(mu_k + 3 sigma^2, sigma): the same shift in ln h, the same gamma0.
  // Kish n_eff ~ 3000 exp(-9 * 0.16) = 710 per sample, so the SE is about twice the unweighted one.
  const std::vector<CollapseSample> samples = lognormal_family(52, 3000, true);
  CollapseOptions o;
  o.bootstrap_replicates = 100;
  const CollapseResult r = fit_collapse_exponent(samples, o);
  ASSERT_EQ(r.status, Status::kOk) << to_string(r.status);
  EXPECT_LT(std::fabs(r.gamma - kGamma0), 4.0 * r.se_gamma);
  EXPECT_LT(r.se_gamma, 0.1);
}

TEST(DataCollapse, MeanPairwiseKsMeasureAgrees) {
  // The KS measure is piecewise constant in gamma; its minimiser is a less efficient estimator than the
  // quantile one. Accept 5 bootstrap SE of the quantile method on the same data.
  const std::vector<CollapseSample> samples = lognormal_family(53, 3000, false);
  CollapseOptions q;
  q.bootstrap_replicates = 100;
  const CollapseResult rq = fit_collapse_exponent(samples, q);
  ASSERT_EQ(rq.status, Status::kOk);
  CollapseOptions k;
  k.measure = CollapseMeasure::kMeanPairwiseKs;
  const CollapseResult rk = fit_collapse_exponent(samples, k);
  ASSERT_EQ(rk.status, Status::kOk) << to_string(rk.status);
  EXPECT_LT(std::fabs(rk.gamma - kGamma0), 5.0 * rq.se_gamma);
  EXPECT_LT(rk.spread, 0.05);  // mean pairwise KS distance at the optimum: ~ 1/sqrt(1500) scale
  EXPECT_TRUE(std::isnan(rk.gamma_closed_form));
}

TEST(DataCollapse, DegenerateInput) {
  std::vector<CollapseSample> samples = lognormal_family(54, 50, false);
  EXPECT_EQ(fit_collapse_exponent({samples[0]}).status, Status::kTooFewPoints);
  std::vector<CollapseSample> same_h = samples;
  for (CollapseSample& s : same_h) s.h = 1.0;
  EXPECT_EQ(fit_collapse_exponent(same_h).status, Status::kDegenerate);
  std::vector<CollapseSample> bad = samples;
  bad[1].x[3] = 0.0;
  EXPECT_EQ(fit_collapse_exponent(bad).status, Status::kNonPositive);
  bad = samples;
  bad[2].h = -1.0;
  EXPECT_EQ(fit_collapse_exponent(bad).status, Status::kNonPositive);
  bad = samples;
  bad[0].x = {1.0};
  EXPECT_EQ(fit_collapse_exponent(bad).status, Status::kTooFewPoints);
  bad = samples;
  bad[0].w = {1.0, 2.0};
  EXPECT_EQ(fit_collapse_exponent(bad).status, Status::kInvalidInput);
  CollapseOptions narrow;
  narrow.gamma_lo = -0.5;
  narrow.gamma_hi = 0.3;  // the truth 0.7 is outside: the scan minimum sits on the edge
  const CollapseResult edge = fit_collapse_exponent(samples, narrow);
  EXPECT_EQ(edge.status, Status::kAtBoundary);
  EXPECT_DOUBLE_EQ(edge.gamma, 0.3);
}

}  // namespace
}  // namespace crush::stats
