// Rule "never": grains never break (rigid unbreakable grains; the baseline for contact-only scenes).
// Accepts any params. decide() still reports a valid decision (breaks = false, mode kNone).
#include "solver/breakage/breakage_rule.h"

namespace crush {
namespace {

class NeverRule final : public BreakageRule {
 public:
  const char* name() const override { return "never"; }
  BreakDecision decide(const GrainState& /*grain*/, const StressState& stress, Rng& /*rng*/) const override {
    BreakDecision d;
    d.status = stress.status;  // a bad stress is still reported
    return d;
  }
};

MadeRule make_never_rule(const BreakageParams& /*params*/) {
  MadeRule out;
  out.rule = std::make_unique<NeverRule>();
  return out;
}

}  // namespace

RuleRegistration register_never_rule() {
  return {"never", "no breakage", &make_never_rule, {}, nullptr, /*can_break=*/false};
}

}  // namespace crush
