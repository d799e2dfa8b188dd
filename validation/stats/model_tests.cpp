#include "validation/stats/model_tests.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "validation/stats/goodness_of_fit.h"
#include "validation/stats/lognormal.h"

namespace crush::stats {

LillieforsResult lilliefors_lognormal_weighted(const std::vector<double>& x, const std::vector<double>& w,
                                               int replicates, std::uint64_t seed) {
  ensure_gsl_error_handler_off();
  LillieforsResult r;
  r.n = static_cast<int>(x.size());
  if (x.size() != w.size() || replicates < 1) return r;
  const LogNormalFit fit = fit_lognormal_weighted(x, w);
  if (fit.status != Status::kOk) {
    r.status = fit.status;
    return r;
  }
  r.mu = fit.mu;
  r.sigma = fit.sigma;
  const KsResult ks = ks_test_weighted(x, w, [&](double v) { return lognormal_cdf(v, fit.mu, fit.sigma); });
  if (ks.status != Status::kOk) {
    r.status = ks.status;
    return r;
  }
  r.statistic = ks.statistic;
  std::vector<std::size_t> idx(x.size());
  std::iota(idx.begin(), idx.end(), std::size_t{0});
  std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return x[a] < x[b]; });
  std::vector<double> w_sorted(x.size());
  for (std::size_t i = 0; i < idx.size(); ++i) w_sorted[i] = w[idx[i]];
  gsl_rng* rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, static_cast<unsigned long>(seed));
  std::vector<double> xb(x.size());
  int exceed = 0, done = 0;
  for (int b = 0; b < replicates; ++b) {
    for (double& v : xb) v = gsl_ran_lognormal(rng, fit.mu, fit.sigma);
    std::sort(xb.begin(), xb.end());
    const LogNormalFit fb = fit_lognormal_weighted(xb, w_sorted);
    if (fb.status != Status::kOk) continue;
    const KsResult kb = ks_test_weighted(xb, w_sorted, [&](double v) { return lognormal_cdf(v, fb.mu, fb.sigma); });
    if (kb.status != Status::kOk) continue;
    ++done;
    exceed += kb.statistic >= r.statistic;
  }
  gsl_rng_free(rng);
  r.replicates = done;
  if (done == 0) {
    r.status = Status::kDegenerate;
    return r;
  }
  r.p_value = (1.0 + exceed) / (1.0 + done);
  r.status = Status::kOk;
  return r;
}

namespace {
// For a fixed rate c the least-squares amplitude is sum y e / sum e^2 (e = exp(c x)); returns the RSS.
double exp_rss(const std::vector<double>& x, const std::vector<double>& y, double c, double* amplitude) {
  double se2 = 0.0, sye = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double e = std::exp(c * x[i]);
    se2 += e * e;
    sye += y[i] * e;
  }
  const double a = se2 > 0.0 ? sye / se2 : 0.0;
  double rss = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double d = y[i] - a * std::exp(c * x[i]);
    rss += d * d;
  }
  if (amplitude) *amplitude = a;
  return rss;
}
}  // namespace

ExpLinComparison compare_exponential_linear(const std::vector<double>& x, const std::vector<double>& y,
                                            double max_rate) {
  ExpLinComparison r;
  r.n = static_cast<int>(x.size());
  if (x.size() != y.size() || !(max_rate > 0.0)) return r;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) return r;
  if (x.size() < 3) {
    r.status = Status::kTooFewPoints;
    return r;
  }
  const double n = static_cast<double>(x.size());
  double mx = 0.0, my = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    mx += x[i] / n;
    my += y[i] / n;
  }
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
  }
  if (!(sxx > 0.0)) {
    r.status = Status::kDegenerate;
    return r;
  }
  r.slope = sxy / sxx;
  r.intercept = my - r.slope * mx;
  r.rss_linear = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double d = y[i] - r.intercept - r.slope * x[i];
    r.rss_linear += d * d;
  }
  // Scale the rate by the x range so the search grid resolves it: 4001 points over [-max_rate, max_rate].
  const int grid = 4000;
  double best_c = 0.0, best = HUGE_VAL;
  for (int k = 0; k <= grid; ++k) {
    const double c = -max_rate + 2.0 * max_rate * k / grid;
    const double v = exp_rss(x, y, c, nullptr);
    if (v < best) {
      best = v;
      best_c = c;
    }
  }
  const double step = 2.0 * max_rate / grid;
  double a = std::max(-max_rate, best_c - step), b = std::min(max_rate, best_c + step);
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double c1 = b - g * (b - a), c2 = a + g * (b - a);
  double f1 = exp_rss(x, y, c1, nullptr), f2 = exp_rss(x, y, c2, nullptr);
  for (int it = 0; it < 200 && b - a > 1e-12 * std::max(1.0, std::fabs(best_c)); ++it) {
    if (f1 < f2) {
      b = c2;
      c2 = c1;
      f2 = f1;
      c1 = b - g * (b - a);
      f1 = exp_rss(x, y, c1, nullptr);
    } else {
      a = c1;
      c1 = c2;
      f1 = f2;
      c2 = a + g * (b - a);
      f2 = exp_rss(x, y, c2, nullptr);
    }
  }
  r.rate = 0.5 * (a + b);
  r.rss_exponential = exp_rss(x, y, r.rate, &r.amplitude);
  if (best < r.rss_exponential) r.rss_exponential = exp_rss(x, y, best_c, &r.amplitude), r.rate = best_c;
  if (!(r.rss_exponential > 0.0) || !(r.rss_linear > 0.0)) {
    r.delta_aic = r.rss_exponential > 0.0 ? -HUGE_VAL : (r.rss_linear > 0.0 ? HUGE_VAL : 0.0);
    r.status = Status::kDegenerate;
    return r;
  }
  r.delta_aic = n * std::log(r.rss_linear / r.rss_exponential);
  r.status = Status::kOk;
  return r;
}

}  // namespace crush::stats
