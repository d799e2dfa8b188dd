// Data-collapse exponent of the single grain's fragment size distributions (Fig. 6(c), 6(d)): samples taken
// at several plate heights h collapse onto one curve when sizes are rescaled x -> x h^-gamma (paper:
// gamma = 0.7). This finds the gamma that minimises a stated spread of the rescaled distributions.
#pragma once

#include <cstdint>
#include <vector>

#include "validation/stats/stats_tolerances.h"
#include "validation/stats/status.h"

namespace crush::stats {

struct CollapseSample {
  std::vector<double> x;  // sizes (> 0), e.g. d / d_max
  std::vector<double> w;  // weights (empty = unit weights; volumes for cumulative volume fractions)
  double h = kNaN;        // control value (> 0), e.g. the plate height
};

enum class CollapseMeasure {
  // S(gamma) = (1/P) sum_p Var_k[ln Q_k(p) - gamma ln h_k]: the across-sample variance (divisor K) of the
  // rescaled log-quantiles, averaged over the quantile grid; Q_k is the weighted quantile of sample k
  // (WeightedEcdf::quantile). S is a quadratic in gamma, so its exact minimiser is also reported.
  kLogQuantileVariance,
  // S(gamma) = mean over pairs k < l of the (weighted) two-sample KS distance between the rescaled samples.
  // Piecewise constant in gamma: Brent then refines only to the resolution of the data.
  kMeanPairwiseKs,
};

struct CollapseOptions {
  CollapseMeasure measure = CollapseMeasure::kLogQuantileVariance;
  std::vector<double> quantile_levels;  // empty: 0.10, 0.15, ..., 0.90 (tails left out: they are noisy)
  double gamma_lo = -3.0;               // search range of the bracketing scan
  double gamma_hi = 3.0;
  int scan_points = 121;
  int bootstrap_replicates = 0;         // > 0: resample every sample with replacement (crush::Rng) and refit
  std::uint64_t bootstrap_seed = 1;
  double confidence = tol::kDefaultConfidence;
};

struct CollapseResult {
  Status status = Status::kInvalidInput;
  double gamma = kNaN;            // Brent minimiser of S after the scan
  double spread = kNaN;           // S(gamma)
  double gamma_closed_form = kNaN;  // exact minimiser of the quadratic (kLogQuantileVariance only)
  int iterations = 0;             // Brent iterations
  // Bootstrap (if requested): standard deviation and percentile interval of the refitted gammas.
  double se_gamma = kNaN;
  Interval ci_gamma;
  int bootstrap_used = 0;         // replicates whose refit was kOk
};

// Needs >= 2 samples with at least 2 distinct h (kDegenerate otherwise), >= 2 points each (kTooFewPoints),
// x > 0 and h > 0 (kNonPositive). A scan minimum at the edge of [gamma_lo, gamma_hi] gives kAtBoundary.
CollapseResult fit_collapse_exponent(const std::vector<CollapseSample>& samples, const CollapseOptions& options = {});

}  // namespace crush::stats
