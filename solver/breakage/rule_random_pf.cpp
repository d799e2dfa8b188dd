// Rule "random_pf": as "paper", but each grain's P_f is drawn once, uniform in (pf_min, pf_max) (its own
// parameters, default (0, 1)), when the grain is created (init_grain) and kept in GrainState::pf_sample.
// With the default bounds its critical stress Eq. (4) is then a sample of the Weibull distribution Eq. (3)
// for its diameter: P(sigma_c <= s) = P(-ln(1 - U) <= (d/d0)^3 (s/sigma0)^m) = 1 - exp(-(d/d0)^3
// (s/sigma0)^m); narrower bounds truncate that distribution (no grain weaker than P_f = pf_min gives, none
// stronger than pf_max). One P_f is used for all three modes of a grain (one flaw population), which keeps
// the shape of the envelope. Each child of a split draws afresh (a new grain, new size); the params' pf is
// ignored.
#include <cmath>
#include <map>
#include <string>

#include "solver/breakage/breakage_rule.h"
#include "solver/breakage/mohr_coulomb_decision.h"

namespace crush {
namespace {

class RandomPfRule final : public BreakageRule {
 public:
  explicit RandomPfRule(const BreakageParams& p)
      : params_(p), pf_min_(rule_parameter(p, "pf_min")), pf_width_(rule_parameter(p, "pf_max") - pf_min_) {}
  const char* name() const override { return "random_pf"; }

  void init_grain(GrainState& grain, Rng& rng) const override {
    // Rng::uniform() is in [0, 1); P_f = 0 would give sigma_c = 0. Redraw it (probability 2^-53).
    double u = 0.0;
    do {
      u = rng.uniform();
    } while (u == 0.0);
    grain.pf_sample = pf_min_ + pf_width_ * u;  // exactly u with the default bounds (0, 1)
  }

  BreakDecision decide(const GrainState& grain, const StressState& stress, Rng& /*rng*/) const override {
    if (!grain.pf_sample.has_value()) {
      // Drawing here would give a fresh strength at every step; refuse by name instead.
      BreakDecision d;
      d.status = BreakageStatus::kStrengthNotSampled;
      return d;
    }
    StrengthParams s = params_.strength;
    s.pf = *grain.pf_sample;
    return decide_mohr_coulomb(grain, stress, s, params_.beta, params_.diameter);
  }

 private:
  BreakageParams params_;
  double pf_min_, pf_width_;
};

MadeRule make_random_pf_rule(const BreakageParams& p) {
  MadeRule out;
  out.status = validate(p.strength, /*check_pf=*/false);
  if (out.status == BreakageStatus::kOk && !(std::isfinite(p.beta) && p.beta >= 0.0))
    out.status = BreakageStatus::kInvalidBeta;
  if (out.status == BreakageStatus::kOk) out.rule = std::make_unique<RandomPfRule>(p);
  return out;
}

// The draw needs a non-empty interval (make_breakage_rule checks this before the factory runs).
std::string check_random_pf_parameters(const std::map<std::string, double>& own) {
  return own.at("pf_min") < own.at("pf_max") ? std::string() : "pf_min must be below pf_max";
}

}  // namespace

RuleRegistration register_random_pf_rule() {
  return {"random_pf",
          "as paper with P_f drawn once per grain, uniform in (pf_min, pf_max): Weibull-distributed strengths",
          &make_random_pf_rule,
          {{"pf_min", "-", 0.0, 1.0, false, true, 0.0,
            "lower bound of a grain's P_f draw (> 0 leaves out the weakest grains); below pf_max"},
           {"pf_max", "-", 0.0, 1.0, true, false, 1.0,
            "upper bound of a grain's P_f draw (< 1 leaves out the strongest grains)"}},
          &check_random_pf_parameters};
}

}  // namespace crush
