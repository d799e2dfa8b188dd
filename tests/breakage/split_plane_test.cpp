#include "solver/breakage/split_plane.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "breakage_test_shapes.h"
#include "solver/common/constants.h"
#include "solver/geometry/mass_properties.h"

namespace crush {
namespace {

constexpr double kTight = 1e-12;  // unit-vector arithmetic of a few operations

TEST(BlendPlaneNormals, WeightsAndSignAlignment) {
  const Vec3 ns = Vec3::UnitX(), nl = Vec3::UnitZ();
  EXPECT_TRUE(blend_plane_normals(ns, nl, 1.0).normal.isApprox(ns, kTight));
  EXPECT_TRUE(blend_plane_normals(ns, nl, 0.0).normal.isApprox(nl, kTight));
  EXPECT_TRUE(blend_plane_normals(ns, nl, 0.5).normal.isApprox(Vec3(1, 0, 1).normalized(), kTight));
  // n_long pointing away from n_sigma is flipped before mixing: same plane as with +n_long.
  const Vec3 tilted = Vec3(-1, 0, -1).normalized();  // n_sigma . tilted < 0
  const SplitPlane p = blend_plane_normals(ns, tilted, 0.5);
  ASSERT_EQ(p.status, BreakageStatus::kOk);
  EXPECT_GT(p.n_long.dot(ns), 0.0);
  EXPECT_TRUE(p.normal.isApprox(blend_plane_normals(ns, -tilted, 0.5).normal, kTight));
  // Without the flip, 0.5 x + 0.5 (-x) would cancel exactly: with it, it is x.
  EXPECT_TRUE(blend_plane_normals(ns, -ns, 0.5).normal.isApprox(ns, kTight));
}

TEST(BlendPlaneNormals, DegenerateInputIsNamed) {
  EXPECT_EQ(blend_plane_normals(Vec3::Zero(), Vec3::Zero(), 0.5).status, BreakageStatus::kCancellingNormals);
  EXPECT_EQ(blend_plane_normals(Vec3::Zero(), Vec3::UnitX(), 1.0).status, BreakageStatus::kCancellingNormals);
  EXPECT_EQ(blend_plane_normals(Vec3::UnitX(), Vec3::UnitZ(), 1.5).status, BreakageStatus::kInvalidBeta);
  EXPECT_EQ(blend_plane_normals(Vec3::UnitX(), Vec3::UnitZ(), -0.1).status, BreakageStatus::kInvalidBeta);
  EXPECT_EQ(blend_plane_normals(Vec3(std::numeric_limits<double>::quiet_NaN(), 0, 0), Vec3::UnitZ(), 0.5).status,
            BreakageStatus::kNonFiniteInput);
}

// n_sigma = (n1 + n3)/|n1 + n3| lies at 45 degrees to both n1 and n3 and is orthogonal to n2.
TEST(MaxShearNormal, FortyFiveDegreesBetweenN1AndN3) {
  const Mat3 R = Eigen::AngleAxisd(1.1, Vec3(0.3, -1, 2).normalized()).toRotationMatrix();
  const StressState s = test::stress_with_axes(Vec3(2, 0.5, -4), R);
  const Vec3 n = max_shear_normal(s);
  EXPECT_NEAR(n.norm(), 1.0, kTight);
  EXPECT_NEAR(test::angle_between_lines(n, R.col(0)), kPi / 4, 1e-10);
  EXPECT_NEAR(test::angle_between_lines(n, R.col(2)), kPi / 4, 1e-10);
  EXPECT_NEAR(n.dot(R.col(1)), 0.0, 1e-10);
}

// lambda = a/c = 1 exactly: weight 1, the plane is the stress plane whatever beta. The measures are set
// by hand: a real cube has an isotropic inertia tensor, whose principal axes (and so the extents along
// them) are arbitrary, so it would not give lambda = 1 reliably.
TEST(SplitPlaneNormal, EqualExtentsUseTheStressPlane) {
  GrainMeasures g;
  g.extents = Vec3(2, 2, 2);
  g.mass.principal_axes = Mat3::Identity();
  const Mat3 R = Eigen::AngleAxisd(0.4, Vec3(1, 1, 0).normalized()).toRotationMatrix();
  const StressState s = test::stress_with_axes(Vec3(1, -2, -6), R);
  for (double beta : {0.0, 1.0, 5.0}) {
    const SplitPlane p = split_plane_normal(s, g, beta);
    ASSERT_EQ(p.status, BreakageStatus::kOk);
    EXPECT_LT(test::angle_between_lines(p.normal, max_shear_normal(s)), 1e-7) << beta;
  }
}

// Near-sphere (lambda ~ 1) against an elongated grain (lambda small), same stress. n1, n3 are rotated
// by 0.2 rad about y, so both conjugate maximum-shear normals (x +- z rotated) are oblique to the long
// axis z (56.5 and 33.5 degrees): whichever one the eigen-solver's signs select, stress and shape differ.
TEST(SplitPlaneNormal, NearSphereFollowsStressElongatedFollowsShape) {
  const Mat3 R = Eigen::AngleAxisd(0.2, Vec3::UnitY()).toRotationMatrix();
  const StressState s = test::stress_with_axes(Vec3(0.0, -0.1, -1.0), R);
  const Vec3 n_sigma = max_shear_normal(s);

  // Near-sphere: 300 random points on a unit sphere.
  const GrainMeasures sphere = measure_grain(test::make_random_grain(300, 7, Vec3(1, 1, 1)));
  const double lam_s = sphere.extents[0] / sphere.extents[2];
  EXPECT_GT(lam_s, 0.9);
  const SplitPlane ps = split_plane_normal(s, sphere, 1.0);
  ASSERT_EQ(ps.status, BreakageStatus::kOk);
  EXPECT_NEAR(ps.lambda, lam_s, kTight);
  // The blend of two unit vectors with weight w on n_sigma is at most atan((1 - w)/w) from n_sigma.
  EXPECT_LE(test::angle_between_lines(ps.normal, n_sigma), std::atan((1 - lam_s) / lam_s) + 1e-12);

  // Elongated box 1 x 1 x 10 along z: lambda = 0.1, n_long = z; the plane cuts across the long axis.
  const GrainMeasures rod = measure_grain(test::make_box(1, 1, 10));
  const SplitPlane pr = split_plane_normal(s, rod, 1.0);
  ASSERT_EQ(pr.status, BreakageStatus::kOk);
  EXPECT_NEAR(pr.lambda, 0.1, kTight);
  EXPECT_NEAR(std::abs(pr.n_long.dot(Vec3::UnitZ())), 1.0, kTight);
  EXPECT_LE(test::angle_between_lines(pr.normal, Vec3::UnitZ()), std::atan(0.1 / 0.9) + 1e-12);
  // Exactly the formula: normalise(0.1 n_sigma + 0.9 n_long) with n_long aligned to n_sigma.
  const Vec3 nl = n_sigma.dot(Vec3::UnitZ()) < 0 ? Vec3(-Vec3::UnitZ()) : Vec3(Vec3::UnitZ());
  EXPECT_TRUE(pr.normal.isApprox((0.1 * n_sigma + 0.9 * nl).normalized(), kTight));
  // The stress plane alone (beta = 0) is far from perpendicular to the rod.
  const SplitPlane p0 = split_plane_normal(s, rod, 0.0);
  EXPECT_GT(test::angle_between_lines(p0.normal, Vec3::UnitZ()), 0.5);
  // Larger beta pushes further to the shape plane.
  EXPECT_LT(test::angle_between_lines(split_plane_normal(s, rod, 2.0).normal, Vec3::UnitZ()),
            test::angle_between_lines(pr.normal, Vec3::UnitZ()));
}

TEST(SplitPlaneNormal, DegenerateCasesAreNamed) {
  const GrainMeasures rod = measure_grain(test::make_box(1, 1, 4));
  // Zero stress: no direction.
  EXPECT_EQ(split_plane_normal(stress_state_from_tensor(Mat3::Zero()), rod, 1.0).status, BreakageStatus::kZeroStress);
  // Isotropic stress: n_sigma undefined, the shape decides.
  const SplitPlane iso = split_plane_normal(stress_state_from_tensor(-3.0 * Mat3::Identity()), rod, 1.0);
  EXPECT_EQ(iso.status, BreakageStatus::kOk);
  EXPECT_EQ(iso.source, PlaneSource::kShapeOnly);
  EXPECT_NEAR(std::abs(iso.normal.dot(Vec3::UnitZ())), 1.0, kTight);
  // Bad beta, bad shape, bad stress status passed on.
  const StressState s = test::stress_with_axes(Vec3(1, 0, -1), Mat3::Identity());
  EXPECT_EQ(split_plane_normal(s, rod, -1.0).status, BreakageStatus::kInvalidBeta);
  EXPECT_EQ(split_plane_normal(s, rod, std::numeric_limits<double>::infinity()).status, BreakageStatus::kInvalidBeta);
  EXPECT_EQ(split_plane_normal(s, GrainMeasures{}, 1.0).status, BreakageStatus::kInvalidShape);
  StressState bad = s;
  bad.status = BreakageStatus::kInvalidVolume;
  EXPECT_EQ(split_plane_normal(bad, rod, 1.0).status, BreakageStatus::kInvalidVolume);
}

TEST(PlaneSource, Names) {
  EXPECT_STREQ(to_string(PlaneSource::kBlended), "blended");
  EXPECT_STREQ(to_string(PlaneSource::kShapeOnly), "shape_only");
}

}  // namespace
}  // namespace crush
