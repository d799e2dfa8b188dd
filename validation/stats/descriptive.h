// Small descriptive helpers: mean and standard deviation with confidence intervals, quantiles, and the
// weighted empirical CDF behind the paper's cumulative volume fractions (CVF, Figs. 6(a), 11(a)).
#pragma once

#include <vector>

#include "validation/stats/stats_tolerances.h"
#include "validation/stats/status.h"

namespace crush::stats {

struct MeanStd {
  Status status = Status::kInvalidInput;
  int n = 0;
  double mean = kNaN;
  double std_dev = kNaN;     // sample standard deviation (n - 1 in the denominator)
  double se_mean = kNaN;     // std_dev / sqrt(n)
  Interval ci_mean;          // Student t, n - 1 degrees of freedom
  Interval ci_std_dev;       // exact for normal data: chi^2 with n - 1 degrees of freedom
  double confidence = kNaN;
};
// Needs n >= 2 (kTooFewPoints). All values equal is kOk with std_dev = 0 and zero-width intervals.
MeanStd mean_std(const std::vector<double>& x, double confidence = tol::kDefaultConfidence);

struct QuantileResult {
  Status status = Status::kInvalidInput;
  double value = kNaN;
};
// Sample quantile with linear interpolation between order statistics at position (n - 1) p (Hyndman & Fan
// type 7, numpy's default; GSL gsl_stats_quantile_from_sorted_data). p in [0, 1], n >= 1.
QuantileResult quantile(const std::vector<double>& x, double p);

// Kish's effective sample size (sum w)^2 / sum w^2 of a weighted sample: n for equal weights.
double effective_sample_size(const std::vector<double>& w);

// A weighted empirical CDF: x sorted ascending (ties kept as separate points), cdf[i] = sum_{j <= i} w_j / W.
// With unit weights cdf[i] = (i + 1) / n, the ordinary ECDF.
struct WeightedEcdf {
  Status status = Status::kInvalidInput;
  std::vector<double> x;
  std::vector<double> weight;   // normalised to sum 1, in the order of x
  std::vector<double> cdf;
  double effective_n = kNaN;    // Kish

  // F(v) = total normalised weight of points <= v (a right-continuous step function).
  double evaluate(double v) const;
  // Weighted quantile by linear interpolation between plotting positions P_i = cdf[i] - weight[i] / 2
  // (Hazen's (i - 1/2) / n for unit weights), clamped to [x_0, x_{n-1}] outside [P_0, P_{n-1}].
  double quantile(double p) const;
};

// Needs n >= 1, weights >= 0 with a positive sum, finite values; weights empty means unit weights.
WeightedEcdf weighted_ecdf(const std::vector<double>& x, const std::vector<double>& w = {});

// Cumulative volume fraction of fragment sizes (the paper's CVF): the weighted ECDF of d / d_max where each
// fragment weighs its volume. `volumes` empty means volume proportional to d^3 (the same shape for every
// fragment). d_max <= 0 means "use the largest d". Sizes must be > 0 (kNonPositive).
WeightedEcdf cumulative_volume_fraction(const std::vector<double>& d, const std::vector<double>& volumes = {},
                                        double d_max = 0.0);

}  // namespace crush::stats
