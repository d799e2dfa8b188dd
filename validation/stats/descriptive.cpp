#include "validation/stats/descriptive.h"

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_statistics_double.h>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace crush::stats {

MeanStd mean_std(const std::vector<double>& x, double confidence) {
  ensure_gsl_error_handler_off();
  MeanStd r;
  r.confidence = confidence;
  r.n = static_cast<int>(x.size());
  if (!(confidence > 0.0 && confidence < 1.0)) return r;
  for (double v : x) {
    if (!std::isfinite(v)) return r;
  }
  if (x.size() < 2) {
    r.status = Status::kTooFewPoints;
    return r;
  }
  const double n = static_cast<double>(x.size());
  r.mean = gsl_stats_mean(x.data(), 1, x.size());
  r.std_dev = gsl_stats_sd_m(x.data(), 1, x.size(), r.mean);
  r.se_mean = r.std_dev / std::sqrt(n);
  const double t = student_t_two_sided_quantile(confidence, n - 1.0);
  r.ci_mean = {r.mean - t * r.se_mean, r.mean + t * r.se_mean};
  const double alpha = 1.0 - confidence;
  const double chi_hi = gsl_cdf_chisq_Pinv(1.0 - 0.5 * alpha, n - 1.0);
  const double chi_lo = gsl_cdf_chisq_Pinv(0.5 * alpha, n - 1.0);
  r.ci_std_dev = {r.std_dev * std::sqrt((n - 1.0) / chi_hi), r.std_dev * std::sqrt((n - 1.0) / chi_lo)};
  r.status = Status::kOk;
  return r;
}

QuantileResult quantile(const std::vector<double>& x, double p) {
  QuantileResult r;
  if (!(p >= 0.0 && p <= 1.0)) return r;
  for (double v : x) {
    if (!std::isfinite(v)) return r;
  }
  if (x.empty()) {
    r.status = Status::kTooFewPoints;
    return r;
  }
  std::vector<double> s = x;
  std::sort(s.begin(), s.end());
  r.value = gsl_stats_quantile_from_sorted_data(s.data(), 1, s.size(), p);
  r.status = Status::kOk;
  return r;
}

double effective_sample_size(const std::vector<double>& w) {
  double s1 = 0.0;
  double s2 = 0.0;
  for (double v : w) {
    s1 += v;
    s2 += v * v;
  }
  return (s2 > 0.0) ? s1 * s1 / s2 : 0.0;
}

double WeightedEcdf::evaluate(double v) const {
  if (x.empty()) return kNaN;
  const auto it = std::upper_bound(x.begin(), x.end(), v);
  if (it == x.begin()) return 0.0;
  return cdf[static_cast<std::size_t>(it - x.begin()) - 1];
}

double WeightedEcdf::quantile(double p) const {
  if (x.empty() || !(p >= 0.0 && p <= 1.0)) return kNaN;
  const std::size_t n = x.size();
  auto position = [&](std::size_t i) { return cdf[i] - 0.5 * weight[i]; };
  if (p <= position(0)) return x.front();
  if (p >= position(n - 1)) return x.back();
  // Binary search for the first plotting position >= p (positions are non-decreasing).
  std::size_t lo = 0;
  std::size_t hi = n - 1;
  while (hi - lo > 1) {
    const std::size_t mid = lo + (hi - lo) / 2;
    if (position(mid) < p) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  const double p_lo = position(lo);
  const double p_hi = position(hi);
  if (p_hi <= p_lo) return x[hi];
  const double t = (p - p_lo) / (p_hi - p_lo);
  return x[lo] + t * (x[hi] - x[lo]);
}

WeightedEcdf weighted_ecdf(const std::vector<double>& x, const std::vector<double>& w) {
  WeightedEcdf e;
  if (!w.empty() && w.size() != x.size()) return e;
  if (x.empty()) {
    e.status = Status::kTooFewPoints;
    return e;
  }
  double total = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double wi = w.empty() ? 1.0 : w[i];
    if (!std::isfinite(x[i]) || !std::isfinite(wi) || wi < 0.0) return e;
    total += wi;
  }
  if (!(total > 0.0)) {
    e.status = Status::kDegenerate;
    return e;
  }
  std::vector<std::size_t> order(x.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return x[a] < x[b]; });
  e.x.resize(x.size());
  e.weight.resize(x.size());
  e.cdf.resize(x.size());
  double running = 0.0;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const std::size_t i = order[k];
    e.x[k] = x[i];
    e.weight[k] = (w.empty() ? 1.0 : w[i]) / total;
    running += e.weight[k];
    e.cdf[k] = running;
  }
  e.cdf.back() = 1.0;  // exact despite rounding in the running sum
  e.effective_n = effective_sample_size(e.weight);
  e.status = Status::kOk;
  return e;
}

WeightedEcdf cumulative_volume_fraction(const std::vector<double>& d, const std::vector<double>& volumes,
                                        double d_max) {
  WeightedEcdf e;
  if (!volumes.empty() && volumes.size() != d.size()) return e;
  if (d.empty()) {
    e.status = Status::kTooFewPoints;
    return e;
  }
  double largest = 0.0;
  for (double v : d) {
    if (!std::isfinite(v)) return e;
    if (!(v > 0.0)) {
      e.status = Status::kNonPositive;
      return e;
    }
    largest = std::fmax(largest, v);
  }
  if (!std::isfinite(d_max)) return e;
  const double scale = (d_max > 0.0) ? d_max : largest;
  std::vector<double> xn(d.size());
  std::vector<double> w(d.size());
  for (std::size_t i = 0; i < d.size(); ++i) {
    xn[i] = d[i] / scale;
    w[i] = volumes.empty() ? d[i] * d[i] * d[i] : volumes[i];
  }
  return weighted_ecdf(xn, w);
}

}  // namespace crush::stats
