#include "validation/stats/data_collapse.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_min.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "solver/common/rng.h"
#include "validation/stats/descriptive.h"

namespace crush::stats {
namespace {

// Precomputed per-sample data: the weighted ECDF of ln x (KS is invariant under the monotone map ln, and the
// rescaling becomes a shift by -gamma ln h) and the log-quantiles on the grid.
struct Prepared {
  std::vector<WeightedEcdf> log_ecdf;
  std::vector<std::vector<double>> log_quantiles;  // [sample][level]
  std::vector<double> log_h;
};

struct Objective {
  const Prepared* data;
  CollapseMeasure measure;
};

double weighted_ks_shifted(const WeightedEcdf& a, double shift_a, const WeightedEcdf& b, double shift_b) {
  std::size_t i = 0;
  std::size_t j = 0;
  double fa = 0.0;
  double fb = 0.0;
  double d = 0.0;
  while (i < a.x.size() || j < b.x.size()) {
    const double va = (i < a.x.size()) ? a.x[i] + shift_a : std::numeric_limits<double>::infinity();
    const double vb = (j < b.x.size()) ? b.x[j] + shift_b : std::numeric_limits<double>::infinity();
    const double v = std::fmin(va, vb);
    while (i < a.x.size() && a.x[i] + shift_a <= v) fa = a.cdf[i++];
    while (j < b.x.size() && b.x[j] + shift_b <= v) fb = b.cdf[j++];
    d = std::fmax(d, std::fabs(fa - fb));
  }
  return d;
}

double spread(double gamma, void* params) {
  const auto* obj = static_cast<const Objective*>(params);
  const Prepared& p = *obj->data;
  const std::size_t k_count = p.log_h.size();
  if (obj->measure == CollapseMeasure::kMeanPairwiseKs) {
    double sum = 0.0;
    int pairs = 0;
    for (std::size_t k = 0; k < k_count; ++k) {
      for (std::size_t l = k + 1; l < k_count; ++l) {
        sum += weighted_ks_shifted(p.log_ecdf[k], -gamma * p.log_h[k], p.log_ecdf[l], -gamma * p.log_h[l]);
        ++pairs;
      }
    }
    return sum / pairs;
  }
  const std::size_t levels = p.log_quantiles.front().size();
  double total = 0.0;
  for (std::size_t q = 0; q < levels; ++q) {
    double mean = 0.0;
    for (std::size_t k = 0; k < k_count; ++k) mean += p.log_quantiles[k][q] - gamma * p.log_h[k];
    mean /= static_cast<double>(k_count);
    double var = 0.0;
    for (std::size_t k = 0; k < k_count; ++k) {
      const double d = p.log_quantiles[k][q] - gamma * p.log_h[k] - mean;
      var += d * d;
    }
    total += var / static_cast<double>(k_count);
  }
  return total / static_cast<double>(levels);
}

// logs[k] = ln x of sample k (computed once; the bootstrap resamples these).
Prepared prepare(const std::vector<std::vector<double>>& logs, const std::vector<CollapseSample>& samples,
                 const std::vector<std::vector<double>>& weights, const std::vector<double>& levels) {
  Prepared p;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    p.log_ecdf.push_back(weighted_ecdf(logs[k], weights[k]));
    std::vector<double> lq;
    for (double level : levels) lq.push_back(p.log_ecdf.back().quantile(level));
    p.log_quantiles.push_back(lq);
    p.log_h.push_back(std::log(samples[k].h));
  }
  return p;
}

double closed_form_gamma(const Prepared& p) {
  const std::size_t k_count = p.log_h.size();
  double h_mean = 0.0;
  for (double b : p.log_h) h_mean += b;
  h_mean /= static_cast<double>(k_count);
  double num = 0.0;
  double den = 0.0;
  for (std::size_t q = 0; q < p.log_quantiles.front().size(); ++q) {
    double a_mean = 0.0;
    for (std::size_t k = 0; k < k_count; ++k) a_mean += p.log_quantiles[k][q];
    a_mean /= static_cast<double>(k_count);
    for (std::size_t k = 0; k < k_count; ++k) {
      num += (p.log_quantiles[k][q] - a_mean) * (p.log_h[k] - h_mean);
      den += (p.log_h[k] - h_mean) * (p.log_h[k] - h_mean);
    }
  }
  return num / den;
}

// Scan then Brent. Returns kOk, kAtBoundary or kNotConverged.
Status minimise(const Prepared& p, const CollapseOptions& o, double* gamma, double* value, int* iterations) {
  Objective obj{&p, o.measure};
  const double step = (o.gamma_hi - o.gamma_lo) / (o.scan_points - 1);
  int best = 0;
  double best_value = std::numeric_limits<double>::infinity();
  for (int i = 0; i < o.scan_points; ++i) {
    const double f = spread(o.gamma_lo + step * i, &obj);
    if (f < best_value) {
      best_value = f;
      best = i;
    }
  }
  *gamma = o.gamma_lo + step * best;
  *value = best_value;
  *iterations = 0;
  if (best == 0 || best == o.scan_points - 1) return Status::kAtBoundary;
  gsl_function fn{&spread, &obj};
  std::unique_ptr<gsl_min_fminimizer, decltype(&gsl_min_fminimizer_free)> minimizer(
      gsl_min_fminimizer_alloc(gsl_min_fminimizer_brent), &gsl_min_fminimizer_free);
  if (!minimizer) return Status::kNotConverged;
  if (gsl_min_fminimizer_set_with_values(minimizer.get(), &fn, *gamma, best_value, *gamma - step,
                                         spread(*gamma - step, &obj), *gamma + step,
                                         spread(*gamma + step, &obj)) != GSL_SUCCESS) {
    // The scan minimum is not strictly below both neighbours (a flat, piecewise-constant measure): the scan
    // value is the answer to the resolution of the data.
    return Status::kOk;
  }
  for (int it = 0; it < tol::kMinimizerMaxIterations; ++it) {
    *iterations = it + 1;
    if (gsl_min_fminimizer_iterate(minimizer.get()) != GSL_SUCCESS) return Status::kNotConverged;
    const double lo = gsl_min_fminimizer_x_lower(minimizer.get());
    const double hi = gsl_min_fminimizer_x_upper(minimizer.get());
    if (gsl_min_test_interval(lo, hi, tol::kMinimizerAbs, tol::kMinimizerRel) == GSL_SUCCESS) {
      *gamma = gsl_min_fminimizer_x_minimum(minimizer.get());
      *value = gsl_min_fminimizer_f_minimum(minimizer.get());
      return Status::kOk;
    }
  }
  return Status::kNotConverged;
}

}  // namespace

CollapseResult fit_collapse_exponent(const std::vector<CollapseSample>& samples, const CollapseOptions& options) {
  ensure_gsl_error_handler_off();
  CollapseResult r;
  CollapseOptions o = options;
  if (o.quantile_levels.empty()) {
    for (int i = 10; i <= 90; i += 5) o.quantile_levels.push_back(0.01 * i);
  }
  if (!(o.gamma_hi > o.gamma_lo) || o.scan_points < 3 || o.bootstrap_replicates < 0 ||
      !(o.confidence > 0.0 && o.confidence < 1.0)) {
    return r;
  }
  for (double level : o.quantile_levels) {
    if (!(level >= 0.0 && level <= 1.0)) return r;
  }
  if (samples.size() < 2) {
    r.status = Status::kTooFewPoints;
    return r;
  }
  for (const CollapseSample& s : samples) {
    if (!s.w.empty() && s.w.size() != s.x.size()) return r;
    if (!std::isfinite(s.h)) return r;
    for (double v : s.x) {
      if (!std::isfinite(v)) return r;
    }
    for (double v : s.w) {
      if (!std::isfinite(v) || v < 0.0) return r;
    }
  }
  for (const CollapseSample& s : samples) {
    if (!(s.h > 0.0) || std::any_of(s.x.begin(), s.x.end(), [](double v) { return !(v > 0.0); })) {
      r.status = Status::kNonPositive;
      return r;
    }
    if (s.x.size() < 2) {
      r.status = Status::kTooFewPoints;
      return r;
    }
  }
  const bool distinct_h = std::any_of(samples.begin(), samples.end(),
                                      [&](const CollapseSample& s) { return s.h != samples.front().h; });
  if (!distinct_h) {
    r.status = Status::kDegenerate;
    return r;
  }
  std::vector<std::vector<double>> logs(samples.size());
  std::vector<std::vector<double>> weights(samples.size());
  for (std::size_t k = 0; k < samples.size(); ++k) {
    for (double v : samples[k].x) logs[k].push_back(std::log(v));
    weights[k] = samples[k].w;
  }
  const Prepared p = prepare(logs, samples, weights, o.quantile_levels);
  for (const WeightedEcdf& e : p.log_ecdf) {
    if (e.status != Status::kOk) {
      r.status = e.status;
      return r;
    }
  }
  r.status = minimise(p, o, &r.gamma, &r.spread, &r.iterations);
  if (o.measure == CollapseMeasure::kLogQuantileVariance) r.gamma_closed_form = closed_form_gamma(p);
  if (r.status != Status::kOk || o.bootstrap_replicates == 0) return r;

  // Bootstrap: each sample resampled ((ln x, w) pairs) with replacement, everything refitted.
  Rng rng(o.bootstrap_seed);
  std::vector<double> gammas;
  std::vector<std::vector<double>> boot_logs(samples.size());
  std::vector<std::vector<double>> boot_weights(samples.size());
  for (int b = 0; b < o.bootstrap_replicates; ++b) {
    for (std::size_t k = 0; k < samples.size(); ++k) {
      const std::size_t n = logs[k].size();
      boot_logs[k].resize(n);
      boot_weights[k].resize(weights[k].size());
      for (std::size_t i = 0; i < n; ++i) {
        const std::size_t pick = static_cast<std::size_t>(rng.below(n));
        boot_logs[k][i] = logs[k][pick];
        if (!weights[k].empty()) boot_weights[k][i] = weights[k][pick];
      }
    }
    const Prepared pb = prepare(boot_logs, samples, boot_weights, o.quantile_levels);
    if (std::any_of(pb.log_ecdf.begin(), pb.log_ecdf.end(),
                    [](const WeightedEcdf& e) { return e.status != Status::kOk; })) {
      continue;  // e.g. a resample that drew only zero weights
    }
    double g = 0.0;
    double v = 0.0;
    int it = 0;
    if (minimise(pb, o, &g, &v, &it) == Status::kOk) gammas.push_back(g);
  }
  r.bootstrap_used = static_cast<int>(gammas.size());
  if (gammas.size() >= 2) {
    const MeanStd ms = mean_std(gammas);
    r.se_gamma = ms.std_dev;
    const double tail = 0.5 * (1.0 - o.confidence);
    r.ci_gamma = {quantile(gammas, tail).value, quantile(gammas, 1.0 - tail).value};
  }
  return r;
}

}  // namespace crush::stats
