// Tests of the paper's model claims that can fail (issue 14):
//  - lilliefors_lognormal_weighted: a parametric-bootstrap (Lilliefors 1967) p-value of the KS distance of a
//    (volume-)weighted sample against the log-normal fitted to the same sample. The plain KS p-value with
//    fitted parameters is far too large (goodness_of_fit.h says so); the bootstrap draws samples from the
//    fitted log-normal, refits each and takes the distribution of their distances as the null.
//  - compare_exponential_linear: the exponential A = a exp(c u) against the line A = a + b u on the same
//    response A (not R^2 of ln A against R^2 of A): both fitted by least squares on A with Gaussian errors,
//    two parameters each, so AIC_lin - AIC_exp = n ln(RSS_lin / RSS_exp).
#pragma once

#include <cstdint>
#include <vector>

#include "validation/stats/status.h"

namespace crush::stats {

struct LillieforsResult {
  Status status = Status::kInvalidInput;
  int n = 0;
  double mu = kNaN, sigma = kNaN;  // weighted fit of ln x
  double statistic = kNaN;         // weighted KS distance against the fit
  double p_value = kNaN;           // (1 + #{D_b >= D}) / (B + 1)
  int replicates = 0;
};

// Null samples: n log-normal (mu, sigma) draws, sorted, carrying the sample's weights in the order of its
// sorted x (so a weight stays with its rank, e.g. a volume with its size); each is refitted (weighted) and
// its weighted KS distance taken. Fixed seed (GSL mt19937): the p-value is reproducible. Needs n >= 2, x > 0,
// w >= 0 with a positive sum, replicates >= 1.
LillieforsResult lilliefors_lognormal_weighted(const std::vector<double>& x, const std::vector<double>& w,
                                               int replicates = 999, std::uint64_t seed = 14);

struct ExpLinComparison {
  Status status = Status::kInvalidInput;
  int n = 0;
  double amplitude = kNaN, rate = kNaN;  // exponential, least squares on A
  double intercept = kNaN, slope = kNaN; // line
  double rss_exponential = kNaN, rss_linear = kNaN;
  double delta_aic = kNaN;               // AIC_lin - AIC_exp: > 0 favours the exponential
};

// Least squares of y on x for both models; the exponential's rate by a golden-section search on the profile
// RSS(c) (amplitude in closed form for each c) over |c| <= max_rate after a grid scan. Needs n >= 3 and x not
// all equal; kDegenerate when either RSS is 0 (a perfect fit of one model: delta_aic +-inf is returned).
ExpLinComparison compare_exponential_linear(const std::vector<double>& x, const std::vector<double>& y,
                                            double max_rate = 20.0);

}  // namespace crush::stats
