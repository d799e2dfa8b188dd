#include "validation/stats/weibull.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_math.h>
#include <gsl/gsl_roots.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "solver/common/constants.h"

namespace crush::stats {
namespace {

// Euler-Mascheroni constant, for the scale's asymptotic variance.
constexpr double kEulerGamma = 0.57721566490153286061;

struct ProfileData {
  const std::vector<double>* log_y;  // ln(x / max x) <= 0
  double mean_log_y;
};

double profile_equation(double m, void* params) {
  const auto* d = static_cast<const ProfileData*>(params);
  double s0 = 0.0;
  double s1 = 0.0;
  for (double l : *d->log_y) {
    const double e = std::exp(m * l);  // y^m in (0, 1]
    s0 += e;
    s1 += e * l;
  }
  return s1 / s0 - 1.0 / m - d->mean_log_y;
}

}  // namespace

double weibull_cdf(double x, double shape, double scale) {
  if (!(x > 0.0)) return 0.0;
  return -std::expm1(-std::pow(x / scale, shape));
}

WeibullFit fit_weibull(const std::vector<double>& x, double confidence) {
  ensure_gsl_error_handler_off();
  WeibullFit fit;
  fit.n = static_cast<int>(x.size());
  fit.confidence = confidence;
  if (!(confidence > 0.0 && confidence < 1.0)) return fit;
  for (double v : x) {
    if (!std::isfinite(v)) return fit;
  }
  for (double v : x) {
    if (!(v > 0.0)) {
      fit.status = Status::kNonPositive;
      return fit;
    }
  }
  if (x.size() < 2) {
    fit.status = Status::kTooFewPoints;
    return fit;
  }
  const double x_max = *std::max_element(x.begin(), x.end());
  const double x_min = *std::min_element(x.begin(), x.end());
  if (!(x_max - x_min > tol::kRelativeSpread * x_max)) {
    fit.status = Status::kDegenerate;
    return fit;
  }
  std::vector<double> log_y(x.size());
  double mean_log_y = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    log_y[i] = std::log(x[i] / x_max);
    mean_log_y += log_y[i];
  }
  mean_log_y /= static_cast<double>(x.size());
  ProfileData data{&log_y, mean_log_y};
  gsl_function fn{&profile_equation, &data};
  // Bracket: the equation goes to -inf as m -> 0 and to -mean ln y > 0 as m -> inf.
  double lo = 1.0;
  double hi = 1.0;
  int steps = 0;
  while (profile_equation(lo, &data) > 0.0 && steps++ < tol::kBracketMaxSteps) lo /= tol::kBracketGrowth;
  steps = 0;
  while (profile_equation(hi, &data) < 0.0 && steps++ < tol::kBracketMaxSteps) hi *= tol::kBracketGrowth;
  if (!(profile_equation(lo, &data) <= 0.0 && profile_equation(hi, &data) >= 0.0)) {
    fit.status = Status::kNoRoot;
    return fit;
  }
  std::unique_ptr<gsl_root_fsolver, decltype(&gsl_root_fsolver_free)> solver(
      gsl_root_fsolver_alloc(gsl_root_fsolver_brent), &gsl_root_fsolver_free);
  double m = kNaN;
  if (profile_equation(lo, &data) == 0.0) {
    m = lo;
  } else if (profile_equation(hi, &data) == 0.0) {
    m = hi;
  } else {
    if (!solver || gsl_root_fsolver_set(solver.get(), &fn, lo, hi) != GSL_SUCCESS) {
      fit.status = Status::kNoRoot;
      return fit;
    }
    for (int it = 0; it < tol::kRootMaxIterations; ++it) {
      fit.iterations = it + 1;
      if (gsl_root_fsolver_iterate(solver.get()) != GSL_SUCCESS) break;
      const double a = gsl_root_fsolver_x_lower(solver.get());
      const double b = gsl_root_fsolver_x_upper(solver.get());
      if (gsl_root_test_interval(a, b, tol::kRootAbs, tol::kRootRel) == GSL_SUCCESS) {
        m = gsl_root_fsolver_root(solver.get());
        break;
      }
    }
    if (std::isnan(m)) {
      fit.status = Status::kNotConverged;
      return fit;
    }
  }
  double mean_ym = 0.0;
  for (double l : log_y) mean_ym += std::exp(m * l);
  mean_ym /= static_cast<double>(x.size());
  fit.shape = m;
  fit.scale = x_max * std::pow(mean_ym, 1.0 / m);
  const double n = static_cast<double>(x.size());
  fit.se_shape = m * std::sqrt(6.0 / (kPi * kPi * n));
  const double scale_factor = 1.0 + 6.0 * (1.0 - kEulerGamma) * (1.0 - kEulerGamma) / (kPi * kPi);
  fit.se_scale = fit.scale / m * std::sqrt(scale_factor / n);
  const double z = normal_two_sided_quantile(confidence);
  fit.ci_shape = {m * std::exp(-z * fit.se_shape / m), m * std::exp(z * fit.se_shape / m)};
  fit.ci_scale = {fit.scale * std::exp(-z * fit.se_scale / fit.scale), fit.scale * std::exp(z * fit.se_scale / fit.scale)};
  double ll = 0.0;
  for (double v : x) {
    const double t = v / fit.scale;
    ll += std::log(m / fit.scale) + (m - 1.0) * std::log(t) - std::pow(t, m);
  }
  fit.log_likelihood = ll;
  fit.status = Status::kOk;
  return fit;
}

}  // namespace crush::stats
