// Packing fraction against closed forms: an axis-aligned cube (no cut), a cube rotated 45 degrees about
// x whose lower corner region is cut by the mid-height plane (a prism of triangular section t^2 by 2a),
// and the refusals.
#include <cmath>

#include <gtest/gtest.h>

#include "solver/breakage/failure_criterion.h"
#include "solver/common/constants.h"
#include "solver/scene/observers.h"
#include "tests/scene/verify_util.h"

namespace crush {
namespace {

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

// The observers read the contacts after the breakage that follows a step. A column of three cubes at
// rest: in Eq. (2) the uniaxial stress of a cube is (F_top + F_bottom) / (2 A), i.e. 2.5, 1.5 and 0.5 W / A
// from the bottom up (W one cube's weight, A a face). With every strength set to 2 W / A after the
// Weibull scaling only the bottom cube breaks, and max_generation = 0 removes its two fragments in the
// same step. On that step the middle-top contact must remain, with both bodies renumbered, and
// coordination numbers and contact pairs must not read past bodies(): before World kept its contacts
// consistent this was an out-of-bounds write (AddressSanitizer in `make sanitize` reports a regression).
TEST(Observers, ConsistentOnAStepThatRemovesGrains) {
  Scene s = test::cube_scene(3);
  const double h = s.grain.size_m;
  s.breakage.enabled = true;
  s.breakage.max_generation = 0;
  s.solver.gs_tolerance = 1e-10;
  {
    auto probe = test::build_or_fail(s);
    ASSERT_TRUE(probe);
    const double weight = probe->world().bodies()[0].mass * 9.8;
    const double face = 4 * h * h;
    const WeibullValue f = critical_stress(1.0, 2 * h * std::sqrt(3.0), s.breakage.d0, s.breakage.weibull_m, s.breakage.pf);
    ASSERT_TRUE(f.value > 0.0);
    const double strength = 2.0 * weight / face / f.value;
    s.breakage.sigma_C = s.breakage.sigma_T = s.breakage.sigma_S = strength;
  }
  auto sim = test::build_or_fail(s);
  ASSERT_TRUE(sim);
  const std::int64_t id_middle = sim->world().bodies()[1].id, id_top = sim->world().bodies()[2].id;
  const SimulationStepInfo info = sim->step();
  EXPECT_EQ(info.breaks, 1);
  EXPECT_EQ(info.removed, 2);
  const World& w = sim->world();
  ASSERT_EQ(w.bodies().size(), 2u);
  EXPECT_EQ(w.bodies()[0].id, id_middle);
  EXPECT_EQ(w.bodies()[1].id, id_top);
  ASSERT_FALSE(w.contacts().empty());
  for (const Contact& c : w.contacts()) {
    EXPECT_EQ(c.a, 0);
    EXPECT_EQ(c.b, 1);
    EXPECT_EQ(c.id_a, id_middle);
    EXPECT_EQ(c.id_b, id_top);
  }
  const std::vector<int> z = coordination_numbers(w);
  ASSERT_EQ(z.size(), 2u);
  EXPECT_EQ(z[0], 1);
  EXPECT_EQ(z[1], 1);
  const std::vector<ContactPairRecord> pairs = contact_pairs(w, true);
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_EQ(pairs[0].generation_a, 0);
  EXPECT_EQ(pairs[0].generation_b, 0);
  // The weight of the top cube on the middle one, summed over the face's contact points.
  EXPECT_NEAR(pairs[0].normal_force_N, w.bodies()[1].mass * 9.8, 1e-6 * w.bodies()[1].mass * 9.8);
}

}  // namespace
}  // namespace crush
