// Packing fraction against closed forms: an axis-aligned cube (no cut), a cube rotated 45 degrees about
// x whose lower corner region is cut by the mid-height plane (a prism of triangular section t^2 by 2a),
// and the refusals.
#include <cmath>

#include <gtest/gtest.h>

#include "solver/scene/observers.h"
#include "tests/scene/verify_util.h"

namespace crush {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTol = 1e-12;  // relative: exact formulas, only rounding

Scene cylinder_cubes(int count) {
  Scene s = test::cube_scene(count, 0.01);
  s.container.cylinder = true;
  s.container.cylinder_radius_m = 0.05;
  return s;
}

TEST(PackingFraction, OneAxisAlignedCube) {
  auto sim = test::build_or_fail(cylinder_cubes(1));
  ASSERT_TRUE(sim);
  const PackingFraction pf = packing_fraction(sim->world());
  ASSERT_TRUE(pf.valid);
  const double a = 0.01, area = kPi * 0.05 * 0.05;
  EXPECT_NEAR(pf.bed_height_m, 2 * a, kTol * a);
  EXPECT_NEAR(pf.overall, 8 * a * a * a / (area * 2 * a), kTol);
  // The cut at z = a halves the cube: 4 a^3 below, over area * a.
  EXPECT_NEAR(pf.bulk, 4 * a * a * a / (area * a), kTol);
  EXPECT_EQ(pf.cut_failures, 0);
}

TEST(PackingFraction, RotatedCubeCutBelowItsCentroid) {
  auto sim = test::build_or_fail(cylinder_cubes(2));
  ASSERT_TRUE(sim);
  const double a = 0.01, s2 = std::sqrt(2.0), area = kPi * 0.05 * 0.05;
  // Body 0 stays on the plate ([0, 2a]); body 1 is turned 45 degrees about x, centroid at z = 4a:
  // it spans [4a - a sqrt2, 4a + a sqrt2], so H = 4a + a sqrt2 and the cut at H/2 lies in it.
  Body& b = sim->mutable_world().mutable_bodies()[1];
  b.pose.rotation = Quat(Eigen::AngleAxisd(kPi / 4, Vec3::UnitX()));
  b.pose.translation = Vec3(0, 0, 4 * a);
  const PackingFraction pf = packing_fraction(sim->world());
  ASSERT_TRUE(pf.valid);
  const double h = 4 * a + a * s2, cut = 0.5 * h;
  const double t = cut - (4 * a - a * s2);  // depth of the diamond's lower corner below the cut
  ASSERT_GT(t, 0.0);
  ASSERT_LT(t, a * s2);
  const double below = 8 * a * a * a + 2 * a * t * t;  // cube 0 whole, plus the triangular prism of cube 1
  EXPECT_NEAR(pf.bed_height_m, h, kTol * h);
  EXPECT_NEAR(pf.overall, 16 * a * a * a / (area * h), kTol);
  EXPECT_NEAR(pf.bulk, below / (area * cut), 1e-10);
  EXPECT_EQ(pf.cut_failures, 0);
}

TEST(PackingFraction, InvalidWithoutCylinder) {
  auto sim = test::build_or_fail(test::cube_scene(1));
  ASSERT_TRUE(sim);
  EXPECT_FALSE(packing_fraction(sim->world()).valid);
}

}  // namespace
}  // namespace crush
