// Failure of a grain: Mohr-Coulomb with tension and compression cutoffs (Sec. II B, Fig. 2), with
// strengths rescaled to the grain size by Weibull's theory, Eqs. (3) and (4).
//
// Conditions (principal stresses sigma1 >= sigma2 >= sigma3, tension positive; starred strengths are the
// Weibull-scaled sigma_0* = critical_stress(sigma_0, d, d0, m, P_f), Eq. (4)):
//   compression: sigma1 < 0  and  sigma_eff = -sigma3                     > sigma_C*
//   tension:     sigma3 > 0  and  sigma_eff =  sigma1                     > sigma_T*
//   shear:                        sigma_eff = |sigma1 - sigma_TC sigma3|  > sigma_S*,  sigma_TC = sigma_T / sigma_C
// The paper writes the shear condition as |sigma1 - sigma_TC sigma3| > |sigma_T| and then says sigma_0 is
// replaced by sigma_S for shear; we read this as sigma_S = sigma_T (docs/model.md; the shear line then passes
// through (sigma1, sigma3) = (sigma_T, 0) and (0, -sigma_C), i.e. Mohr-Coulomb through the uniaxial
// strengths). sigma_S stays a separate parameter, default sigma_T.
//
// The absolute value in the shear condition (kept as the paper writes it) also closes the envelope in
// quadrant III (both principal stresses compressive): sigma1 - sigma_TC sigma3 < -sigma_S*. For
// sigma_T >= sigma_C / 2 that branch is never reached before the compression cutoff; at the paper's
// sigma_T = sigma_C / 2 it touches it along the hydrostatic line; for sigma_T < sigma_C / 2 it makes
// confined (near-hydrostatic) grains fail "in shear" below sigma_C*. Fig. 2 of the paper does not show
// this branch, so a user lowering sigma_T/sigma_C should know it is there.
//
// sigma_TC is the ratio of the unscaled strengths. All three strengths are scaled by the same factor
// ( -(d0/d)^3 ln(1 - P_f) )^(1/m), so the slopes of the envelope are kept (as the paper says), which
// holds for a per-grain P_f too as long as one P_f is used for all three modes of a grain (it is).
//
// Order when several conditions hold: the mode with the largest ratio sigma_eff / sigma_c* is reported
// (the one furthest past its surface); exact ties go to the paper's listing order compression, tension,
// shear. When none holds, mode is kNone and sigma_eff / sigma_critical / ratio describe the governing
// mode (largest ratio among the modes whose sign precondition holds; shear always applies), so callers
// can log how close a grain is to failure.
#pragma once

#include <cstdint>

#include "solver/breakage/breakage_status.h"
#include "solver/common/types.h"

namespace crush {

enum class FailureMode : std::uint8_t { kNone = 0, kCompression, kTension, kShear };
const char* to_string(FailureMode m);

// Strengths and Weibull parameters, in any consistent units (stress of sigma_*, length of d0 and d). No
// defaults here (kUnset, see solver/common/types.h): the scene holds Table I in SI (solver/scene/scene.h)
// and breakage_params(scene) (solver/scene/scene_mapping.h) fills this struct; StrengthParams{} fails
// validate() with kInvalidStrength.
struct StrengthParams {
  double sigma_C = kUnset;    // compressive strength sigma_C (> 0)
  double sigma_T = kUnset;    // tensile strength sigma_T (> 0)
  double sigma_S = kUnset;    // shear strength sigma_S (> 0); the scene's default sigma_S = sigma_T
  double d0 = kUnset;         // Weibull reference diameter (> 0), same length unit as d
  double weibull_m = kUnset;  // Weibull modulus m (> 0). Nothing here assumes m = 3.
  double pf = kUnset;         // failure probability P_f in (0, 1) used to invert Eq. (3)
};

// kOk, or the first invalid field: kInvalidStrength, kInvalidReferenceDiameter, kInvalidModulus,
// kInvalidProbability (pf checked only when check_pf; random_pf draws its own).
BreakageStatus validate(const StrengthParams& p, bool check_pf = true);

struct WeibullValue {
  BreakageStatus status = BreakageStatus::kOk;
  double value = 0.0;  // 0 unless status == kOk
};

// Eq. (4): sigma_c(d) = sigma0 ( -(d0/d)^3 ln(1 - P_f) )^(1/m).  sigma_c ~ d^(-3/m).
// kInvalidStrength (sigma0 <= 0), kInvalidDiameter (d <= 0), kInvalidReferenceDiameter (d0 <= 0),
// kInvalidModulus (m <= 0), kInvalidProbability (P_f outside (0, 1)); non-finite inputs likewise.
WeibullValue critical_stress(double sigma0, double d, double d0, double m, double pf);

// Eq. (3): P_f(sigma) = 1 - exp( -(d/d0)^3 (sigma/sigma0)^m ), the probability that a grain of diameter d
// has critical stress below sigma (sigma >= 0). Same validation as critical_stress (sigma < 0:
// kInvalidStrength).
WeibullValue failure_probability(double sigma, double sigma0, double d, double d0, double m);

struct FailureResult {
  BreakageStatus status = BreakageStatus::kOk;
  FailureMode mode = FailureMode::kNone;        // the failing mode, kNone if none
  FailureMode governing = FailureMode::kShear;  // the mode with the largest ratio (== mode when failing)
  double sigma_eff = 0.0;                       // effective stress of the governing mode
  double sigma_critical = 0.0;                  // its Weibull-scaled strength sigma_0*
  double ratio = 0.0;                           // sigma_eff / sigma_critical (> 1 means failure)
};

// Evaluates the three conditions for principal stresses (sigma1, sigma2, sigma3), sorted descending,
// at circumscribed diameter d. kUnsortedPrincipalStresses, kNonFiniteInput or a parameter status on
// bad input (mode kNone).
FailureResult evaluate_failure(const Vec3& principal_desc, double diameter, const StrengthParams& p);

}  // namespace crush
