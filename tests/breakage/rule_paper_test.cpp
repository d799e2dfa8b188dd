// Rule "paper" through the registry: Mohr-Coulomb + Weibull at fixed P_f, plane with beta from params.
#include <gtest/gtest.h>

#include "breakage_test_shapes.h"
#include "solver/breakage/breakage_rule.h"
#include "solver/common/constants.h"

namespace crush {
namespace {

class PaperRule : public ::testing::Test {
 protected:
  GrainState rod = make_grain_state(test::make_box(1, 1, 5), 0);
  // sigma_C* of this rod at Table I parameters: compression beyond it breaks.
  double sC() const {
    return critical_stress(32000.0, rod.measures.circumscribed_diameter, 2.0, 3.0, 0.6).value;
  }
  StressState compression(double scale) const {
    // n3 at 45 degrees to the rod's axis in the xz plane; sigma1 < 0 so the compression cutoff applies.
    const Mat3 R = Eigen::AngleAxisd(kPi / 4, Vec3::UnitY()).toRotationMatrix();
    return test::stress_with_axes(Vec3(-0.05, -0.1, -1.0) * scale * sC(), R);
  }
};

TEST_F(PaperRule, BreaksInCompressionAboveSigmaCStar) {
  const MadeRule r = make_breakage_rule("paper", test::table1_params());
  ASSERT_EQ(r.status, BreakageStatus::kOk);
  Rng rng(1);
  const BreakDecision d = r.rule->decide(rod, compression(1.02), rng);
  ASSERT_EQ(d.status, BreakageStatus::kOk);
  EXPECT_TRUE(d.breaks);
  EXPECT_EQ(d.mode, FailureMode::kCompression);
  EXPECT_NEAR(d.sigma_critical, sC(), 1e-12 * sC());
  const BreakDecision below = r.rule->decide(rod, compression(0.98), rng);
  EXPECT_FALSE(below.breaks);
  EXPECT_EQ(below.mode, FailureMode::kNone);
}

// beta comes from the params: larger beta, plane closer to perpendicular to the rod (z).
TEST_F(PaperRule, BetaFromParams) {
  BreakageParams p1 = test::table1_params(), p3 = test::table1_params();
  p3.beta = 3.0;
  const MadeRule r1 = make_breakage_rule("paper", p1), r3 = make_breakage_rule("paper", p3);
  Rng rng(1);
  const BreakDecision d1 = r1.rule->decide(rod, compression(1.5), rng);
  const BreakDecision d3 = r3.rule->decide(rod, compression(1.5), rng);
  ASSERT_TRUE(d1.breaks && d3.breaks);
  const double a1 = test::angle_between_lines(d1.plane_normal, Vec3::UnitZ());
  const double a3 = test::angle_between_lines(d3.plane_normal, Vec3::UnitZ());
  EXPECT_LT(a3, a1);
  EXPECT_NEAR(d1.plane_normal.dot(split_plane_normal(compression(1.5), rod.measures, 1.0).normal), 1.0, 1e-15);
}

// Fixed P_f: no randomness. The Rng is not touched and repeated calls give the same bits.
TEST_F(PaperRule, DeterministicAndDrawsNothing) {
  const MadeRule r = make_breakage_rule("paper", test::table1_params());
  Rng a(5), b(5);
  const BreakDecision d1 = r.rule->decide(rod, compression(1.3), a);
  const BreakDecision d2 = r.rule->decide(rod, compression(1.3), a);
  EXPECT_EQ(d1.plane_normal, d2.plane_normal);
  EXPECT_EQ(d1.sigma_eff, d2.sigma_eff);
  EXPECT_EQ(d1.sigma_critical, d2.sigma_critical);
  EXPECT_EQ(a.next_u64(), b.next_u64());
}

}  // namespace
}  // namespace crush
