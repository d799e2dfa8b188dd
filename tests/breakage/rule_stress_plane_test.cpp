// Rule "stress_plane" (beta = 0): the plane is n_sigma whatever the shape. Against "paper" on an
// elongated grain it gives different fragments: the measured quantity is the children's aspect ratio.
#include <algorithm>

#include <gtest/gtest.h>

#include "breakage_test_shapes.h"
#include "solver/breakage/breakage_rule.h"
#include "solver/breakage/grain_split.h"
#include "solver/common/constants.h"

namespace crush {
namespace {

// Compression with n1, n3 in the xz plane, rotated by `angle` about y from (x, z).
StressState oblique_compression(double sigma3, double angle) {
  const Mat3 R = Eigen::AngleAxisd(angle, Vec3::UnitY()).toRotationMatrix();
  return test::stress_with_axes(Vec3(-0.05, -0.1, -1.0) * sigma3, R);
}

double aspect_ratio(const ConvexPolyhedron& p) {
  const GrainMeasures m = measure_grain(p);
  return m.extents[0] / m.extents[2];
}

TEST(StressPlaneRule, PlaneIsTheStressPlaneWhateverShapeOrBeta) {
  BreakageParams p = test::table1_params();
  p.beta = 7.0;  // ignored by this rule
  const MadeRule r = make_breakage_rule("stress_plane", p);
  ASSERT_EQ(r.status, BreakageStatus::kOk);
  const GrainState rod = make_grain_state(test::make_box(1, 1, 6), 0);
  const StressState s = oblique_compression(1e6, 0.2);
  Rng rng(2);
  const BreakDecision d = r.rule->decide(rod, s, rng);
  ASSERT_TRUE(d.breaks);
  EXPECT_LT(test::angle_between_lines(d.plane_normal, max_shear_normal(s)), 1e-7);
}

// One split of a rod 1 x 1 x 6 (lambda = 1/6). paper (beta = 1) cuts nearly across the rod: two stubby
// halves. stress_plane cuts along an oblique shear plane: two long wedges. Measured a/c of the children:
// paper 0.324; stress_plane 0.262 (normal 56.5 deg from the axis, the conjugate principal_frame's signs
// select) or 0.297 (the other conjugate, 33.5 deg). The bound 0.02 holds for either conjugate.
TEST(StressPlaneRule, DifferentChildAspectRatioThanPaperOnElongatedGrain) {
  const ConvexPolyhedron rod_shape = test::make_box(1, 1, 6);
  const GrainState rod = make_grain_state(rod_shape, 0);
  const StressState s = oblique_compression(1e6, 0.2);
  Rng rng(2);
  double lam[2] = {0, 0};
  const char* names[2] = {"paper", "stress_plane"};
  for (int k = 0; k < 2; ++k) {
    const BreakDecision d = make_breakage_rule(names[k], test::table1_params()).rule->decide(rod, s, rng);
    ASSERT_TRUE(d.breaks) << names[k];
    const GrainSplit split = split_grain(rod_shape, Vec3::Zero(), Vec3::Zero(), 0, d.plane_normal, 0.0);
    ASSERT_EQ(split.status, BreakageStatus::kOk) << names[k];
    // The rod is cut through its centre by a plane containing y: the halves are congruent.
    EXPECT_NEAR(aspect_ratio(split.children[0].shape), aspect_ratio(split.children[1].shape), 1e-9);
    lam[k] = aspect_ratio(split.children[0].shape);
  }
  EXPECT_GT(lam[0], lam[1] + 0.02) << "paper " << lam[0] << " stress_plane " << lam[1];
}

// The cascade the paper's shape term prevents (Sec. II B, Ref. [30]). Stress fixed in the world, n3 at
// 45 degrees to the rod: the maximum-shear normals are x and z. Here principal_frame's sign convention
// makes n1 + n3 = x (asserted below, so a change of convention shows up by name), i.e. a lengthwise cut.
// Five successive splits, keeping child 0: stress_plane slices ever thinner slabs (a/c halves each
// time: 1/12, 1/24, ... 1/192), paper keeps stubby fragments. Measured: paper 0.321 0.546 0.623 0.325
// 0.380; stress_plane 0.083 0.042 0.021 0.010 0.005.
TEST(StressPlaneRule, CascadesIntoSlabsWherePaperDoesNot) {
  const StressState s = oblique_compression(1e7, kPi / 4);
  ASSERT_NEAR(std::abs(max_shear_normal(s).x()), 1.0, 1e-12) << "precondition: the lengthwise conjugate";
  double lam_min[2] = {1, 1};
  const char* names[2] = {"paper", "stress_plane"};
  for (int k = 0; k < 2; ++k) {
    const MadeRule rule = make_breakage_rule(names[k], test::table1_params());
    ConvexPolyhedron g = test::make_box(1, 1, 6);
    Rng rng(1);
    for (int gen = 0; gen < 5; ++gen) {
      const BreakDecision d = rule.rule->decide(make_grain_state(g, gen), s, rng);
      ASSERT_TRUE(d.breaks) << names[k] << " " << gen;
      const GrainSplit split = split_grain(g, Vec3::Zero(), Vec3::Zero(), gen, d.plane_normal, 0.0);
      ASSERT_EQ(split.status, BreakageStatus::kOk) << names[k] << " " << gen;
      g = split.children[0].shape;
      lam_min[k] = std::min(lam_min[k], aspect_ratio(g));
    }
  }
  EXPECT_GT(lam_min[0], 0.3);
  EXPECT_LT(lam_min[1], 0.01);
  EXPECT_NEAR(lam_min[1], 1.0 / 192.0, 1e-9);  // 0.5^5 / 6: five parallel lengthwise halvings
}

}  // namespace
}  // namespace crush
