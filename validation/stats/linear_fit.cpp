#include "validation/stats/linear_fit.h"

#include <cmath>

namespace crush::stats {
namespace {

bool all_finite(const std::vector<double>& v) {
  for (double e : v) {
    if (!std::isfinite(e)) return false;
  }
  return true;
}

// The one implementation behind the plain and weighted fits: centred sums (no cancellation from x^2 sums).
LineFit fit_line_impl(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>* w,
                      WeightKind kind, double confidence) {
  LineFit fit;
  fit.confidence = confidence;
  if (x.size() != y.size() || (w != nullptr && w->size() != x.size()) || !(confidence > 0.0 && confidence < 1.0) ||
      !all_finite(x) || !all_finite(y) || (w != nullptr && !all_finite(*w))) {
    fit.status = Status::kInvalidInput;
    return fit;
  }
  double sum_w = 0.0;
  double sum_wx = 0.0;
  double sum_wy = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double wi = (w != nullptr) ? (*w)[i] : 1.0;
    if (wi < 0.0) {
      fit.status = Status::kInvalidInput;
      return fit;
    }
    if (wi == 0.0) continue;
    ++n;
    sum_w += wi;
    sum_wx += wi * x[i];
    sum_wy += wi * y[i];
  }
  fit.n = n;
  fit.dof = n - 2;
  if (n < 3) {
    fit.status = Status::kTooFewPoints;
    return fit;
  }
  const double x_mean = sum_wx / sum_w;
  const double y_mean = sum_wy / sum_w;
  double sxx = 0.0;
  double sxy = 0.0;
  double syy = 0.0;
  double x_scale = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double wi = (w != nullptr) ? (*w)[i] : 1.0;
    if (wi == 0.0) continue;
    const double dx = x[i] - x_mean;
    const double dy = y[i] - y_mean;
    sxx += wi * dx * dx;
    sxy += wi * dx * dy;
    syy += wi * dy * dy;
    x_scale = std::fmax(x_scale, std::fabs(x[i]));
  }
  // All x equal (relative to their magnitude): the slope is undefined.
  if (std::sqrt(sxx / sum_w) <= tol::kRelativeSpread * std::fmax(x_scale, 1.0)) {
    fit.status = Status::kDegenerate;
    return fit;
  }
  fit.slope = sxy / sxx;
  fit.intercept = y_mean - fit.slope * x_mean;
  double ss_res = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double wi = (w != nullptr) ? (*w)[i] : 1.0;
    if (wi == 0.0) continue;
    const double r = y[i] - fit.intercept - fit.slope * x[i];
    ss_res += wi * r * r;
  }
  const double dof = static_cast<double>(fit.dof);
  // Residual variance per unit weight; for known inverse variances the scale is 1 by definition.
  const double s2 = (kind == WeightKind::kInverseVariance) ? 1.0 : ss_res / dof;
  fit.residual_std = std::sqrt(ss_res / dof);
  const double var_slope = s2 / sxx;
  const double var_intercept = s2 * (1.0 / sum_w + x_mean * x_mean / sxx);
  fit.se_slope = std::sqrt(var_slope);
  fit.se_intercept = std::sqrt(var_intercept);
  fit.cov_intercept_slope = -x_mean * s2 / sxx;
  const double q = (kind == WeightKind::kInverseVariance) ? normal_two_sided_quantile(confidence)
                                                          : student_t_two_sided_quantile(confidence, dof);
  if (!std::isfinite(q)) {
    fit.status = Status::kInvalidInput;
    return fit;
  }
  fit.ci_slope = {fit.slope - q * fit.se_slope, fit.slope + q * fit.se_slope};
  fit.ci_intercept = {fit.intercept - q * fit.se_intercept, fit.intercept + q * fit.se_intercept};
  // SS_tot = 0 means all y are equal: then the (horizontal) line explains everything there is.
  fit.r_squared = (syy > 0.0) ? 1.0 - ss_res / syy : 1.0;
  fit.status = Status::kOk;
  return fit;
}

}  // namespace

LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y, double confidence) {
  return fit_line_impl(x, y, nullptr, WeightKind::kRelative, confidence);
}

LineFit fit_line_weighted(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& w,
                          WeightKind kind, double confidence) {
  return fit_line_impl(x, y, &w, kind, confidence);
}

PowerFit fit_power_law_loglog(const std::vector<double>& x, const std::vector<double>& y, double confidence) {
  PowerFit fit;
  if (x.size() != y.size() || !all_finite(x) || !all_finite(y)) {
    fit.status = Status::kInvalidInput;
    return fit;
  }
  std::vector<double> lx(x.size());
  std::vector<double> ly(y.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!(x[i] > 0.0) || !(y[i] > 0.0)) {
      fit.status = Status::kNonPositive;
      return fit;
    }
    lx[i] = std::log(x[i]);
    ly[i] = std::log(y[i]);
  }
  fit.line = fit_line(lx, ly, confidence);
  fit.status = fit.line.status;
  if (fit.status != Status::kOk) return fit;
  fit.exponent = fit.line.slope;
  fit.se_exponent = fit.line.se_slope;
  fit.ci_exponent = fit.line.ci_slope;
  fit.prefactor = std::exp(fit.line.intercept);
  fit.ci_prefactor = {std::exp(fit.line.ci_intercept.lo), std::exp(fit.line.ci_intercept.hi)};
  fit.r_squared = fit.line.r_squared;
  return fit;
}

ExponentialFit fit_exponential(const std::vector<double>& x, const std::vector<double>& y, double confidence) {
  ExponentialFit fit;
  if (x.size() != y.size() || !all_finite(x) || !all_finite(y)) {
    fit.status = Status::kInvalidInput;
    return fit;
  }
  std::vector<double> ly(y.size());
  for (std::size_t i = 0; i < y.size(); ++i) {
    if (!(y[i] > 0.0)) {
      fit.status = Status::kNonPositive;
      return fit;
    }
    ly[i] = std::log(y[i]);
  }
  fit.line = fit_line(x, ly, confidence);
  fit.status = fit.line.status;
  if (fit.status != Status::kOk) return fit;
  fit.rate = fit.line.slope;
  fit.se_rate = fit.line.se_slope;
  fit.ci_rate = fit.line.ci_slope;
  fit.amplitude = std::exp(fit.line.intercept);
  fit.ci_amplitude = {std::exp(fit.line.ci_intercept.lo), std::exp(fit.line.ci_intercept.hi)};
  fit.r_squared = fit.line.r_squared;
  return fit;
}

}  // namespace crush::stats
