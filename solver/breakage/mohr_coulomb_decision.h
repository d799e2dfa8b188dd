// The decision shared by the Mohr-Coulomb rules (paper, stress_plane, random_pf): failure criterion at
// the grain's diameter (circumscribed by default), then the split plane when it fails.
#pragma once

#include "solver/breakage/breakage_rule.h"

namespace crush {

// evaluate_failure(stress.principal, grain diameter, strength); if a mode fails, split_plane_normal with
// beta. breaks is true only when both succeed; mode names the failing mode even when the plane fails. Statuses are passed on: a bad stress (stress.status),
// bad strength parameters, kInvalidDiameter, or a split-plane status (e.g. kInvalidShape).
// d is grain_diameter(grain.measures, diameter).
BreakDecision decide_mohr_coulomb(const GrainState& grain, const StressState& stress, const StrengthParams& strength,
                                  double beta, DiameterMeasure diameter = DiameterMeasure::kCircumscribed);
// The same with the diameter of the Weibull scaling given (a rule with its own size measure: split_cell's
// volume-equivalent diameter). d <= 0 or NaN is kInvalidDiameter (evaluate_failure).
BreakDecision decide_mohr_coulomb_at_diameter(const GrainState& grain, const StressState& stress,
                                              const StrengthParams& strength, double beta, double d);

}  // namespace crush
