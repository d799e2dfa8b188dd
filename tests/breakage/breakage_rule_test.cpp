#include "solver/breakage/breakage_rule.h"

#include <algorithm>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "breakage_test_shapes.h"

namespace crush {
namespace {

// Read from the registry (no list of names here: a new rule must not break this test). The scene's default
// rule, paper, comes first; names are distinct identifiers.
TEST(BreakageRegistry, NamesAreDistinctAndEachBuildsItsRule) {
  const std::vector<std::string> names = breakage_rule_names();
  ASSERT_FALSE(names.empty());
  EXPECT_EQ(names.front(), "paper");
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), names.size());
  for (const std::string& n : names) {
    EXPECT_EQ(n.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_"), std::string::npos) << n;
    const MadeRule r = make_breakage_rule(n, test::table1_params());
    ASSERT_EQ(r.status, BreakageStatus::kOk) << n;
    ASSERT_NE(r.rule, nullptr);
    EXPECT_EQ(r.rule->name(), n);  // each factory builds the rule it is registered under
    ASSERT_NE(breakage_rule_description(n), nullptr);
    EXPECT_GT(std::string(breakage_rule_description(n)).size(), 5u);
  }
}

TEST(BreakageRegistry, UnknownNameIsNamed) {
  for (const char* bad : {"", "Paper", "papers", "weibull"}) {
    const MadeRule r = make_breakage_rule(bad, test::table1_params());
    EXPECT_EQ(r.status, BreakageStatus::kUnknownRule) << bad;
    EXPECT_EQ(r.rule, nullptr);
    EXPECT_EQ(breakage_rule_description(bad), nullptr);
  }
}

TEST(BreakageRegistry, InvalidParametersAreNamed) {
  BreakageParams p = test::table1_params();
  p.strength.pf = 1.2;
  EXPECT_EQ(make_breakage_rule("paper", p).status, BreakageStatus::kInvalidProbability);
  EXPECT_EQ(make_breakage_rule("stress_plane", p).status, BreakageStatus::kInvalidProbability);
  EXPECT_EQ(make_breakage_rule("random_pf", p).status, BreakageStatus::kOk);  // draws its own P_f
  EXPECT_EQ(make_breakage_rule("paper", p).rule, nullptr);
  p = test::table1_params();
  p.strength.weibull_m = 0.0;
  for (const char* n : {"paper", "stress_plane", "random_pf"})
    EXPECT_EQ(make_breakage_rule(n, p).status, BreakageStatus::kInvalidModulus) << n;
  EXPECT_EQ(make_breakage_rule("never", p).status, BreakageStatus::kOk);  // never reads no parameter
  p = test::table1_params();
  p.strength.sigma_T = -1.0;
  EXPECT_EQ(make_breakage_rule("paper", p).status, BreakageStatus::kInvalidStrength);
  p = test::table1_params();
  p.strength.d0 = 0.0;
  EXPECT_EQ(make_breakage_rule("paper", p).status, BreakageStatus::kInvalidReferenceDiameter);
  p = test::table1_params();
  p.beta = -1.0;
  EXPECT_EQ(make_breakage_rule("paper", p).status, BreakageStatus::kInvalidBeta);
  EXPECT_EQ(make_breakage_rule("random_pf", p).status, BreakageStatus::kInvalidBeta);
  EXPECT_EQ(make_breakage_rule("stress_plane", p).status, BreakageStatus::kOk);  // beta not used (0)
}

// The rules have no parameter defaults: BreakageParams{} is refused by every rule that reads one.
TEST(BreakageRegistry, UnsetParametersAreRefused) {
  for (const char* n : {"paper", "stress_plane", "random_pf"})
    EXPECT_EQ(make_breakage_rule(n, BreakageParams{}).status, BreakageStatus::kInvalidStrength) << n;
  BreakageParams p = test::table1_params();
  p.beta = kUnset;
  EXPECT_EQ(make_breakage_rule("paper", p).status, BreakageStatus::kInvalidBeta);
  EXPECT_EQ(make_breakage_rule("never", BreakageParams{}).status, BreakageStatus::kOk);  // reads none
}

TEST(GrainState, MadeFromShape) {
  const ConvexPolyhedron box = test::make_box(1, 2, 4);
  const GrainState g = make_grain_state(box, 3);
  EXPECT_EQ(g.generation, 3);
  EXPECT_NEAR(g.measures.circumscribed_diameter, std::sqrt(1.0 + 4.0 + 16.0), 1e-12);
  EXPECT_NEAR(g.measures.extents[0] / g.measures.extents[2], 0.25, 1e-12);
  EXPECT_FALSE(g.pf_sample.has_value());
}

// The base init_grain does nothing and draws nothing.
TEST(BreakageRule, DefaultInitGrainLeavesGrainAndRngAlone) {
  const MadeRule r = make_breakage_rule("paper", test::table1_params());
  GrainState g = make_grain_state(test::make_box(1, 1, 1), 0);
  Rng a(9), b(9);
  r.rule->init_grain(g, a);
  EXPECT_FALSE(g.pf_sample.has_value());
  EXPECT_EQ(a.next_u64(), b.next_u64());
}

}  // namespace
}  // namespace crush
