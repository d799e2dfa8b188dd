// Rule "never": no stress breaks a grain; a bad stress is still reported.
#include <gtest/gtest.h>

#include "breakage_test_shapes.h"
#include "solver/breakage/breakage_rule.h"

namespace crush {
namespace {

TEST(NeverRule, NeverBreaksWhereThePaperRuleDoes) {
  const GrainState g = make_grain_state(test::make_box(1, 1, 1), 0);
  const MadeRule never = make_breakage_rule("never", test::table1_params());
  const MadeRule paper = make_breakage_rule("paper", test::table1_params());
  ASSERT_EQ(never.status, BreakageStatus::kOk);
  Rng rng(3);
  int paper_breaks = 0;
  for (double scale : {1e4, 1e5, 1e6, 1e8}) {
    for (const Vec3& s : {Vec3(-0.1, -0.2, -1.0), Vec3(1.0, 0.5, 0.2), Vec3(1.0, 0.0, -1.0)}) {
      const StressState st = test::stress_with_axes(s * scale, Mat3::Identity());
      const BreakDecision d = never.rule->decide(g, st, rng);
      EXPECT_EQ(d.status, BreakageStatus::kOk);
      EXPECT_FALSE(d.breaks);
      EXPECT_EQ(d.mode, FailureMode::kNone);
      paper_breaks += paper.rule->decide(g, st, rng).breaks;
    }
  }
  EXPECT_GE(paper_breaks, 6);  // the same states do break the paper rule: the comparison is not empty
}

TEST(NeverRule, BadStressIsReported) {
  const GrainState g = make_grain_state(test::make_box(1, 1, 1), 0);
  StressState bad;
  bad.status = BreakageStatus::kNonFiniteInput;
  Rng rng(3);
  EXPECT_EQ(make_breakage_rule("never", test::table1_params()).rule->decide(g, bad, rng).status, BreakageStatus::kNonFiniteInput);
}

}  // namespace
}  // namespace crush
