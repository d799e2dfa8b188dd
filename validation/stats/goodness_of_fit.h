// Goodness-of-fit statistics against a model CDF: Kolmogorov-Smirnov and Anderson-Darling, with the
// p-value approximations named at each function. Used to check the paper's log-normal (Fig. 6) and
// power-law (Fig. 11) descriptions of fragment sizes.
#pragma once

#include <functional>
#include <vector>

#include "validation/stats/status.h"

namespace crush::stats {

using Cdf = std::function<double(double)>;

struct KsResult {
  Status status = Status::kInvalidInput;
  int n = 0;
  double statistic = kNaN;  // D = sup |F_n(x) - F(x)|
  double d_plus = kNaN;     // sup (F_n - F)
  double d_minus = kNaN;    // sup (F - F_n)
  double effective_n = kNaN;
  double p_value = kNaN;
};

// Kolmogorov's limiting survival function Q_KS(lambda) = 2 sum_{j>=1} (-1)^(j-1) exp(-2 j^2 lambda^2)
// = P(sqrt(n) D_n > lambda) as n -> inf. Q_KS(lambda) = 1 for lambda <= 0; for small lambda the alternating
// series converges slowly, so below lambda = 1.18 the Jacobi-theta form
// 1 - sqrt(2 pi)/lambda sum_{j>=1} exp(-(2j-1)^2 pi^2 / (8 lambda^2)) is used.
double kolmogorov_survival(double lambda);

// One-sample KS test of a sample against a fully specified continuous CDF. p-value: the asymptotic
// Kolmogorov distribution at lambda = (sqrt(n) + 0.12 + 0.11 / sqrt(n)) D (Stephens 1970, the small-sample
// correction used by Numerical Recipes' ksone). Checked against scipy's exact distribution at n = 10:
// p = 0.9866 vs 0.9798 and 0.00245 vs 0.00217; under the null at n = 10 it rejects at the nominal 5% rate
// within the tests' 1.5% tolerance. With parameters estimated from the same sample this p-value is too large
// (conservative): use anderson_darling_normal_estimated / lognormal_ad_test_estimated then. Needs n >= 1.
KsResult ks_test(const std::vector<double>& x, const Cdf& cdf);

// KS distance between a weighted ECDF (e.g. a cumulative volume fraction) and a model CDF; the p-value uses
// Kish's effective size (sum w)^2 / sum w^2 in place of n (an approximation: exact for equal weights).
KsResult ks_test_weighted(const std::vector<double>& x, const std::vector<double>& w, const Cdf& cdf);

// Two-sample KS distance between two weighted samples (weights empty = unit weights); p-value from the
// asymptotic distribution with n_eff = n1 n2 / (n1 + n2) (Kish sizes for weights) and Stephens' correction.
KsResult ks_two_sample(const std::vector<double>& x1, const std::vector<double>& w1,
                       const std::vector<double>& x2, const std::vector<double>& w2);

struct AdResult {
  Status status = Status::kInvalidInput;
  int n = 0;
  double statistic = kNaN;           // A^2
  double modified_statistic = kNaN;  // A*^2 = A^2 (1 + 0.75/n + 2.25/n^2) in the estimated-parameter case
  double p_value = kNaN;
};

// P(A^2_n < z) for a fully specified distribution: Marsaglia & Marsaglia (2004), J. Stat. Softw. 9(2),
// "Evaluating the Anderson-Darling distribution": the asymptotic ADinf(z) plus their finite-n correction
// errfix(n, x) (accurate to about 1e-5 in the CDF; as z -> inf their polynomial leaves about 6e-4 / n, so
// p-values below that are at the approximation's floor and mean "far below").
double anderson_darling_cdf(int n, double z);

// A^2 = -n - (1/n) sum_{i=1..n} (2i - 1) [ln F(x_(i)) + ln(1 - F(x_(n+1-i)))] against a fully specified CDF;
// p-value 1 - anderson_darling_cdf(n, A^2). Needs n >= 1. CDF values are clamped away from 0 and 1 so that
// points outside the model's support give a large finite statistic.
AdResult anderson_darling_test(const std::vector<double>& x, const Cdf& cdf);

// Normality with mean and standard deviation estimated from the sample (sd with n - 1, as in D'Agostino &
// Stephens 1986, Goodness-of-Fit Techniques, Table 4.9, "case 3"): A^2 against N(mean, sd), modified
// statistic A*^2 = A^2 (1 + 0.75/n + 2.25/n^2) and their piecewise-exponential p-value formula (the one of
// R's nortest::ad.test). Needs n >= 8 (kTooFewPoints: the formula is not calibrated below); all values
// equal is kDegenerate. For log-normality apply it to ln x (see lognormal.h).
AdResult anderson_darling_normal_estimated(const std::vector<double>& x);

}  // namespace crush::stats
