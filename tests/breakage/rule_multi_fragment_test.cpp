// Rule "multi_fragment": the paper's criterion, k wedge fragments per event (k its parameter).
#include <gtest/gtest.h>

#include "breakage_test_shapes.h"
#include "solver/breakage/breakage_rule.h"
#include "solver/breakage/fragmentation.h"
#include "solver/common/constants.h"

namespace crush {
namespace {

StressState compression(double m) {
  const Mat3 R = Eigen::AngleAxisd(kPi / 5, Vec3::UnitY()).toRotationMatrix();
  return test::stress_with_axes(Vec3(-0.05, -0.1, -1.0) * m, R);
}

BreakageParams with_k(double k) {
  BreakageParams p = test::table1_params();
  p.own["k"] = k;
  return p;
}

TEST(MultiFragmentRule, KWedgesOfOneEventTileTheGrain) {
  const ConvexPolyhedron g = test::make_random_grain(30, 2, Vec3(1.0, 0.9, 0.85));
  const GrainState gs = make_grain_state(g, 0);
  for (const int k : {3, 4, 7, 12}) {
    const MadeRule r = make_breakage_rule("multi_fragment", with_k(k));
    ASSERT_EQ(r.status, BreakageStatus::kOk) << k;
    Rng rng(1);
    const BreakDecision d = r.rule->decide(gs, compression(1e6), rng);
    ASSERT_TRUE(d.breaks);
    ASSERT_EQ(d.cells.size(), static_cast<std::size_t>(k));
    for (const FragmentCell& c : d.cells) {
      ASSERT_EQ(c.size(), 2u);
      for (const CellBound& b : c) EXPECT_EQ(b.offset, 0.0);  // through the centre of mass
    }
    const GrainFragments f = fragment_grain(g, Vec3::Zero(), Vec3::Zero(), 0, d, Mat3::Identity(), 0.0);
    ASSERT_EQ(f.status, BreakageStatus::kOk) << k;
    ASSERT_EQ(f.children.size(), static_cast<std::size_t>(k));
    double v = 0.0;
    for (const ChildGrain& c : f.children) v += c.mass.volume;
    const double v0 = compute_mass_properties(g).volume;
    EXPECT_NEAR(v, v0, 1e-12 * v0);
    // Each wedge is a 1/k sector around an axis through the centroid: none is empty, and for this
    // near-round grain none is far from v0 / k.
    for (const ChildGrain& c : f.children) EXPECT_GT(c.mass.volume, 0.3 * v0 / k) << k;
  }
}

// The wedges share an axis lying in the split plane: every bound's normal is perpendicular to it, and the
// first boundary is the paper's plane (its normal is n_p).
TEST(MultiFragmentRule, FirstBoundaryIsThePaperPlane) {
  const ConvexPolyhedron g = test::make_box(1.0, 1.2, 2.0);
  const GrainState gs = make_grain_state(g, 0);
  const MadeRule multi = make_breakage_rule("multi_fragment", with_k(4));
  const MadeRule paper = make_breakage_rule("paper", test::table1_params());
  Rng rng(1);
  const BreakDecision d = multi.rule->decide(gs, compression(1e6), rng);
  const BreakDecision p = paper.rule->decide(gs, compression(1e6), rng);
  ASSERT_TRUE(d.breaks && p.breaks);
  EXPECT_EQ(d.plane_normal, p.plane_normal);
  EXPECT_NEAR(std::abs(d.cells[0][0].normal.normalized().dot(p.plane_normal)), 1.0, 1e-12);
  const Vec3 axis = d.cells[0][0].normal.cross(d.cells[0][1].normal).normalized();
  for (const FragmentCell& c : d.cells)
    for (const CellBound& b : c) EXPECT_NEAR(b.normal.dot(axis), 0.0, 1e-12);
  EXPECT_NEAR(axis.dot(p.plane_normal), 0.0, 1e-12);
}

TEST(MultiFragmentRule, KIsAWholeNumberFromThreeToTwelve) {
  EXPECT_EQ(make_breakage_rule("multi_fragment", with_k(2)).status, BreakageStatus::kInvalidRuleParameter);
  EXPECT_EQ(make_breakage_rule("multi_fragment", with_k(13)).status, BreakageStatus::kInvalidRuleParameter);
  EXPECT_EQ(make_breakage_rule("multi_fragment", with_k(3.5)).status, BreakageStatus::kInvalidRuleParameter);
  EXPECT_EQ(check_rule_parameters_together("multi_fragment", {{"k", 3.5}}), "k must be a whole number");
  EXPECT_EQ(make_breakage_rule("multi_fragment", test::table1_params()).status, BreakageStatus::kOk);  // k = 3
}

TEST(MultiFragmentRule, BelowItsStrengthNoCells) {
  const GrainState gs = make_grain_state(test::make_box(1, 1, 1), 0);
  const MadeRule r = make_breakage_rule("multi_fragment", with_k(5));
  Rng rng(1);
  const BreakDecision d = r.rule->decide(gs, compression(100.0), rng);
  EXPECT_FALSE(d.breaks);
  EXPECT_TRUE(d.cells.empty());
}

}  // namespace
}  // namespace crush
