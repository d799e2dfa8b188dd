// Log-normal fragment size distributions (single grain, Fig. 6): maximum likelihood fits (plain, volume
// weighted, truncated to a range) and the goodness-of-fit tests that go with them.
#pragma once

#include <limits>
#include <vector>

#include "validation/stats/goodness_of_fit.h"
#include "validation/stats/stats_tolerances.h"
#include "validation/stats/status.h"

namespace crush::stats {

// ln x ~ N(mu, sigma^2).
struct LogNormalFit {
  Status status = Status::kInvalidInput;
  int n = 0;
  double effective_n = kNaN;  // n, or Kish's (sum w)^2 / sum w^2 for weighted fits
  double mu = kNaN;           // MLE: (weighted) mean of ln x
  double sigma = kNaN;        // MLE: sqrt of the (weighted) mean squared deviation of ln x (divisor n)
  double se_mu = kNaN;        // sigma / sqrt(n)        (Fisher information)
  double se_sigma = kNaN;     // sigma / sqrt(2 n)      (Fisher information)
  Interval ci_mu;             // exact: mu +- t_{n-1} s / sqrt(n), s the n-1 standard deviation of ln x
  Interval ci_sigma;          // exact: s sqrt((n-1) / chi^2_{n-1}) at both tails
  double confidence = kNaN;
  double log_likelihood = kNaN;  // sum ln pdf(x_i) (unweighted fits only)
};

double lognormal_pdf(double x, double mu, double sigma);
double lognormal_cdf(double x, double mu, double sigma);

// Needs n >= 2 (kTooFewPoints), x > 0 (kNonPositive); all x equal is kDegenerate.
LogNormalFit fit_lognormal(const std::vector<double>& x, double confidence = tol::kDefaultConfidence);

// Weighted MLE (e.g. volume weights for the cumulative volume fraction): mu and sigma are the weighted mean
// and root mean square deviation of ln x. Errors and intervals use Kish's effective size in place of n, which
// is an approximation (the weights are treated as fixed frequencies). Note: if d is log-normal (mu, sigma) by
// number, its d^3-weighted (volume) distribution is log-normal (mu + 3 sigma^2, sigma).
LogNormalFit fit_lognormal_weighted(const std::vector<double>& x, const std::vector<double>& w,
                                    double confidence = tol::kDefaultConfidence);

// Log-normal truncated to [lo, hi] (hi may be +inf), density pdf(x) / (CDF(hi) - CDF(lo)), fitted by
// maximum likelihood (Nelder-Mead, GSL nmsimplex2, in (mu, ln sigma), started from the untruncated fit).
// Only points inside [lo, hi] are used. With constrain_median_to_range the fit keeps mu in [ln lo, ln hi]:
// without it, on power-law data the truncated log-normal runs off to mu -> -inf, sigma -> inf, where it
// turns into a power law itself (the family contains power laws as a limit): the free fit then stops far out
// on a flat likelihood (seen: mu = -7e4 on Pareto data) or reports kNotConverged, and a likelihood-ratio test
// against the power law becomes void (z ~ 0).
// The log-likelihood is concave in the natural parameters (mu / sigma^2, -1 / (2 sigma^2)) and the constraint
// is linear there, so a constrained optimum off the interior lies on mu = ln lo or mu = ln hi: those
// 1-D problems are solved with Brent's minimiser on ln sigma (status kAtBoundary then, with the values).
struct TruncatedLogNormalFit {
  Status status = Status::kInvalidInput;
  int n = 0;
  double mu = kNaN;
  double sigma = kNaN;
  double lo = kNaN;
  double hi = kNaN;
  double log_likelihood = kNaN;
  int iterations = 0;
};
TruncatedLogNormalFit fit_lognormal_truncated(const std::vector<double>& x, double lo,
                                              double hi = std::numeric_limits<double>::infinity(),
                                              bool constrain_median_to_range = true);
// ln of the truncated density at x (-inf outside [lo, hi]).
double lognormal_truncated_log_pdf(double x, double mu, double sigma, double lo, double hi);

// KS test of x against LN(mu, sigma) (fully specified: p-value is conservative if mu, sigma came from x).
KsResult lognormal_ks_test(const std::vector<double>& x, double mu, double sigma);
// Anderson-Darling for log-normality with mu, sigma estimated from x: D'Agostino & Stephens case 3 applied
// to ln x (see anderson_darling_normal_estimated). Non-positive x gives kNonPositive.
AdResult lognormal_ad_test_estimated(const std::vector<double>& x);

}  // namespace crush::stats
