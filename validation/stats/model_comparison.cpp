#include "validation/stats/model_comparison.h"

#include <cmath>

namespace crush::stats {
namespace {
// Below this many points the normal approximation of Vuong's statistic is not worth reporting.
constexpr int kVuongMinPoints = 10;
}  // namespace

std::string to_string(PreferredModel m) {
  switch (m) {
    case PreferredModel::kLogNormal: return "lognormal";
    case PreferredModel::kPowerLaw: return "power_law";
    case PreferredModel::kUndecided: return "undecided";
  }
  return "unknown";
}

VuongResult compare_lognormal_power_law(const std::vector<double>& x, double x_min, double x_max,
                                        const VuongOptions& options) {
  VuongResult r;
  if (!(options.significance > 0.0 && options.significance < 1.0)) return r;
  r.power_law = fit_power_law(x, x_min, x_max);
  if (r.power_law.status != Status::kOk) {
    r.status = r.power_law.status;
    return r;
  }
  r.lognormal = fit_lognormal_truncated(x, x_min, x_max, options.constrain_lognormal_median);
  if (r.lognormal.status != Status::kOk && r.lognormal.status != Status::kAtBoundary) {
    r.status = r.lognormal.status;
    return r;
  }
  std::vector<double> terms;
  for (double v : x) {
    if (!(v >= x_min && v <= x_max)) continue;
    terms.push_back(lognormal_truncated_log_pdf(v, r.lognormal.mu, r.lognormal.sigma, x_min, x_max) -
                    power_law_log_pdf(v, r.power_law.alpha, x_min, x_max));
  }
  r.n = static_cast<int>(terms.size());
  if (r.n < kVuongMinPoints) {
    r.status = Status::kTooFewPoints;
    return r;
  }
  const double n = static_cast<double>(terms.size());
  double sum = 0.0;
  for (double t : terms) sum += t;
  const double mean = sum / n;
  double var = 0.0;
  for (double t : terms) var += (t - mean) * (t - mean);
  var /= n;
  r.log_likelihood_ratio = sum;
  if (!std::isfinite(sum) || !(var > 0.0)) {
    // Identical pointwise likelihoods: the test carries no information.
    r.status = Status::kDegenerate;
    return r;
  }
  r.normalized_ratio = sum / std::sqrt(n * var);
  r.p_value = std::erfc(std::fabs(r.normalized_ratio) / std::sqrt(2.0));
  if (r.p_value < options.significance) {
    r.preferred = (r.normalized_ratio > 0.0) ? PreferredModel::kLogNormal : PreferredModel::kPowerLaw;
  }
  r.status = Status::kOk;
  return r;
}

}  // namespace crush::stats
