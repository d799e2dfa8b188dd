#include "validation/stats/power_law.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>

#include <algorithm>
#include <cmath>
#include <memory>

namespace crush::stats {
namespace {

// The truncated law in u = ln(x / x_min) on [0, U], U = ln(x_max / x_min), has density proportional to
// exp(-b u), b = alpha - 1. With s = b U its moments are E[u] = U m(s) and Var[u] = U^2 v(s):
//   m(s) = 1/s - 1/expm1(s),   v(s) = 1/s^2 - e^s / expm1(s)^2.
double scaled_mean(double s) {
  if (std::fabs(s) < tol::kPowerLawSeriesThreshold) return 0.5 - s / 12.0 + s * s * s / 720.0;
  return 1.0 / s - 1.0 / std::expm1(s);
}

double scaled_variance(double s) {
  if (std::fabs(s) < tol::kPowerLawSeriesThreshold) return 1.0 / 12.0 - s * s / 240.0;
  // e^s / expm1(s)^2 = 1 / (expm1(s) * (1 - e^-s)), which neither overflows nor loses sign for |s| large.
  return 1.0 / (s * s) - 1.0 / (std::expm1(s) * -std::expm1(-s));
}

// ln of g(s) = (1 - e^-s) / s (g(0) = 1): the truncated normalisation is Z = x_min^(1-alpha) U g(s).
double log_g(double s) {
  if (s == 0.0) return 0.0;
  if (s > 0.0) return std::log(-std::expm1(-s)) - std::log(s);
  return -s + std::log1p(-std::exp(s)) - std::log(-s);
}

struct MeanEquation {
  double target;  // mean u / U in (0, 1)
};

double mean_equation(double s, void* params) {
  return scaled_mean(s) - static_cast<const MeanEquation*>(params)->target;
}

double ks_distance_sorted(const std::vector<double>& sorted, std::size_t begin, std::size_t end, double alpha,
                          double x_min, double x_max) {
  const double n = static_cast<double>(end - begin);
  double d = 0.0;
  for (std::size_t i = begin; i < end; ++i) {
    const double f = power_law_cdf(sorted[i], alpha, x_min, x_max);
    const double k = static_cast<double>(i - begin);
    d = std::fmax(d, std::fmax((k + 1.0) / n - f, f - k / n));
  }
  return d;
}

}  // namespace

double power_law_log_pdf(double x, double alpha, double x_min, double x_max) {
  if (!(x >= x_min && x <= x_max) || !(x_min > 0.0)) return -kInfinity;
  if (x_max == kInfinity) {
    if (!(alpha > 1.0)) return kNaN;
    return std::log(alpha - 1.0) - std::log(x_min) - alpha * std::log(x / x_min);
  }
  const double big_u = std::log(x_max / x_min);
  const double s = (alpha - 1.0) * big_u;
  // ln p(x) = -alpha ln x - ln Z, ln Z = (1 - alpha) ln x_min + ln U + ln g(s).
  return -alpha * std::log(x / x_min) - std::log(x_min) - std::log(big_u) - log_g(s);
}

double power_law_cdf(double x, double alpha, double x_min, double x_max) {
  if (!(x_min > 0.0)) return kNaN;
  if (x <= x_min) return 0.0;
  if (x >= x_max) return 1.0;
  const double u = std::log(x / x_min);
  if (x_max == kInfinity) {
    if (!(alpha > 1.0)) return kNaN;
    return -std::expm1(-(alpha - 1.0) * u);
  }
  const double big_u = std::log(x_max / x_min);
  const double b = alpha - 1.0;
  const double s = b * big_u;
  if (std::fabs(s) < tol::kPowerLawSeriesThreshold) return u / big_u;
  if (s > 0.0) return std::expm1(-b * u) / std::expm1(-s);
  // b < 0: divide through by e^{-s} so that nothing overflows.
  return std::exp(-b * u + s) * std::expm1(b * u) / std::expm1(s);
}

PowerLawFit fit_power_law(const std::vector<double>& x, double x_min, double x_max, double confidence) {
  ensure_gsl_error_handler_off();
  PowerLawFit fit;
  fit.x_min = x_min;
  fit.x_max = x_max;
  fit.confidence = confidence;
  if (std::isnan(x_min) || std::isnan(x_max) || !(x_max > x_min) || !(confidence > 0.0 && confidence < 1.0)) {
    return fit;
  }
  if (!(x_min > 0.0)) {
    fit.status = Status::kNonPositive;
    return fit;
  }
  for (double v : x) {
    if (!std::isfinite(v)) return fit;
  }
  double sum_u = 0.0;
  std::vector<double> tail;
  for (double v : x) {
    if (v >= x_min && v <= x_max) {
      sum_u += std::log(v / x_min);
      tail.push_back(v);
    }
  }
  fit.n = static_cast<int>(tail.size());
  if (tail.size() < 2) {
    fit.status = Status::kTooFewPoints;
    return fit;
  }
  const double n = static_cast<double>(tail.size());
  const double mean_u = sum_u / n;
  const double z = normal_two_sided_quantile(confidence);
  if (!(mean_u > 0.0)) {
    fit.status = Status::kDegenerate;
    return fit;
  }
  if (x_max == kInfinity) {
    fit.alpha = 1.0 + n / sum_u;  // Clauset et al. (2009) Eq. (3.1)
    fit.se_alpha = (fit.alpha - 1.0) / std::sqrt(n);
  } else {
    const double big_u = std::log(x_max / x_min);
    const double target = mean_u / big_u;
    if (!(target < 1.0)) {
      fit.status = Status::kDegenerate;  // every point at x_max
      return fit;
    }
    // m(s) is decreasing from 1 (s -> -inf) to 0 (s -> inf), with m(1/t) < t and m(-1/(1-t)) > t, so the
    // root lies in this bracket (widened by 1 for safety).
    double s_lo = -1.0 / (1.0 - target) - 1.0;
    double s_hi = 1.0 / target + 1.0;
    MeanEquation eq{target};
    gsl_function fn{&mean_equation, &eq};
    std::unique_ptr<gsl_root_fsolver, decltype(&gsl_root_fsolver_free)> solver(
        gsl_root_fsolver_alloc(gsl_root_fsolver_brent), &gsl_root_fsolver_free);
    if (!solver || gsl_root_fsolver_set(solver.get(), &fn, s_lo, s_hi) != GSL_SUCCESS) {
      fit.status = Status::kNoRoot;
      return fit;
    }
    bool converged = false;
    for (int it = 0; it < tol::kRootMaxIterations; ++it) {
      fit.iterations = it + 1;
      if (gsl_root_fsolver_iterate(solver.get()) != GSL_SUCCESS) break;
      s_lo = gsl_root_fsolver_x_lower(solver.get());
      s_hi = gsl_root_fsolver_x_upper(solver.get());
      if (gsl_root_test_interval(s_lo, s_hi, tol::kRootAbs, tol::kRootRel) == GSL_SUCCESS) {
        converged = true;
        break;
      }
    }
    if (!converged) {
      fit.status = Status::kNotConverged;
      return fit;
    }
    const double s = gsl_root_fsolver_root(solver.get());
    fit.alpha = 1.0 + s / big_u;
    // Fisher information per point of the exponential family: Var_alpha[ln x].
    fit.se_alpha = 1.0 / std::sqrt(n * big_u * big_u * scaled_variance(s));
  }
  fit.ci_alpha = {fit.alpha - z * fit.se_alpha, fit.alpha + z * fit.se_alpha};
  double ll = 0.0;
  for (double v : tail) ll += power_law_log_pdf(v, fit.alpha, x_min, x_max);
  fit.log_likelihood = ll;
  std::sort(tail.begin(), tail.end());
  fit.ks_distance = ks_distance_sorted(tail, 0, tail.size(), fit.alpha, x_min, x_max);
  fit.status = Status::kOk;
  return fit;
}

PowerLawFit fit_power_law_select_xmin(const std::vector<double>& x, const XminSelectionOptions& options) {
  PowerLawFit best;
  if (options.min_tail < 2 || options.max_candidates < 1) return best;
  std::vector<double> sorted;
  for (double v : x) {
    if (!std::isfinite(v)) return best;
    if (!(v > 0.0)) continue;  // a power law lives on x > 0; non-positive values can never be in a tail
    if (v <= options.x_max) sorted.push_back(v);
  }
  std::sort(sorted.begin(), sorted.end());
  if (static_cast<int>(sorted.size()) < options.min_tail) {
    best.status = Status::kTooFewPoints;
    return best;
  }
  // Distinct values that leave at least min_tail points at or above them.
  std::vector<std::size_t> starts;
  for (std::size_t i = 0; i + static_cast<std::size_t>(options.min_tail) <= sorted.size(); ++i) {
    if (i == 0 || sorted[i] != sorted[i - 1]) starts.push_back(i);
  }
  if (starts.empty()) {
    best.status = Status::kDegenerate;
    return best;
  }
  const std::size_t n_cand = std::min(starts.size(), static_cast<std::size_t>(options.max_candidates));
  double best_d = kInfinity;
  for (std::size_t c = 0; c < n_cand; ++c) {
    const std::size_t idx = (n_cand == 1) ? 0 : c * (starts.size() - 1) / (n_cand - 1);
    const double x_min = sorted[starts[idx]];
    const PowerLawFit f = fit_power_law(sorted, x_min, options.x_max, options.confidence);
    if (f.status != Status::kOk) continue;
    if (f.ks_distance < best_d) {
      best_d = f.ks_distance;
      best = f;
    }
  }
  if (!std::isfinite(best_d)) best.status = Status::kDegenerate;
  return best;
}

LogBinnedDensity log_binned_density(const std::vector<double>& x, double lo, double hi, int n_bins) {
  LogBinnedDensity r;
  if (std::isnan(lo) || !std::isfinite(hi) || !(hi > lo) || n_bins < 1) return r;
  if (!(lo > 0.0)) {
    r.status = Status::kNonPositive;
    return r;
  }
  for (double v : x) {
    if (!std::isfinite(v)) return r;
  }
  r.n_total = static_cast<int>(x.size());
  if (x.empty()) {
    r.status = Status::kTooFewPoints;
    return r;
  }
  const double log_lo = std::log(lo);
  const double log_width = (std::log(hi) - log_lo) / n_bins;
  std::vector<int> counts(static_cast<std::size_t>(n_bins), 0);
  for (double v : x) {
    if (!(v >= lo && v <= hi)) continue;
    int k = static_cast<int>(std::floor((std::log(v) - log_lo) / log_width));
    k = std::clamp(k, 0, n_bins - 1);  // v == hi (and rounding at edges) into the last / first bin
    ++counts[static_cast<std::size_t>(k)];
  }
  const double n = static_cast<double>(x.size());
  for (int k = 0; k < n_bins; ++k) {
    const int c = counts[static_cast<std::size_t>(k)];
    if (c == 0) continue;
    const double e0 = std::exp(log_lo + log_width * k);
    const double e1 = std::exp(log_lo + log_width * (k + 1));
    r.centre.push_back(std::sqrt(e0 * e1));
    r.density.push_back(static_cast<double>(c) / (n * (e1 - e0)));
    r.count.push_back(c);
  }
  r.status = Status::kOk;
  return r;
}

LogBinnedPowerLawFit fit_power_law_log_binned(const std::vector<double>& x, double lo, double hi, int n_bins,
                                              double confidence) {
  LogBinnedPowerLawFit fit;
  fit.density = log_binned_density(x, lo, hi, n_bins);
  fit.status = fit.density.status;
  if (fit.status != Status::kOk) return fit;
  fit.bins_used = static_cast<int>(fit.density.centre.size());
  const PowerFit pf = fit_power_law_loglog(fit.density.centre, fit.density.density, confidence);
  fit.line = pf.line;
  fit.status = pf.status;
  if (fit.status != Status::kOk) return fit;
  fit.slope = pf.exponent;
  fit.ci_slope = pf.ci_exponent;
  fit.alpha = -pf.exponent;
  fit.se_alpha = pf.se_exponent;
  fit.ci_alpha = {-pf.ci_exponent.hi, -pf.ci_exponent.lo};
  fit.r_squared = pf.r_squared;
  return fit;
}

}  // namespace crush::stats
