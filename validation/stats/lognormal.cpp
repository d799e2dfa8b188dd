#include "validation/stats/lognormal.h"

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_math.h>
#include <gsl/gsl_min.h>
#include <gsl/gsl_multimin.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_sf_erf.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "validation/stats/descriptive.h"

namespace crush::stats {
namespace {

constexpr double kPosInf = std::numeric_limits<double>::infinity();
constexpr double kNegInf = -std::numeric_limits<double>::infinity();
constexpr double kHalfLog2Pi = 0.91893853320467274178;  // 0.5 ln(2 pi)
// A penalty for parameters whose truncated normalisation underflows: larger than any finite -ln L we meet.
constexpr double kPenalty = 1e300;
// Scan half-width (in ln sigma) and points for the 1-D boundary fits before Brent refines. Unit: ln units.
constexpr double kLogSigmaScanHalfWidth = 12.0;
constexpr int kLogSigmaScanPoints = 97;
// Initial Nelder-Mead step as a fraction of the starting sigma (mu) and in ln sigma. Unit: dimensionless.
constexpr double kSimplexInitialStep = 0.1;

// ln Q(z), Q the standard normal survival function, stable far into the upper tail.
double log_normal_survival(double z) {
  if (z == kPosInf) return kNegInf;
  if (z == kNegInf) return 0.0;
  return gsl_sf_log_erfc(z / M_SQRT2) - M_LN2;
}

// ln(Phi(zb) - Phi(za)) for za < zb, without cancellation in either tail.
double log_normal_mass(double za, double zb) {
  if (!(zb > za)) return kNegInf;
  if (za > 0.0) {
    const double la = log_normal_survival(za);
    const double lb = log_normal_survival(zb);
    return la + std::log1p(-std::exp(lb - la));
  }
  // Mirror: Phi(zb) - Phi(za) = Q(-zb) - Q(-za).
  const double la = log_normal_survival(-zb);
  const double lb = log_normal_survival(-za);
  return la + std::log1p(-std::exp(lb - la));
}

// Sufficient statistics of the in-range sample for the truncated log-normal likelihood.
struct LogSample {
  double n = 0.0;
  double mean_log = 0.0;  // mean of ln x
  double var_log = 0.0;   // mean squared deviation of ln x
  double sum_log = 0.0;   // sum of ln x (the Jacobian 1/x)
  double log_lo = 0.0;
  double log_hi = 0.0;    // may be +inf
};

double truncated_neg_log_likelihood(const LogSample& s, double mu, double log_sigma) {
  const double sigma = std::exp(log_sigma);
  if (!(sigma > 0.0) || !std::isfinite(sigma)) return kPenalty;
  const double za = (s.log_lo - mu) / sigma;
  const double zb = (s.log_hi == kPosInf) ? kPosInf : (s.log_hi - mu) / sigma;
  const double log_mass = log_normal_mass(za, zb);
  if (!std::isfinite(log_mass)) return kPenalty;
  const double d = s.mean_log - mu;
  const double quad = s.n * (d * d + s.var_log) / (2.0 * sigma * sigma);
  const double value = s.sum_log + s.n * (log_sigma + kHalfLog2Pi + log_mass) + quad;
  return std::isfinite(value) ? value : kPenalty;
}

struct NmContext {
  const LogSample* sample;
};

double nm_objective(const gsl_vector* v, void* params) {
  const auto* ctx = static_cast<const NmContext*>(params);
  return truncated_neg_log_likelihood(*ctx->sample, gsl_vector_get(v, 0), gsl_vector_get(v, 1));
}

struct BoundaryContext {
  const LogSample* sample;
  double mu;
};

double boundary_objective(double log_sigma, void* params) {
  const auto* ctx = static_cast<const BoundaryContext*>(params);
  return truncated_neg_log_likelihood(*ctx->sample, ctx->mu, log_sigma);
}

// Best ln sigma for fixed mu: grid scan around the start, then Brent. Returns false if the minimum is at the
// scan edge or Brent fails.
bool fit_sigma_at_fixed_mu(const LogSample& s, double mu, double log_sigma_start, double* log_sigma_out,
                           double* value_out) {
  BoundaryContext ctx{&s, mu};
  const double step = 2.0 * kLogSigmaScanHalfWidth / (kLogSigmaScanPoints - 1);
  int best = 0;
  double best_value = kPosInf;
  for (int i = 0; i < kLogSigmaScanPoints; ++i) {
    const double t = log_sigma_start - kLogSigmaScanHalfWidth + step * i;
    const double f = boundary_objective(t, &ctx);
    if (f < best_value) {
      best_value = f;
      best = i;
    }
  }
  if (best == 0 || best == kLogSigmaScanPoints - 1) return false;
  const double a = log_sigma_start - kLogSigmaScanHalfWidth + step * (best - 1);
  const double m = a + step;
  const double b = m + step;
  gsl_function fn{&boundary_objective, &ctx};
  std::unique_ptr<gsl_min_fminimizer, decltype(&gsl_min_fminimizer_free)> minimizer(
      gsl_min_fminimizer_alloc(gsl_min_fminimizer_brent), &gsl_min_fminimizer_free);
  if (!minimizer || gsl_min_fminimizer_set(minimizer.get(), &fn, m, a, b) != GSL_SUCCESS) {
    // The scan's middle point is not strictly lower than both neighbours (flat objective): keep the scan.
    *log_sigma_out = m;
    *value_out = best_value;
    return true;
  }
  for (int it = 0; it < tol::kMinimizerMaxIterations; ++it) {
    if (gsl_min_fminimizer_iterate(minimizer.get()) != GSL_SUCCESS) return false;
    const double lo = gsl_min_fminimizer_x_lower(minimizer.get());
    const double hi = gsl_min_fminimizer_x_upper(minimizer.get());
    if (gsl_min_test_interval(lo, hi, tol::kMinimizerAbs, tol::kMinimizerRel) == GSL_SUCCESS) {
      *log_sigma_out = gsl_min_fminimizer_x_minimum(minimizer.get());
      *value_out = gsl_min_fminimizer_f_minimum(minimizer.get());
      return true;
    }
  }
  return false;
}

LogNormalFit fit_lognormal_impl(const std::vector<double>& x, const std::vector<double>* w, double confidence) {
  ensure_gsl_error_handler_off();
  LogNormalFit fit;
  fit.confidence = confidence;
  fit.n = static_cast<int>(x.size());
  if (!(confidence > 0.0 && confidence < 1.0) || (w != nullptr && w->size() != x.size())) return fit;
  double sum_w = 0.0;
  double sum_wl = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double wi = (w != nullptr) ? (*w)[i] : 1.0;
    if (!std::isfinite(x[i]) || !std::isfinite(wi) || wi < 0.0) return fit;
  }
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!(x[i] > 0.0)) {
      fit.status = Status::kNonPositive;
      return fit;
    }
  }
  if (x.size() < 2) {
    fit.status = Status::kTooFewPoints;
    return fit;
  }
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double wi = (w != nullptr) ? (*w)[i] : 1.0;
    sum_w += wi;
    sum_wl += wi * std::log(x[i]);
  }
  if (!(sum_w > 0.0)) {
    fit.status = Status::kDegenerate;
    return fit;
  }
  const double mu = sum_wl / sum_w;
  double ss = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double wi = (w != nullptr) ? (*w)[i] : 1.0;
    const double d = std::log(x[i]) - mu;
    ss += wi * d * d;
  }
  const double n_eff = (w != nullptr) ? effective_sample_size(*w) : static_cast<double>(x.size());
  fit.effective_n = n_eff;
  const double sigma = std::sqrt(ss / sum_w);
  if (!(sigma > tol::kRelativeSpread * std::fmax(std::fabs(mu), 1.0)) || !(n_eff > 1.0)) {
    fit.status = Status::kDegenerate;
    return fit;
  }
  fit.mu = mu;
  fit.sigma = sigma;
  fit.se_mu = sigma / std::sqrt(n_eff);
  fit.se_sigma = sigma / std::sqrt(2.0 * n_eff);
  const double s = sigma * std::sqrt(n_eff / (n_eff - 1.0));  // the n - 1 standard deviation
  const double t = student_t_two_sided_quantile(confidence, n_eff - 1.0);
  fit.ci_mu = {mu - t * s / std::sqrt(n_eff), mu + t * s / std::sqrt(n_eff)};
  const double alpha = 1.0 - confidence;
  const double chi_hi = gsl_cdf_chisq_Pinv(1.0 - 0.5 * alpha, n_eff - 1.0);
  const double chi_lo = gsl_cdf_chisq_Pinv(0.5 * alpha, n_eff - 1.0);
  fit.ci_sigma = {s * std::sqrt((n_eff - 1.0) / chi_hi), s * std::sqrt((n_eff - 1.0) / chi_lo)};
  if (w == nullptr) {
    double ll = 0.0;
    for (double v : x) ll += std::log(lognormal_pdf(v, mu, sigma));
    fit.log_likelihood = ll;
  }
  fit.status = Status::kOk;
  return fit;
}

}  // namespace

double lognormal_pdf(double x, double mu, double sigma) {
  ensure_gsl_error_handler_off();
  if (!(x > 0.0)) return 0.0;
  return gsl_ran_lognormal_pdf(x, mu, sigma);
}

double lognormal_cdf(double x, double mu, double sigma) {
  ensure_gsl_error_handler_off();
  if (!(x > 0.0)) return 0.0;
  return gsl_cdf_lognormal_P(x, mu, sigma);
}

LogNormalFit fit_lognormal(const std::vector<double>& x, double confidence) {
  return fit_lognormal_impl(x, nullptr, confidence);
}

LogNormalFit fit_lognormal_weighted(const std::vector<double>& x, const std::vector<double>& w, double confidence) {
  return fit_lognormal_impl(x, &w, confidence);
}

double lognormal_truncated_log_pdf(double x, double mu, double sigma, double lo, double hi) {
  if (!(x >= lo && x <= hi) || !(x > 0.0) || !(sigma > 0.0)) return kNegInf;
  const double za = (std::log(lo) - mu) / sigma;
  const double zb = (hi == kPosInf) ? kPosInf : (std::log(hi) - mu) / sigma;
  const double z = (std::log(x) - mu) / sigma;
  return -std::log(x) - std::log(sigma) - kHalfLog2Pi - 0.5 * z * z - log_normal_mass(za, zb);
}

TruncatedLogNormalFit fit_lognormal_truncated(const std::vector<double>& x, double lo, double hi,
                                              bool constrain_median_to_range) {
  ensure_gsl_error_handler_off();
  TruncatedLogNormalFit fit;
  fit.lo = lo;
  fit.hi = hi;
  if (std::isnan(lo) || std::isnan(hi) || !(hi > lo)) return fit;
  if (!(lo > 0.0)) {
    fit.status = Status::kNonPositive;
    return fit;
  }
  LogSample s;
  s.log_lo = std::log(lo);
  s.log_hi = (hi == kPosInf) ? kPosInf : std::log(hi);
  std::vector<double> logs;
  for (double v : x) {
    if (!std::isfinite(v)) return fit;
    if (v >= lo && v <= hi) logs.push_back(std::log(v));
  }
  fit.n = static_cast<int>(logs.size());
  if (logs.size() < 2) {
    fit.status = Status::kTooFewPoints;
    return fit;
  }
  s.n = static_cast<double>(logs.size());
  for (double l : logs) s.sum_log += l;
  s.mean_log = s.sum_log / s.n;
  for (double l : logs) s.var_log += (l - s.mean_log) * (l - s.mean_log);
  s.var_log /= s.n;
  if (!(std::sqrt(s.var_log) > tol::kRelativeSpread * std::fmax(std::fabs(s.mean_log), 1.0))) {
    fit.status = Status::kDegenerate;
    return fit;
  }
  const double sigma0 = std::sqrt(s.var_log);

  NmContext ctx{&s};
  gsl_multimin_function fn{&nm_objective, 2, &ctx};
  std::unique_ptr<gsl_vector, decltype(&gsl_vector_free)> start(gsl_vector_alloc(2), &gsl_vector_free);
  std::unique_ptr<gsl_vector, decltype(&gsl_vector_free)> step(gsl_vector_alloc(2), &gsl_vector_free);
  std::unique_ptr<gsl_multimin_fminimizer, decltype(&gsl_multimin_fminimizer_free)> nm(
      gsl_multimin_fminimizer_alloc(gsl_multimin_fminimizer_nmsimplex2, 2), &gsl_multimin_fminimizer_free);
  if (!start || !step || !nm) {
    fit.status = Status::kNotConverged;
    return fit;
  }
  gsl_vector_set(start.get(), 0, s.mean_log);
  gsl_vector_set(start.get(), 1, std::log(sigma0));
  gsl_vector_set(step.get(), 0, kSimplexInitialStep * sigma0);
  gsl_vector_set(step.get(), 1, kSimplexInitialStep);
  bool converged = false;
  if (gsl_multimin_fminimizer_set(nm.get(), &fn, start.get(), step.get()) == GSL_SUCCESS) {
    for (int it = 0; it < tol::kSimplexMaxIterations; ++it) {
      fit.iterations = it + 1;
      if (gsl_multimin_fminimizer_iterate(nm.get()) != GSL_SUCCESS) break;
      if (gsl_multimin_test_size(gsl_multimin_fminimizer_size(nm.get()), tol::kSimplexSize) == GSL_SUCCESS) {
        converged = true;
        break;
      }
    }
  }
  const double mu_free = gsl_vector_get(nm->x, 0);
  const double log_sigma_free = gsl_vector_get(nm->x, 1);
  const bool inside = mu_free >= s.log_lo && mu_free <= s.log_hi;
  if (converged && (inside || !constrain_median_to_range)) {
    fit.mu = mu_free;
    fit.sigma = std::exp(log_sigma_free);
    fit.log_likelihood = -nm->fval;
    fit.status = Status::kOk;
    return fit;
  }
  if (!constrain_median_to_range || (inside && !converged)) {
    fit.status = Status::kNotConverged;
    return fit;
  }
  // Constrained optimum on a boundary of mu (see the header for why that is where it must be).
  double best_value = kPosInf;
  for (double mu_edge : {s.log_lo, s.log_hi}) {
    if (!std::isfinite(mu_edge)) continue;
    double log_sigma = 0.0;
    double value = 0.0;
    if (fit_sigma_at_fixed_mu(s, mu_edge, std::log(sigma0), &log_sigma, &value) && value < best_value) {
      best_value = value;
      fit.mu = mu_edge;
      fit.sigma = std::exp(log_sigma);
      fit.log_likelihood = -value;
    }
  }
  fit.status = std::isfinite(best_value) ? Status::kAtBoundary : Status::kNotConverged;
  return fit;
}

KsResult lognormal_ks_test(const std::vector<double>& x, double mu, double sigma) {
  if (!std::isfinite(mu) || !(sigma > 0.0)) return KsResult{};
  return ks_test(x, [mu, sigma](double v) { return lognormal_cdf(v, mu, sigma); });
}

AdResult lognormal_ad_test_estimated(const std::vector<double>& x) {
  AdResult r;
  r.n = static_cast<int>(x.size());
  std::vector<double> logs(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i])) return r;
    if (!(x[i] > 0.0)) {
      r.status = Status::kNonPositive;
      return r;
    }
    logs[i] = std::log(x[i]);
  }
  return anderson_darling_normal_estimated(logs);
}

}  // namespace crush::stats
