#include "validation/stats/linear_fit.h"

#include <gsl/gsl_fit.h>
#include <gsl/gsl_statistics_double.h>

#include <cmath>
#include <vector>

namespace crush::stats {
namespace {

bool all_finite(const std::vector<double>& v) {
  for (double e : v) {
    if (!std::isfinite(e)) return false;
  }
  return true;
}

// The points a fit uses (those with a non-zero weight), after the checks both fits share (gather).
struct Points {
  std::vector<double> x, y, w;  // the points with w > 0 (w = 1 for the plain fit)
  double sum_w = 0.0;
  double x_scale = 0.0;         // max |x|, for the degeneracy test
};

// Fills `fit.status` with kInvalidInput / kTooFewPoints and returns false when the input cannot be fitted.
bool gather(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>* w,
            double confidence, LineFit& fit, Points& p) {
  fit.confidence = confidence;
  if (x.size() != y.size() || (w != nullptr && w->size() != x.size()) || !(confidence > 0.0 && confidence < 1.0) ||
      !all_finite(x) || !all_finite(y) || (w != nullptr && !all_finite(*w))) {
    fit.status = Status::kInvalidInput;
    return false;
  }
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double wi = (w != nullptr) ? (*w)[i] : 1.0;
    if (wi < 0.0) {
      fit.status = Status::kInvalidInput;
      return false;
    }
    if (wi == 0.0) continue;
    p.x.push_back(x[i]);
    p.y.push_back(y[i]);
    p.w.push_back(wi);
    p.sum_w += wi;
    p.x_scale = std::fmax(p.x_scale, std::fabs(x[i]));
  }
  fit.n = static_cast<int>(p.x.size());
  fit.dof = fit.n - 2;
  if (fit.n < 3) {
    fit.status = Status::kTooFewPoints;
    return false;
  }
  return true;
}

// All x equal (relative to their magnitude): the slope is undefined. sxx = sum w (x - x_mean)^2.
bool degenerate(double sxx, const Points& p) {
  return std::sqrt(sxx / p.sum_w) <= tol::kRelativeSpread * std::fmax(p.x_scale, 1.0);
}

// The parameters' (co)variances for a residual variance per unit weight s2.
struct Covariance {
  double slope = 0.0, intercept = 0.0, intercept_slope = 0.0;
};

// The errors, intervals and R^2 of a fitted line: `covariance(s2)` gives the (co)variances, ss_res is the
// weighted sum of squared residuals, syy the weighted total sum of squares of y.
template <class CovarianceOf>
void finish(LineFit& fit, WeightKind kind, const CovarianceOf& covariance, double ss_res, double syy) {
  const double dof = static_cast<double>(fit.dof);
  // Residual variance per unit weight; for known inverse variances the scale is 1 by definition.
  const double s2 = (kind == WeightKind::kInverseVariance) ? 1.0 : ss_res / dof;
  fit.residual_std = std::sqrt(ss_res / dof);
  const Covariance c = covariance(s2);
  fit.se_slope = std::sqrt(c.slope);
  fit.se_intercept = std::sqrt(c.intercept);
  fit.cov_intercept_slope = c.intercept_slope;
  const double q = (kind == WeightKind::kInverseVariance) ? normal_two_sided_quantile(fit.confidence)
                                                          : student_t_two_sided_quantile(fit.confidence, dof);
  if (!std::isfinite(q)) {
    fit.status = Status::kInvalidInput;
    return;
  }
  fit.ci_slope = {fit.slope - q * fit.se_slope, fit.slope + q * fit.se_slope};
  fit.ci_intercept = {fit.intercept - q * fit.se_intercept, fit.intercept + q * fit.se_intercept};
  // SS_tot = 0 means all y are equal: then the (horizontal) line explains everything there is.
  fit.r_squared = (syy > 0.0) ? 1.0 - ss_res / syy : 1.0;
  fit.status = Status::kOk;
}

}  // namespace

// Ordinary least squares from centred sums (no cancellation from x^2 sums). This arithmetic is what the
// validation report's fits have always run through; gsl_fit_linear would give the same line to rounding
// (its running means round differently), so it stays, and the report's numbers keep their bits.
LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y, double confidence) {
  LineFit fit;
  Points p;
  if (!gather(x, y, nullptr, confidence, fit, p)) return fit;
  const double n = static_cast<double>(fit.n);
  double sum_x = 0.0, sum_y = 0.0;
  for (int i = 0; i < fit.n; ++i) {
    sum_x += p.x[static_cast<std::size_t>(i)];
    sum_y += p.y[static_cast<std::size_t>(i)];
  }
  const double x_mean = sum_x / n;
  const double y_mean = sum_y / n;
  double sxx = 0.0, sxy = 0.0, syy = 0.0;
  for (int i = 0; i < fit.n; ++i) {
    const double dx = p.x[static_cast<std::size_t>(i)] - x_mean;
    const double dy = p.y[static_cast<std::size_t>(i)] - y_mean;
    sxx += dx * dx;
    sxy += dx * dy;
    syy += dy * dy;
  }
  if (degenerate(sxx, p)) {
    fit.status = Status::kDegenerate;
    return fit;
  }
  fit.slope = sxy / sxx;
  fit.intercept = y_mean - fit.slope * x_mean;
  double ss_res = 0.0;
  for (int i = 0; i < fit.n; ++i) {
    const double r = p.y[static_cast<std::size_t>(i)] - fit.intercept - fit.slope * p.x[static_cast<std::size_t>(i)];
    ss_res += r * r;
  }
  const auto covariance = [&](double s2) {
    return Covariance{s2 / sxx, s2 * (1.0 / n + x_mean * x_mean / sxx), -x_mean * s2 / sxx};
  };
  finish(fit, WeightKind::kRelative, covariance, ss_res, syy);
  return fit;
}

// Weighted least squares by GSL: gsl_fit_wlinear gives the line, its covariance for inverse-variance
// weights and chi^2; gsl_stats_wtss the weighted total sums of squares of x (the degeneracy test) and y (R^2).
LineFit fit_line_weighted(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& w,
                          WeightKind kind, double confidence) {
  LineFit fit;
  Points p;
  if (!gather(x, y, &w, confidence, fit, p)) return fit;
  const auto n = static_cast<std::size_t>(fit.n);
  const double sxx = gsl_stats_wtss(p.w.data(), 1, p.x.data(), 1, n);
  if (degenerate(sxx, p)) {
    fit.status = Status::kDegenerate;
    return fit;
  }
  double c0 = 0.0, c1 = 0.0, cov00 = 0.0, cov01 = 0.0, cov11 = 0.0, chisq = 0.0;
  gsl_fit_wlinear(p.x.data(), 1, p.w.data(), 1, p.y.data(), 1, n, &c0, &c1, &cov00, &cov01, &cov11, &chisq);
  fit.intercept = c0;
  fit.slope = c1;
  // GSL's covariance is that of inverse-variance weights (s2 = 1); relative weights scale it by chi^2 / dof.
  const auto covariance = [&](double s2) { return Covariance{s2 * cov11, s2 * cov00, s2 * cov01}; };
  finish(fit, kind, covariance, chisq, gsl_stats_wtss(p.w.data(), 1, p.y.data(), 1, n));
  return fit;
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
