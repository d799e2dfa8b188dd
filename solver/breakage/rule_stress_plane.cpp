// Rule "stress_plane": as "paper" but beta = 0, so n_p = n_sigma, the maximum-shear plane of the stress
// alone, whatever the grain's shape. The paper's shape term exists to prevent the cascades this gives
// (elongated slivers that break again and again, Ref. [30]); the rule is here to measure that. The
// params' beta is ignored.
#include "solver/breakage/breakage_rule.h"
#include "solver/breakage/mohr_coulomb_decision.h"

namespace crush {
namespace {

class StressPlaneRule final : public BreakageRule {
 public:
  explicit StressPlaneRule(const BreakageParams& p) : strength_(p.strength), diameter_(p.diameter) {}
  const char* name() const override { return "stress_plane"; }
  BreakDecision decide(const GrainState& grain, const StressState& stress, Rng& /*rng*/) const override {
    return decide_mohr_coulomb(grain, stress, strength_, /*beta=*/0.0, diameter_);
  }

 private:
  StrengthParams strength_;
  DiameterMeasure diameter_;
};

MadeRule make_stress_plane_rule(const BreakageParams& p) {
  MadeRule out;
  out.status = validate(p.strength, /*check_pf=*/true);
  if (out.status == BreakageStatus::kOk) out.rule = std::make_unique<StressPlaneRule>(p);
  return out;
}

}  // namespace

RuleRegistration register_stress_plane_rule() {
  return {"stress_plane", "as paper with beta = 0: split plane from the stress alone (cascading case)",
          &make_stress_plane_rule};
}

}  // namespace crush
