// Least-squares straight lines and the fits that reduce to one: power laws in log-log (Fig. 3, Fig. 11(b)
// slopes) and exponentials in semi-log (<z>(d/d_max), Fig. 12; fracture area A(u_z), Fig. 5 inset).
#pragma once

#include <vector>

#include "validation/stats/stats_tolerances.h"
#include "validation/stats/status.h"

namespace crush::stats {

// y = intercept + slope * x.
struct LineFit {
  Status status = Status::kInvalidInput;
  int n = 0;                 // points used
  int dof = 0;               // n - 2
  double intercept = kNaN;
  double slope = kNaN;
  double se_intercept = kNaN;
  double se_slope = kNaN;
  double cov_intercept_slope = kNaN;
  Interval ci_intercept;     // central interval of probability `confidence`
  Interval ci_slope;
  double r_squared = kNaN;   // 1 - SS_res / SS_tot; 1 when the data lie exactly on a horizontal line
  double residual_std = kNaN;  // sqrt(SS_res / dof) (weighted: sqrt(chi^2 / dof))
  double confidence = kNaN;
};

// How weights enter a weighted fit.
enum class WeightKind {
  kRelative,         // weights are relative (only their ratios matter); errors scale with the residual scatter
  kInverseVariance,  // w_i = 1 / sigma_i^2 with known sigma_i: covariance from the weights alone, normal quantile
};

// Ordinary least squares. Needs n >= 3 points (2 points leave no degree of freedom for the errors) with
// distinct x; CIs from Student t with n - 2 degrees of freedom (gsl_cdf_tdist_Pinv).
LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y,
                 double confidence = tol::kDefaultConfidence);

// Weighted least squares, minimising sum w_i (y_i - a - b x_i)^2; w_i >= 0, zero weights drop a point.
LineFit fit_line_weighted(const std::vector<double>& x, const std::vector<double>& y,
                          const std::vector<double>& w, WeightKind kind = WeightKind::kRelative,
                          double confidence = tol::kDefaultConfidence);

// y = prefactor * x^exponent, fitted as ln y = ln(prefactor) + exponent * ln x. Needs x > 0 and y > 0
// (else kNonPositive). The prefactor's CI is exp() of the intercept's CI (so it is asymmetric).
struct PowerFit {
  Status status = Status::kInvalidInput;
  double exponent = kNaN;
  double se_exponent = kNaN;
  Interval ci_exponent;
  double prefactor = kNaN;
  Interval ci_prefactor;
  double r_squared = kNaN;  // of the log-log line
  LineFit line;             // the underlying fit of ln y on ln x
};
PowerFit fit_power_law_loglog(const std::vector<double>& x, const std::vector<double>& y,
                              double confidence = tol::kDefaultConfidence);

// y = amplitude * exp(rate * x), fitted as ln y = ln(amplitude) + rate * x (least squares on ln y, so each
// point has equal relative weight). Needs y > 0 (else kNonPositive). The amplitude's CI is exp() of the
// intercept's CI.
struct ExponentialFit {
  Status status = Status::kInvalidInput;
  double rate = kNaN;       // c in <z> ~ exp(c d/d_max)
  double se_rate = kNaN;
  Interval ci_rate;
  double amplitude = kNaN;
  Interval ci_amplitude;
  double r_squared = kNaN;  // of the semi-log line
  LineFit line;             // the underlying fit of ln y on x
};
ExponentialFit fit_exponential(const std::vector<double>& x, const std::vector<double>& y,
                               double confidence = tol::kDefaultConfidence);

}  // namespace crush::stats
