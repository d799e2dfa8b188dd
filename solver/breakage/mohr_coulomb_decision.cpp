#include "solver/breakage/mohr_coulomb_decision.h"

namespace crush {

BreakDecision decide_mohr_coulomb(const GrainState& grain, const StressState& stress, const StrengthParams& strength,
                                  double beta, DiameterMeasure diameter) {
  return decide_mohr_coulomb_at_diameter(grain, stress, strength, beta, grain_diameter(grain.measures, diameter));
}

BreakDecision decide_mohr_coulomb_at_diameter(const GrainState& grain, const StressState& stress,
                                              const StrengthParams& strength, double beta, double diameter) {
  BreakDecision d;
  if (stress.status != BreakageStatus::kOk) {
    d.status = stress.status;
    return d;
  }
  const FailureResult f = evaluate_failure(stress.principal, diameter, strength);
  d.status = f.status;
  d.governing = f.governing;
  d.sigma_eff = f.sigma_eff;
  d.sigma_critical = f.sigma_critical;
  d.ratio = f.ratio;
  if (f.status != BreakageStatus::kOk || f.mode == FailureMode::kNone) return d;
  d.mode = f.mode;  // set even if the plane below fails, so that a caller sees which mode was reached

  const SplitPlane plane = split_plane_normal(stress, grain.measures, beta);
  d.lambda = plane.lambda;
  if (plane.status != BreakageStatus::kOk) {
    d.status = plane.status;  // fails but has no plane: reported, not broken
    return d;
  }
  d.breaks = true;
  d.plane_normal = plane.normal;
  d.plane_source = plane.source;
  return d;
}

}  // namespace crush
