#include "solver/breakage/grain_split.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "breakage_test_shapes.h"
#include "solver/geometry/mass_properties.h"

namespace crush {
namespace {

constexpr double kRel = 1e-12;  // exact polyhedral mass properties: rounding only

// Linear and angular momentum (about the origin) and kinetic energy of a set of rigid bodies.
struct Momenta {
  Vec3 p = Vec3::Zero();
  Vec3 L = Vec3::Zero();
  double T = 0.0;
};
void add_body(Momenta& m, const MassProperties& mp, const Vec3& v, const Vec3& w) {
  m.p += mp.mass * v;
  m.L += mp.inertia * w + mp.mass * mp.centroid.cross(v);
  m.T += 0.5 * mp.mass * v.squaredNorm() + 0.5 * w.dot(mp.inertia * w);
}

TEST(SplitGrain, BoxHalvesWithCutAreaAndGeneration) {
  const ConvexPolyhedron box = test::make_box(2, 3, 4, Vec3(1, 1, 1));
  const GrainSplit s = split_grain(box, Vec3(1, 0, 0), Vec3::Zero(), 3, Vec3(0, 0, 2), 0.0);
  ASSERT_EQ(s.status, BreakageStatus::kOk) << to_string(s.split_status);
  EXPECT_EQ(s.split_status, SplitStatus::kOk);
  EXPECT_NEAR(s.cut_area, 6.0, kRel * 6);          // cross-section 2 x 3
  EXPECT_TRUE(s.plane_point.isApprox(Vec3(1, 1, 1), kRel));
  EXPECT_TRUE(s.plane_normal.isApprox(Vec3::UnitZ(), kRel));
  for (const ChildGrain& c : s.children) {
    EXPECT_EQ(c.generation, 4);
    EXPECT_NEAR(c.mass.volume, 12.0, kRel * 12);
  }
  EXPECT_LT(s.children[0].mass.centroid.z(), 1.0);  // [0] below the plane
  EXPECT_GT(s.children[1].mass.centroid.z(), 1.0);
}

// The paper's option: both children keep v and omega. Linear momentum is conserved (m1 + m2 = m);
// with omega != 0 angular momentum and kinetic energy are not (the orbital part is dropped).
TEST(SplitGrain, ParentVelocitiesKeepLinearMomentumOnly) {
  const ConvexPolyhedron g = test::make_random_grain(30, 11, Vec3(1, 0.9, 0.85));
  const Vec3 v(0.3, -0.2, 0.5), w(1.0, 2.0, -0.5);
  const double rho = 2.5;
  const GrainSplit s = split_grain(g, v, w, 0, Vec3(0.2, 1, 0.3), 0.0, VelocityInheritance::kParent, rho);
  ASSERT_EQ(s.status, BreakageStatus::kOk);
  Momenta before, after;
  add_body(before, compute_mass_properties(g, rho), v, w);
  for (const ChildGrain& c : s.children) {
    EXPECT_EQ(c.velocity, v);
    EXPECT_EQ(c.angular_velocity, w);
    add_body(after, c.mass, c.velocity, c.angular_velocity);
  }
  EXPECT_TRUE(after.p.isApprox(before.p, kRel));
  EXPECT_LT(after.T, before.T * (1 - 1e-3));           // rotational energy about the parent's centre lost
  EXPECT_GT((after.L - before.L).norm(), 1e-3 * before.L.norm());
}

// The rigid-consistent option: v + omega x (c_child - c_parent). m1 v1 + m2 v2 = m v, and (the velocity
// field being the parent's rigid field) angular momentum and kinetic energy too.
TEST(SplitGrain, RigidConsistentVelocitiesConserveMomenta) {
  const ConvexPolyhedron g = test::make_random_grain(30, 11, Vec3(1, 0.9, 0.85));
  const Vec3 v(0.3, -0.2, 0.5), w(1.0, 2.0, -0.5);
  const double rho = 2.5;
  const MassProperties parent = compute_mass_properties(g, rho);
  const GrainSplit s = split_grain(g, v, w, 0, Vec3(0.2, 1, 0.3), 0.0, VelocityInheritance::kRigidConsistent, rho);
  ASSERT_EQ(s.status, BreakageStatus::kOk);
  Momenta before, after;
  add_body(before, parent, v, w);
  for (const ChildGrain& c : s.children) {
    EXPECT_TRUE(c.velocity.isApprox(v + w.cross(c.mass.centroid - parent.centroid), kRel));
    EXPECT_EQ(c.angular_velocity, w);
    add_body(after, c.mass, c.velocity, c.angular_velocity);
  }
  const Vec3 mv = s.children[0].mass.mass * s.children[0].velocity + s.children[1].mass.mass * s.children[1].velocity;
  EXPECT_TRUE(mv.isApprox(parent.mass * v, 1e-11));
  EXPECT_TRUE(after.L.isApprox(before.L, 1e-11));
  EXPECT_NEAR(after.T, before.T, 1e-11 * before.T);
}

TEST(SplitGrain, RefusalsAreReturned) {
  const ConvexPolyhedron box = test::make_box(1, 1, 1);
  GrainSplit s = split_grain(box, Vec3::Zero(), Vec3::Zero(), 0, Vec3::Zero(), 0.0);
  EXPECT_EQ(s.status, BreakageStatus::kSplitRefused);
  EXPECT_EQ(s.split_status, SplitStatus::kInvalidPlane);
  // Halves of volume 0.5 against a floor of 0.6: refused, with the reason.
  s = split_grain(box, Vec3::Zero(), Vec3::Zero(), 0, Vec3::UnitX(), 0.6);
  EXPECT_EQ(s.status, BreakageStatus::kSplitRefused);
  EXPECT_EQ(s.split_status, SplitStatus::kPartBelowMinVolume);
  // Just below the floor: accepted.
  EXPECT_EQ(split_grain(box, Vec3::Zero(), Vec3::Zero(), 0, Vec3::UnitX(), 0.49).status, BreakageStatus::kOk);
  EXPECT_EQ(split_grain(ConvexPolyhedron(), Vec3::Zero(), Vec3::Zero(), 0, Vec3::UnitX(), 0.0).status,
            BreakageStatus::kInvalidShape);
  EXPECT_EQ(split_grain(box, Vec3::Zero(), Vec3::Zero(), -1, Vec3::UnitX(), 0.0).status,
            BreakageStatus::kInvalidGeneration);
  EXPECT_EQ(split_grain(box, Vec3(std::numeric_limits<double>::quiet_NaN(), 0, 0), Vec3::Zero(), 0, Vec3::UnitX(), 0.0)
                .status,
            BreakageStatus::kNonFiniteInput);
}

TEST(GenerationLimit, PackedBedRemovesAfterTenFractures) {
  EXPECT_FALSE(exceeds_generation_limit(0, kPackedBedMaxFractures));
  EXPECT_FALSE(exceeds_generation_limit(10, kPackedBedMaxFractures));
  EXPECT_TRUE(exceeds_generation_limit(11, kPackedBedMaxFractures));
  EXPECT_FALSE(exceeds_generation_limit(1000, -1));  // no limit
  // Eleven successive splits of one grain (always the first child): generation 11, to be removed.
  ConvexPolyhedron g = test::make_box(8, 4, 2);
  int gen = 0;
  for (int k = 0; k < 11; ++k) {
    const GrainMeasures m = measure_grain(g);
    const GrainSplit s = split_grain(g, Vec3::Zero(), Vec3::Zero(), gen, m.mass.principal_axes.col(2), 0.0);
    ASSERT_EQ(s.status, BreakageStatus::kOk) << k;
    g = s.children[0].shape;
    gen = s.children[0].generation;
    EXPECT_EQ(exceeds_generation_limit(gen, kPackedBedMaxFractures), k == 10) << k;
  }
}

TEST(SplitGrain, Deterministic) {
  const ConvexPolyhedron g = test::make_random_grain(20, 5, Vec3(1, 0.9, 0.85));
  const GrainSplit a = split_grain(g, Vec3(1, 2, 3), Vec3(0.1, 0.2, 0.3), 2, Vec3(1, -1, 0.5), 0.0,
                                   VelocityInheritance::kRigidConsistent);
  const GrainSplit b = split_grain(g, Vec3(1, 2, 3), Vec3(0.1, 0.2, 0.3), 2, Vec3(1, -1, 0.5), 0.0,
                                   VelocityInheritance::kRigidConsistent);
  ASSERT_EQ(a.status, BreakageStatus::kOk);
  EXPECT_EQ(a.cut_area, b.cut_area);
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(a.children[k].shape.vertices(), b.children[k].shape.vertices());
    EXPECT_EQ(a.children[k].velocity, b.children[k].velocity);
  }
}

TEST(VelocityInheritance, Names) {
  EXPECT_STREQ(to_string(VelocityInheritance::kParent), "parent");
  EXPECT_STREQ(to_string(VelocityInheritance::kRigidConsistent), "rigid_consistent");
}

}  // namespace
}  // namespace crush
