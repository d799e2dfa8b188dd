// Rule "paper": Mohr-Coulomb with cutoffs + Weibull strength at the fixed P_f of the params (Table I:
// 0.6), split plane n_p = lambda^beta n_sigma + (1 - lambda^beta) n_long with beta from the params (1).
// With a fixed P_f all grains of one diameter have the same strength; scatter comes from shape only.
#include <cmath>

#include "solver/breakage/breakage_rule.h"
#include "solver/breakage/mohr_coulomb_decision.h"

namespace crush {
namespace {

class PaperRule final : public BreakageRule {
 public:
  explicit PaperRule(const BreakageParams& p) : params_(p) {}
  const char* name() const override { return "paper"; }
  BreakDecision decide(const GrainState& grain, const StressState& stress, Rng& /*rng*/) const override {
    return decide_mohr_coulomb(grain, stress, params_.strength, params_.beta, params_.diameter);
  }

 private:
  BreakageParams params_;
};

MadeRule make_paper_rule(const BreakageParams& p) {
  MadeRule out;
  out.status = validate(p.strength, /*check_pf=*/true);
  if (out.status == BreakageStatus::kOk && !(std::isfinite(p.beta) && p.beta >= 0.0))
    out.status = BreakageStatus::kInvalidBeta;
  if (out.status == BreakageStatus::kOk) out.rule = std::make_unique<PaperRule>(p);
  return out;
}

}  // namespace

RuleRegistration register_paper_rule() {
  return {"paper", "Mohr-Coulomb + Weibull at fixed P_f, split plane blended by lambda^beta (Iliev et al. 2019)",
          &make_paper_rule};
}

}  // namespace crush
