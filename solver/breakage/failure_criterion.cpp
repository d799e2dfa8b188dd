#include "solver/breakage/failure_criterion.h"

#include <algorithm>
#include <cmath>

#include "solver/breakage/breakage_tolerances.h"

namespace crush {

const char* to_string(FailureMode m) {
  switch (m) {
    case FailureMode::kNone: return "none";
    case FailureMode::kCompression: return "compression";
    case FailureMode::kTension: return "tension";
    case FailureMode::kShear: return "shear";
  }
  return "unknown";
}

namespace {

bool positive_finite(double x) { return std::isfinite(x) && x > 0.0; }

BreakageStatus validate_weibull(double sigma0, double d, double d0, double m) {
  if (!positive_finite(sigma0)) return BreakageStatus::kInvalidStrength;
  if (!positive_finite(d)) return BreakageStatus::kInvalidDiameter;
  if (!positive_finite(d0)) return BreakageStatus::kInvalidReferenceDiameter;
  if (!positive_finite(m)) return BreakageStatus::kInvalidModulus;
  return BreakageStatus::kOk;
}

bool valid_probability(double pf) { return std::isfinite(pf) && pf > 0.0 && pf < 1.0; }

}  // namespace

BreakageStatus validate(const StrengthParams& p, bool check_pf) {
  if (!positive_finite(p.sigma_C) || !positive_finite(p.sigma_T) || !positive_finite(p.sigma_S))
    return BreakageStatus::kInvalidStrength;
  if (!positive_finite(p.d0)) return BreakageStatus::kInvalidReferenceDiameter;
  if (!positive_finite(p.weibull_m)) return BreakageStatus::kInvalidModulus;
  if (check_pf && !valid_probability(p.pf)) return BreakageStatus::kInvalidProbability;
  return BreakageStatus::kOk;
}

WeibullValue critical_stress(double sigma0, double d, double d0, double m, double pf) {
  WeibullValue out;
  out.status = validate_weibull(sigma0, d, d0, m);
  if (out.status == BreakageStatus::kOk && !valid_probability(pf)) out.status = BreakageStatus::kInvalidProbability;
  if (out.status != BreakageStatus::kOk) return out;
  // Eq. (4). -log1p(-P_f) = -ln(1 - P_f) without losing digits for small P_f.
  const double size_factor = std::pow(d0 / d, 3.0);
  out.value = sigma0 * std::pow(-size_factor * std::log1p(-pf), 1.0 / m);
  return out;
}

WeibullValue failure_probability(double sigma, double sigma0, double d, double d0, double m) {
  WeibullValue out;
  out.status = validate_weibull(sigma0, d, d0, m);
  if (out.status == BreakageStatus::kOk && !(std::isfinite(sigma) && sigma >= 0.0))
    out.status = BreakageStatus::kInvalidStrength;
  if (out.status != BreakageStatus::kOk) return out;
  // Eq. (3). -expm1(-x) = 1 - exp(-x) without cancellation for small x.
  out.value = -std::expm1(-std::pow(d / d0, 3.0) * std::pow(sigma / sigma0, m));
  return out;
}

FailureResult evaluate_failure(const Vec3& s, double diameter, const StrengthParams& p) {
  FailureResult r;
  r.status = validate(p, true);
  if (r.status != BreakageStatus::kOk) return r;
  if (!s.allFinite()) {
    r.status = BreakageStatus::kNonFiniteInput;
    return r;
  }
  const double slack = tol::kPrincipalOrderSlackRel * s.cwiseAbs().maxCoeff();
  if (s[0] + slack < s[1] || s[1] + slack < s[2]) {
    r.status = BreakageStatus::kUnsortedPrincipalStresses;
    return r;
  }
  const double sigma1 = s[0], sigma3 = s[2];

  // One Weibull factor for all three strengths (same d, m, P_f): Eq. (4) with sigma0 = 1.
  const WeibullValue factor = critical_stress(1.0, diameter, p.d0, p.weibull_m, p.pf);
  if (factor.status != BreakageStatus::kOk) {
    r.status = factor.status;
    return r;
  }
  const double sigma_tc = p.sigma_T / p.sigma_C;

  struct Candidate {
    FailureMode mode;
    bool applies;       // the sign precondition of the mode holds
    double sigma_eff;
    double sigma_crit;
  };
  // Listing order of the paper: compression, tension, shear (used to break exact ties).
  const Candidate candidates[3] = {
      {FailureMode::kCompression, sigma1 < 0.0, -sigma3, p.sigma_C * factor.value},
      {FailureMode::kTension, sigma3 > 0.0, sigma1, p.sigma_T * factor.value},
      {FailureMode::kShear, true, std::abs(sigma1 - sigma_tc * sigma3), p.sigma_S * factor.value},
  };
  bool have = false;
  bool failing = false;
  for (const Candidate& c : candidates) {
    if (!c.applies) continue;
    const double ratio = c.sigma_eff / c.sigma_crit;
    const bool fails = c.sigma_eff > c.sigma_crit;  // strict: sigma_eff > sigma^c breaks (Sec. II B)
    // A failing mode always beats a non-failing one; among equals the larger ratio wins, ties keep order.
    const bool better = !have || (fails && !failing) || (fails == failing && ratio > r.ratio);
    if (better) {
      have = true;
      failing = fails;
      r.governing = c.mode;
      r.sigma_eff = c.sigma_eff;
      r.sigma_critical = c.sigma_crit;
      r.ratio = ratio;
    }
  }
  r.mode = failing ? r.governing : FailureMode::kNone;
  return r;
}

}  // namespace crush
