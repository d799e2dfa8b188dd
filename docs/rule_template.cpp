// TEMPLATE of a breakage rule (README, "Writing a breakage rule"). Copy it to
// solver/breakage/rule_<name>.cpp, replace every `my_rule` / MyRule by your rule's name, add the line
// CRUSH_RULE(my_rule) to solver/breakage/rule_list.inc, rebuild, and run
//   build/test_breakage --gtest_filter='Registry/RuleContract.*my_rule*'
//   build/test_scene --gtest_filter='Registry/RuleContractRun.*my_rule*'
// (the contract every registered rule keeps). Nothing else is edited: the scene reader, `crushbench keys`
// and `crushbench rules` read the declaration below.
//
// Rule "my_rule": say here in a few lines what it decides and why (the physics, the paper's section).
#include <cmath>
#include <map>
#include <string>

#include "solver/breakage/breakage_rule.h"
#include "solver/breakage/mohr_coulomb_decision.h"

namespace crush {
namespace {

class MyRule final : public BreakageRule {
 public:
  explicit MyRule(const BreakageParams& p) : params_(p), scale_(rule_parameter(p, "strength_scale")) {}
  const char* name() const override { return "my_rule"; }  // exactly the registered name

  // Optional: once per grain when it comes into being (draw a per-grain property from `rng` here).
  // void init_grain(GrainState& grain, Rng& rng) const override {}

  // Break or not, and along what. All randomness from `rng`; the rule object is const (shared by grains).
  BreakDecision decide(const GrainState& grain, const StressState& stress, Rng& /*rng*/) const override {
    StrengthParams s = params_.strength;
    s.sigma_C *= scale_;
    s.sigma_T *= scale_;
    s.sigma_S *= scale_;
    return decide_mohr_coulomb(grain, stress, s, params_.beta, params_.diameter);
    // A binary split: set d.breaks and d.plane_normal (unit, the grain's frame). Several fragments from one
    // event: fill d.cells, one FragmentCell (a list of half-spaces n . (x - c) <= offset) per fragment;
    // the cells must tile the grain (rule_multi_fragment.cpp does k wedges).
  }

 private:
  BreakageParams params_;
  double scale_;
};

MadeRule make_my_rule(const BreakageParams& p) {
  MadeRule out;
  out.status = validate(p.strength, /*check_pf=*/true);  // the shared parameters this rule reads
  if (out.status == BreakageStatus::kOk && !(std::isfinite(p.beta) && p.beta >= 0.0))
    out.status = BreakageStatus::kInvalidBeta;
  if (out.status == BreakageStatus::kOk) out.rule = std::make_unique<MyRule>(p);
  return out;
}

}  // namespace

RuleRegistration register_my_rule_rule() {
  return {"my_rule", "one line: what this rule does (crushbench rules prints it)", &make_my_rule,
          // Its own parameters: name, unit ("-" for none), min, max, min open?, max open?, default, meaning.
          // Set in a scene as [breakage.params] strength_scale = 0.5 or --set breakage.params.strength_scale=0.5.
          {{"strength_scale", "-", 0.0, 10.0, true, false, 1.0, "factor on sigma_C, sigma_T and sigma_S"}}};
  // Optional 5th entry: a check across parameters, std::string (*)(const std::map<std::string, double>&),
  // returning "" or the reason (rule_random_pf.cpp: pf_min below pf_max).
}

}  // namespace crush
