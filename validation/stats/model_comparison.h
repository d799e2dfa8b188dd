// Log-normal against power law on the same range: Vuong's (1989) normalised log-likelihood ratio test for
// non-nested models, as used by Clauset, Shalizi & Newman (2009) Sec. 5. The paper says the single grain's
// fragments are log-normal (Fig. 6) and the packed bed's are a power law (Fig. 11); this test says which
// the data prefer and how significantly.
#pragma once

#include <vector>

#include "validation/stats/lognormal.h"
#include "validation/stats/power_law.h"
#include "validation/stats/status.h"

namespace crush::stats {

enum class PreferredModel { kLogNormal, kPowerLaw, kUndecided };
std::string to_string(PreferredModel m);

struct VuongOptions {
  double significance = 0.05;              // two-sided level below which a preference is declared
  bool constrain_lognormal_median = true;  // see fit_lognormal_truncated: keeps the log-normal from becoming
                                           // a power law in disguise (mu -> -inf), which makes the test void
};

struct VuongResult {
  Status status = Status::kInvalidInput;
  int n = 0;                        // points in [x_min, x_max]
  double log_likelihood_ratio = kNaN;  // R = sum_i [ln p_LN(x_i) - ln p_PL(x_i)]; > 0 favours log-normal
  double normalized_ratio = kNaN;      // z = R / (sqrt(n) s), s the standard deviation of the pointwise terms
  double p_value = kNaN;               // two-sided, P(|N(0,1)| > |z|) = erfc(|z| / sqrt 2)
  PreferredModel preferred = PreferredModel::kUndecided;
  TruncatedLogNormalFit lognormal;     // both fitted by MLE to the points in range, normalised to the range
  PowerLawFit power_law;
};

// Both models are truncated to [x_min, x_max] (x_max may be +inf) and fitted there by maximum likelihood.
// A log-normal fit that ends on its median constraint (kAtBoundary) is accepted. Needs n >= 10 in range.
VuongResult compare_lognormal_power_law(const std::vector<double>& x, double x_min, double x_max = kInfinity,
                                        const VuongOptions& options = {});

}  // namespace crush::stats
