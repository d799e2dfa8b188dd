// Power-law fragment size distributions (packed bed, Fig. 11(b): p(d) ~ d^-alpha for d > 0.2 d_max, paper
// alpha = 2.45): maximum likelihood after Clauset, Shalizi & Newman (2009), SIAM Review 51, 661, with an
// optional upper cut-off, x_min chosen by the KS distance, and the paper's own method (least-squares slope
// of a log-binned density in log-log) beside it.
#pragma once

#include <limits>
#include <vector>

#include "validation/stats/linear_fit.h"
#include "validation/stats/stats_tolerances.h"
#include "validation/stats/status.h"

namespace crush::stats {

inline constexpr double kInfinity = std::numeric_limits<double>::infinity();

// p(x) = x^-alpha / Z on [x_min, x_max] (x_max = inf: Z = x_min^(1-alpha) / (alpha - 1), needs alpha > 1).
struct PowerLawFit {
  Status status = Status::kInvalidInput;
  int n = 0;                  // points in [x_min, x_max]
  double alpha = kNaN;
  double se_alpha = kNaN;     // untruncated: (alpha - 1) / sqrt(n) (Clauset Eq. 3.2); truncated: 1/sqrt(n Var[ln x])
  Interval ci_alpha;          // alpha +- z se_alpha (normal quantile: an asymptotic MLE interval)
  double x_min = kNaN;
  double x_max = kNaN;
  double ks_distance = kNaN;  // KS distance of the in-range data to the fitted law
  double log_likelihood = kNaN;
  double confidence = kNaN;
  int iterations = 0;         // root-finder iterations (truncated case)
};

double power_law_log_pdf(double x, double alpha, double x_min, double x_max = kInfinity);
double power_law_cdf(double x, double alpha, double x_min, double x_max = kInfinity);

// Continuous MLE on the points in [x_min, x_max]. Untruncated (x_max = inf): alpha = 1 + n / sum ln(x_i/x_min)
// (Clauset Eq. 3.1). Truncated: the likelihood equation E_alpha[ln x] = mean ln x_i has exactly one root
// (ln x is the sufficient statistic of an exponential family, so E_alpha[ln x] falls monotonically in alpha),
// found with GSL's Brent root finder; it exists only if mean ln x lies strictly inside (ln x_min, ln x_max).
// Needs n >= 2 points in range (kTooFewPoints); x_min > 0 (kNonPositive); all points at x_min is kDegenerate.
PowerLawFit fit_power_law(const std::vector<double>& x, double x_min, double x_max = kInfinity,
                          double confidence = tol::kDefaultConfidence);

struct XminSelectionOptions {
  double x_max = kInfinity;   // upper cut-off kept fixed while x_min is scanned
  int min_tail = 50;          // a candidate x_min must leave at least this many points in [x_min, x_max]
  int max_candidates = 200;   // candidates are the distinct sample values, thinned evenly by rank to this many
  double confidence = tol::kDefaultConfidence;
};
// Clauset et al. Sec. 3.3: the x_min (among sample values) whose fit has the smallest KS distance.
PowerLawFit fit_power_law_select_xmin(const std::vector<double>& x, const XminSelectionOptions& options = {});

// The paper's method: log-spaced bins on [lo, hi], density_k = count_k / (n_total * width_k) with n_total the
// whole sample size (points outside [lo, hi] included, so the density is that of the whole sample as plotted
// in Fig. 11(b)), empty bins skipped, ordinary least squares of ln density on ln(bin geometric centre).
// alpha = -slope; its CI is the slope's (Student t). A bin k covers [e_k, e_{k+1}), the last one includes hi.
struct LogBinnedDensity {
  Status status = Status::kInvalidInput;
  std::vector<double> centre;   // geometric centre sqrt(e_k e_{k+1}) of non-empty bins
  std::vector<double> density;
  std::vector<int> count;
  int n_total = 0;
};
LogBinnedDensity log_binned_density(const std::vector<double>& x, double lo, double hi, int n_bins);

struct LogBinnedPowerLawFit {
  Status status = Status::kInvalidInput;
  double slope = kNaN;      // -alpha, the slope the paper quotes ("the slope of the fitted line is -2.45")
  Interval ci_slope;
  double alpha = kNaN;      // -slope
  double se_alpha = kNaN;
  Interval ci_alpha;
  double r_squared = kNaN;
  int bins_used = 0;
  LineFit line;             // ln density = intercept + slope ln d
  LogBinnedDensity density;
};
// Needs at least 3 non-empty bins (kTooFewPoints); lo > 0 (kNonPositive).
LogBinnedPowerLawFit fit_power_law_log_binned(const std::vector<double>& x, double lo, double hi, int n_bins,
                                              double confidence = tol::kDefaultConfidence);

}  // namespace crush::stats
