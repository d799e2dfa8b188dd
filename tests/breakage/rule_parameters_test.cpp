// A rule's own parameters (breakage_rule.h, RuleParameter): declared in the rule's file, handed to the
// rule with their defaults filled in, refused by name or range otherwise; random_pf's P_f bounds as the
// example: the default bounds draw exactly what the rule drew before it had them, narrower ones stay inside.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "breakage_test_shapes.h"
#include "solver/breakage/breakage_rule.h"

namespace crush {
namespace {

TEST(RuleParameters, EachRuleDeclaresItsOwn) {
  for (const std::string& name : breakage_rule_names()) ASSERT_NE(breakage_rule_parameters(name), nullptr) << name;
  EXPECT_EQ(breakage_rule_parameters("nope"), nullptr);
  EXPECT_TRUE(breakage_rule_parameters("paper")->empty());
  EXPECT_TRUE(breakage_rule_parameters("never")->empty());
  const std::vector<RuleParameter>& r = *breakage_rule_parameters("random_pf");
  ASSERT_EQ(r.size(), 2u);
  EXPECT_STREQ(r[0].name, "pf_min");
  EXPECT_EQ(r[0].default_value, 0.0);
  EXPECT_EQ(rule_parameter_range(r[0]), "in [0, 1)");
  EXPECT_STREQ(r[1].name, "pf_max");
  EXPECT_EQ(r[1].default_value, 1.0);
  EXPECT_EQ(rule_parameter_range(r[1]), "in (0, 1]");
  for (const RuleParameter& p : r) {
    EXPECT_EQ(check_rule_parameter(p, p.default_value), "") << p.name;  // a default in its own range
    EXPECT_GT(std::string(p.meaning).size(), 10u);
  }
  EXPECT_EQ(check_rule_parameter(r[1], 0.0), "must be in (0, 1]");
  EXPECT_EQ(check_rule_parameter(r[0], 1.0), "must be in [0, 1)");
  EXPECT_EQ(check_rule_parameter(r[0], std::nan("")), "must be in [0, 1)");
}

TEST(RuleParameters, UndeclaredOrOutOfRangeIsRefused) {
  BreakageParams p = test::table1_params();
  p.own = {{"pf_max", 0.9}};
  EXPECT_EQ(make_breakage_rule("paper", p).status, BreakageStatus::kUnknownRuleParameter);
  EXPECT_EQ(make_breakage_rule("random_pf", p).status, BreakageStatus::kOk);
  p.own = {{"pf_mx", 0.9}};
  EXPECT_EQ(make_breakage_rule("random_pf", p).status, BreakageStatus::kUnknownRuleParameter);
  p.own = {{"pf_max", 1.5}};
  EXPECT_EQ(make_breakage_rule("random_pf", p).status, BreakageStatus::kInvalidRuleParameter);
  p.own = {{"pf_min", 0.6}, {"pf_max", 0.4}};  // each in range, the interval empty: the rule's own check
  EXPECT_EQ(make_breakage_rule("random_pf", p).status, BreakageStatus::kInvalidRuleParameter);
  EXPECT_EQ(make_breakage_rule("random_pf", p).rule, nullptr);
}

// The condition across a rule's parameters is the rule's (declared beside them) and sees the defaults.
TEST(RuleParameters, TheRulesCheckAcrossItsParametersSeesTheDefaults) {
  EXPECT_EQ(check_rule_parameters_together("random_pf", {{"pf_min", 0.6}, {"pf_max", 0.4}}), "pf_min must be below pf_max");
  EXPECT_EQ(check_rule_parameters_together("random_pf", {{"pf_min", 0.6}}), "");  // pf_max takes its default 1
  EXPECT_EQ(check_rule_parameters_together("random_pf", {{"pf_max", 0.0 + 1e-9}}), "");
  EXPECT_EQ(check_rule_parameters_together("random_pf", {}), "");
  EXPECT_EQ(check_rule_parameters_together("paper", {}), "");  // no check declared
  EXPECT_EQ(check_rule_parameters_together("nope", {}), "");
}

// The defaults are filled in: with none given the rule draws u itself, bit for bit what it drew before it
// had bounds (so every earlier random_pf result stands).
TEST(RuleParameters, DefaultBoundsDrawExactlyTheUniform) {
  const MadeRule r = make_breakage_rule("random_pf", test::table1_params());
  ASSERT_EQ(r.status, BreakageStatus::kOk);
  const GrainState proto = make_grain_state(test::make_box(1, 1, 1), 0);
  Rng a(99), b(99);
  for (int i = 0; i < 200; ++i) {
    GrainState g = proto;
    r.rule->init_grain(g, a);
    double u = 0.0;
    do {
      u = b.uniform();
    } while (u == 0.0);
    ASSERT_TRUE(g.pf_sample.has_value());
    EXPECT_EQ(*g.pf_sample, u) << i;
  }
}

// Bounds (0.2, 0.3): 4000 draws inside, their mean 0.25 within 0.003 (the standard error is
// 0.1 / sqrt(12 * 4000) = 4.6e-4, so 0.003 is ~6.5 of them; fixed seed).
TEST(RuleParameters, NarrowBoundsKeepTheDrawInside) {
  BreakageParams p = test::table1_params();
  p.own = {{"pf_min", 0.2}, {"pf_max", 0.3}};
  const MadeRule r = make_breakage_rule("random_pf", p);
  ASSERT_EQ(r.status, BreakageStatus::kOk);
  const GrainState proto = make_grain_state(test::make_box(1, 1, 1), 0);
  Rng rng(2026);
  double sum = 0.0, lo = 1.0, hi = 0.0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    GrainState g = proto;
    r.rule->init_grain(g, rng);
    lo = std::min(lo, *g.pf_sample);
    hi = std::max(hi, *g.pf_sample);
    sum += *g.pf_sample;
  }
  EXPECT_GE(lo, 0.2);
  EXPECT_LE(hi, 0.3);
  EXPECT_NEAR(sum / n, 0.25, 0.003);
  EXPECT_LT(lo, 0.201);  // the whole interval is used
  EXPECT_GT(hi, 0.299);
}

}  // namespace
}  // namespace crush
