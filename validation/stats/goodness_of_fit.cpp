#include "validation/stats/goodness_of_fit.h"

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_math.h>
#include <gsl/gsl_statistics_double.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "solver/common/constants.h"
#include "validation/stats/descriptive.h"
#include "validation/stats/stats_tolerances.h"

namespace crush::stats {
namespace {

// Below this lambda the theta-function form of the Kolmogorov distribution converges faster than the
// alternating series (both agree to 1e-16 there). Unit: dimensionless.
constexpr double kKolmogorovSwitch = 1.18;

// Stephens' (1970) small-sample correction of the KS statistic: lambda = (sqrt(n) + 0.12 + 0.11/sqrt(n)) D.
double ks_p_value(double effective_n, double d) {
  const double sn = std::sqrt(effective_n);
  return kolmogorov_survival((sn + 0.12 + 0.11 / sn) * d);
}

bool finite_all(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double e) { return std::isfinite(e); });
}

// Marsaglia & Marsaglia (2004), adinf(z): asymptotic CDF of A^2.
double ad_inf(double z) {
  if (z <= 0.0) return 0.0;
  if (z < 2.0) {
    return std::exp(-1.2337141 / z) / std::sqrt(z) *
           (2.00012 + (.247105 - (.0649821 - (.0347962 - (.011672 - .00168691 * z) * z) * z) * z) * z);
  }
  return std::exp(-std::exp(1.0776 - (2.30695 - (.43424 - (.082433 - (.008056 - .0003146 * z) * z) * z) * z) * z));
}

// Marsaglia & Marsaglia (2004), errfix(n, x): finite-n correction of x = adinf(z).
double ad_errfix(int n, double x) {
  const double nd = static_cast<double>(n);
  if (x > 0.8) {
    return (-130.2137 + (745.2337 - (1705.091 - (1950.646 - (1116.360 - 255.7844 * x) * x) * x) * x) * x) / nd;
  }
  const double c = .01265 + .1757 / nd;
  if (x < c) {
    double t = x / c;
    t = std::sqrt(t) * (1.0 - t) * (49.0 * t - 102.0);
    return t * (.0037 / (nd * nd) + .00078 / nd + .00006) / nd;
  }
  double t = (x - c) / (.8 - c);
  t = -.00022633 + (6.54034 - (14.6538 - (14.458 - (8.259 - 1.91864 * t) * t) * t) * t) * t;
  return t * (.04213 + .01365 / nd) / nd;
}

// A^2 of sorted values u_i = F(x_(i)) (already in [0, 1]).
double ad_statistic_from_sorted_cdf(const std::vector<double>& u) {
  const std::size_t n = u.size();
  const double nd = static_cast<double>(n);
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double lo = std::fmax(u[i], tol::kCdfClamp);
    const double hi = std::fmax(1.0 - u[n - 1 - i], tol::kCdfClamp);
    sum += static_cast<double>(2 * i + 1) * (std::log(lo) + std::log(hi));
  }
  return -nd - sum / nd;
}

}  // namespace

double kolmogorov_survival(double lambda) {
  if (!(lambda > 0.0)) return 1.0;
  if (lambda < kKolmogorovSwitch) {
    // P(K <= lambda) = sqrt(2 pi)/lambda sum_{j>=1} exp(-(2j-1)^2 pi^2 / (8 lambda^2)).
    const double k = -kPi * kPi / (8.0 * lambda * lambda);
    double sum = 0.0;
    for (int j = 1; j <= tol::kKolmogorovMaxTerms; ++j) {
      const double odd = static_cast<double>(2 * j - 1);
      const double term = std::exp(k * odd * odd);
      sum += term;
      if (term < tol::kKolmogorovSeriesTerm * sum) break;
    }
    return 1.0 - std::sqrt(2.0 * kPi) / lambda * sum;
  }
  double sum = 0.0;
  double sign = 1.0;
  for (int j = 1; j <= tol::kKolmogorovMaxTerms; ++j) {
    const double jd = static_cast<double>(j);
    const double term = std::exp(-2.0 * jd * jd * lambda * lambda);
    sum += sign * term;
    sign = -sign;
    if (term < tol::kKolmogorovSeriesTerm) break;
  }
  return std::clamp(2.0 * sum, 0.0, 1.0);
}

KsResult ks_test_weighted(const std::vector<double>& x, const std::vector<double>& w, const Cdf& cdf) {
  KsResult r;
  r.n = static_cast<int>(x.size());
  if (!cdf) return r;
  const WeightedEcdf e = weighted_ecdf(x, w);
  if (e.status != Status::kOk) {
    r.status = e.status;
    return r;
  }
  double d_plus = 0.0;
  double d_minus = 0.0;
  const std::size_t n = e.x.size();
  std::size_t i = 0;
  double below = 0.0;  // ECDF just below the current value
  while (i < n) {
    // Treat ties as one jump so that F_n is evaluated as the step function it is.
    std::size_t j = i;
    while (j + 1 < n && e.x[j + 1] == e.x[i]) ++j;
    const double f = cdf(e.x[i]);
    if (!std::isfinite(f)) {
      r.status = Status::kInvalidInput;
      return r;
    }
    d_plus = std::fmax(d_plus, e.cdf[j] - f);
    d_minus = std::fmax(d_minus, f - below);
    below = e.cdf[j];
    i = j + 1;
  }
  r.d_plus = d_plus;
  r.d_minus = d_minus;
  r.statistic = std::fmax(d_plus, d_minus);
  r.effective_n = e.effective_n;
  r.p_value = ks_p_value(e.effective_n, r.statistic);
  r.status = Status::kOk;
  return r;
}

KsResult ks_test(const std::vector<double>& x, const Cdf& cdf) { return ks_test_weighted(x, {}, cdf); }

KsResult ks_two_sample(const std::vector<double>& x1, const std::vector<double>& w1, const std::vector<double>& x2,
                       const std::vector<double>& w2) {
  KsResult r;
  r.n = static_cast<int>(x1.size() + x2.size());
  const WeightedEcdf a = weighted_ecdf(x1, w1);
  const WeightedEcdf b = weighted_ecdf(x2, w2);
  if (a.status != Status::kOk) {
    r.status = a.status;
    return r;
  }
  if (b.status != Status::kOk) {
    r.status = b.status;
    return r;
  }
  // Merge walk: after consuming every point <= v from both samples, compare the two ECDFs.
  std::size_t i = 0;
  std::size_t j = 0;
  double fa = 0.0;
  double fb = 0.0;
  double d_plus = 0.0;
  double d_minus = 0.0;
  while (i < a.x.size() || j < b.x.size()) {
    const double v = (j >= b.x.size() || (i < a.x.size() && a.x[i] <= b.x[j])) ? a.x[i] : b.x[j];
    while (i < a.x.size() && a.x[i] <= v) fa = a.cdf[i++];
    while (j < b.x.size() && b.x[j] <= v) fb = b.cdf[j++];
    d_plus = std::fmax(d_plus, fa - fb);
    d_minus = std::fmax(d_minus, fb - fa);
  }
  r.d_plus = d_plus;
  r.d_minus = d_minus;
  r.statistic = std::fmax(d_plus, d_minus);
  r.effective_n = a.effective_n * b.effective_n / (a.effective_n + b.effective_n);
  r.p_value = ks_p_value(r.effective_n, r.statistic);
  r.status = Status::kOk;
  return r;
}

double anderson_darling_cdf(int n, double z) {
  if (n < 1) return kNaN;
  if (!(z > 0.0)) return 0.0;
  const double x = ad_inf(z);
  return std::clamp(x + ad_errfix(n, x), 0.0, 1.0);
}

AdResult anderson_darling_test(const std::vector<double>& x, const Cdf& cdf) {
  AdResult r;
  r.n = static_cast<int>(x.size());
  if (!cdf || !finite_all(x)) return r;
  if (x.empty()) {
    r.status = Status::kTooFewPoints;
    return r;
  }
  std::vector<double> u(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    u[i] = cdf(x[i]);
    if (!std::isfinite(u[i]) || u[i] < 0.0 || u[i] > 1.0) return r;
  }
  std::sort(u.begin(), u.end());
  r.statistic = ad_statistic_from_sorted_cdf(u);
  r.p_value = 1.0 - anderson_darling_cdf(r.n, r.statistic);
  r.status = Status::kOk;
  return r;
}

AdResult anderson_darling_normal_estimated(const std::vector<double>& x) {
  ensure_gsl_error_handler_off();
  // D'Agostino & Stephens case 3 needs n >= 8 for the p-value formula to be calibrated.
  constexpr std::size_t kMinPoints = 8;
  AdResult r;
  r.n = static_cast<int>(x.size());
  if (!finite_all(x)) return r;
  if (x.size() < kMinPoints) {
    r.status = Status::kTooFewPoints;
    return r;
  }
  const double mean = gsl_stats_mean(x.data(), 1, x.size());
  const double sd = gsl_stats_sd_m(x.data(), 1, x.size(), mean);
  const double scale = std::fmax(std::fabs(mean), 1.0);
  if (!(sd > tol::kRelativeSpread * scale)) {
    r.status = Status::kDegenerate;
    return r;
  }
  std::vector<double> u(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) u[i] = gsl_cdf_ugaussian_P((x[i] - mean) / sd);
  std::sort(u.begin(), u.end());
  const double nd = static_cast<double>(x.size());
  r.statistic = ad_statistic_from_sorted_cdf(u);
  const double a = r.statistic * (1.0 + 0.75 / nd + 2.25 / (nd * nd));
  r.modified_statistic = a;
  double p;
  if (a >= 0.6) {
    p = std::exp(1.2937 - 5.709 * a + 0.0186 * a * a);
  } else if (a >= 0.34) {
    p = std::exp(0.9177 - 4.279 * a - 1.38 * a * a);
  } else if (a >= 0.2) {
    p = 1.0 - std::exp(-8.318 + 42.796 * a - 59.938 * a * a);
  } else {
    p = 1.0 - std::exp(-13.436 + 101.14 * a - 223.73 * a * a);
  }
  r.p_value = std::clamp(p, 0.0, 1.0);
  r.status = Status::kOk;
  return r;
}

}  // namespace crush::stats
