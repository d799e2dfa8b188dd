#include "validation/stats/goodness_of_fit.h"

#include <gsl/gsl_cdf.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "validation/gsl_samples.h"
#include "validation/stats/lognormal.h"

namespace crush::stats {
namespace {

using testing::GslRng;

// The hand-made sample of the reference values below (scipy 1.10.1, computed once while developing).
const std::vector<double> kSample{0.61, 1.32, 0.27, 2.05, 0.88, 1.71, 0.45, 3.10, 1.05, 0.72};

Cdf lognormal(double mu, double sigma) {
  return [=](double x) { return lognormal_cdf(x, mu, sigma); };
}

TEST(Kolmogorov, SurvivalMatchesScipy) {
  // scipy.special.kolmogorov at these points; both series branches (switch at 1.18) are exercised.
  EXPECT_NEAR(kolmogorov_survival(0.3), 0.9999906941986655, 1e-12);
  EXPECT_NEAR(kolmogorov_survival(0.5), 0.9639452436648751, 1e-12);
  EXPECT_NEAR(kolmogorov_survival(1.0), 0.26999967167735456, 1e-12);
  EXPECT_NEAR(kolmogorov_survival(1.18), 0.1234538094297657, 1e-12);
  EXPECT_NEAR(kolmogorov_survival(1.5), 0.022217962616525127, 1e-12);
  EXPECT_NEAR(kolmogorov_survival(2.0), 0.0006709252557796953, 1e-14);
  EXPECT_DOUBLE_EQ(kolmogorov_survival(0.0), 1.0);
  EXPECT_DOUBLE_EQ(kolmogorov_survival(-1.0), 1.0);
}

TEST(KsTest, SmallSampleMatchesScipy) {
  // scipy.stats.kstest(x, 'lognorm', args=(1,)): D = 0.13642803710215035, exact p = 0.9798;
  // our Stephens-corrected asymptotic p = kolmogorov((sqrt(10) + 0.12 + 0.11/sqrt(10)) D) = 0.98659763611.
  const KsResult a = ks_test(kSample, lognormal(0.0, 1.0));
  ASSERT_EQ(a.status, Status::kOk);
  EXPECT_NEAR(a.statistic, 0.13642803710215035, 1e-12);
  EXPECT_NEAR(a.p_value, 0.9865976361140749, 1e-9);
  EXPECT_NEAR(a.p_value, 0.9798122620943924, 0.01);  // vs the exact distribution
  // Against LN(0.8, 0.5): D = 0.5519276210183555, exact p = 0.0021684400943936255.
  const KsResult b = ks_test(kSample, lognormal(0.8, 0.5));
  ASSERT_EQ(b.status, Status::kOk);
  EXPECT_NEAR(b.statistic, 0.5519276210183555, 1e-12);
  EXPECT_NEAR(b.p_value, 0.002453222302174704, 1e-9);
  EXPECT_NEAR(b.p_value, 0.0021684400943936255, 5e-4);
  EXPECT_NEAR(b.statistic, std::fmax(b.d_plus, b.d_minus), 0.0);
}

TEST(KsTest, PValueIsCalibratedUnderTheNull) {
  // 4000 uniform samples of n = 10 against U(0, 1): a calibrated p-value is below 0.05 in 5% of runs
  // (binomial sd 0.0034). Stephens' approximation is good to about 0.005 there; accept 0.05 +- 0.015.
  GslRng rng(4242);
  constexpr int kRuns = 4000;
  int rejected = 0;
  for (int run = 0; run < kRuns; ++run) {
    const KsResult r = ks_test(rng.uniform(10), [](double x) { return std::clamp(x, 0.0, 1.0); });
    ASSERT_EQ(r.status, Status::kOk);
    rejected += r.p_value < 0.05 ? 1 : 0;
  }
  EXPECT_NEAR(static_cast<double>(rejected) / kRuns, 0.05, 0.015);
}

TEST(KsTest, WeightedAndTwoSample) {
  // Unit weights reproduce the unweighted statistic.
  const KsResult w = ks_test_weighted(kSample, std::vector<double>(kSample.size(), 3.0), lognormal(0.0, 1.0));
  ASSERT_EQ(w.status, Status::kOk);
  EXPECT_NEAR(w.statistic, 0.13642803710215035, 1e-12);
  EXPECT_NEAR(w.effective_n, 10.0, 1e-12);
  // scipy.stats.ks_2samp([0.1,0.5,0.9,1.3,2.2], [0.3,0.4,1.0,1.1,1.2,3.0]).statistic = 0.26666666666666666.
  const KsResult t = ks_two_sample({0.1, 0.5, 0.9, 1.3, 2.2}, {}, {0.3, 0.4, 1.0, 1.1, 1.2, 3.0}, {});
  ASSERT_EQ(t.status, Status::kOk);
  EXPECT_NEAR(t.statistic, 0.26666666666666666, 1e-14);
  EXPECT_NEAR(t.effective_n, 30.0 / 11.0, 1e-12);
  // Identical samples: distance 0, p = 1.
  const KsResult same = ks_two_sample(kSample, {}, kSample, {});
  EXPECT_DOUBLE_EQ(same.statistic, 0.0);
  EXPECT_DOUBLE_EQ(same.p_value, 1.0);
}

TEST(KsTest, DegenerateInput) {
  EXPECT_EQ(ks_test({}, lognormal(0.0, 1.0)).status, Status::kTooFewPoints);
  EXPECT_EQ(ks_test({1.0, std::nan("")}, lognormal(0.0, 1.0)).status, Status::kInvalidInput);
  EXPECT_EQ(ks_test({1.0}, Cdf{}).status, Status::kInvalidInput);
  EXPECT_EQ(ks_test({1.0}, [](double) { return std::nan(""); }).status, Status::kInvalidInput);
  // n = 1 is allowed: D = max(F, 1 - F).
  const KsResult one = ks_test({1.0}, lognormal(0.0, 1.0));
  ASSERT_EQ(one.status, Status::kOk);
  EXPECT_NEAR(one.statistic, 0.5, 1e-15);
}

TEST(AndersonDarling, StatisticMatchesHandComputation) {
  // A^2 from the definition with numpy on the same data: 0.2868595535622376 against LN(0, 1),
  // 12.147945337513438 against LN(0.8, 0.5).
  const AdResult a = anderson_darling_test(kSample, lognormal(0.0, 1.0));
  ASSERT_EQ(a.status, Status::kOk);
  EXPECT_NEAR(a.statistic, 0.2868595535622376, 1e-12);
  EXPECT_GT(a.p_value, 0.5);
  const AdResult b = anderson_darling_test(kSample, lognormal(0.8, 0.5));
  ASSERT_EQ(b.status, Status::kOk);
  EXPECT_NEAR(b.statistic, 12.147945337513438, 1e-10);
  EXPECT_LT(b.p_value, 1e-4);
}

TEST(AndersonDarling, AsymptoticCriticalValues) {
  // Classical asymptotic critical values of A^2 (fully specified case): 1.933 (10%), 2.492 (5%),
  // 3.857 (1%). At n = 1000 the finite-n correction is negligible; the tables are given to 3 digits.
  EXPECT_NEAR(anderson_darling_cdf(1000, 1.933), 0.90, 1e-3);
  EXPECT_NEAR(anderson_darling_cdf(1000, 2.492), 0.95, 1e-3);
  EXPECT_NEAR(anderson_darling_cdf(1000, 3.857), 0.99, 1e-3);
  EXPECT_DOUBLE_EQ(anderson_darling_cdf(10, 0.0), 0.0);
}

TEST(AndersonDarling, FullySpecifiedPValueIsCalibratedUnderTheNull) {
  // As for KS: 4000 runs of n = 10 uniforms; P(p < 0.05) = 0.05 +- 0.015 (binomial sd 0.0034).
  GslRng rng(8080);
  constexpr int kRuns = 4000;
  int rejected = 0;
  for (int run = 0; run < kRuns; ++run) {
    const AdResult r = anderson_darling_test(rng.uniform(10), [](double x) { return std::clamp(x, 0.0, 1.0); });
    ASSERT_EQ(r.status, Status::kOk);
    rejected += r.p_value < 0.05 ? 1 : 0;
  }
  EXPECT_NEAR(static_cast<double>(rejected) / kRuns, 0.05, 0.015);
}

TEST(AndersonDarling, EstimatedNormalCase3) {
  // scipy.stats.anderson(np.log(x), 'norm').statistic = 0.08715054012967194 (same n-1 sd convention).
  const AdResult r = lognormal_ad_test_estimated(kSample);
  ASSERT_EQ(r.status, Status::kOk);
  EXPECT_NEAR(r.statistic, 0.08715054012967194, 1e-12);
  EXPECT_NEAR(r.modified_statistic, r.statistic * (1.0 + 0.075 + 0.0225), 1e-14);
  EXPECT_GT(r.p_value, 0.5);
}

TEST(AndersonDarling, EstimatedNormalIsCalibratedAndHasPower) {
  // Under the null (normal, n = 20, 4000 runs) P(p < 0.05) = 0.05 +- 0.015. Applied to ln x of a skewed
  // sample (Weibull with shape 1.0, i.e. exponential, n = 200) it must reject clearly.
  GslRng rng(31337);
  constexpr int kRuns = 4000;
  int rejected = 0;
  for (int run = 0; run < kRuns; ++run) {
    const AdResult r = anderson_darling_normal_estimated(rng.gaussian(20, 3.0, 2.0));
    ASSERT_EQ(r.status, Status::kOk);
    rejected += r.p_value < 0.05 ? 1 : 0;
  }
  EXPECT_NEAR(static_cast<double>(rejected) / kRuns, 0.05, 0.015);
  EXPECT_LT(lognormal_ad_test_estimated(rng.weibull(200, 1.0, 1.0)).p_value, 1e-3);
}

TEST(AndersonDarling, DegenerateInput) {
  EXPECT_EQ(anderson_darling_test({}, lognormal(0.0, 1.0)).status, Status::kTooFewPoints);
  EXPECT_EQ(anderson_darling_test({1.0}, [](double) { return 2.0; }).status, Status::kInvalidInput);
  EXPECT_EQ(anderson_darling_normal_estimated({1, 2, 3}).status, Status::kTooFewPoints);
  EXPECT_EQ(anderson_darling_normal_estimated(std::vector<double>(10, 2.0)).status, Status::kDegenerate);
  EXPECT_EQ(lognormal_ad_test_estimated({1, 2, 3, 4, 5, 6, 7, -8}).status, Status::kNonPositive);
  // A point outside the model's support: finite, huge statistic, p at the approximation's floor (Marsaglia's
  // errfix leaves about 6e-4 / n at z -> inf, so p < 1e-4 for n = 20).
  std::vector<double> with_outlier(19, 0.5);
  with_outlier.push_back(2.0);
  const AdResult out = anderson_darling_test(with_outlier, [](double x) { return std::clamp(x, 0.0, 1.0); });
  ASSERT_EQ(out.status, Status::kOk);
  EXPECT_TRUE(std::isfinite(out.statistic));
  EXPECT_LT(out.p_value, 1e-4);
}

}  // namespace
}  // namespace crush::stats
