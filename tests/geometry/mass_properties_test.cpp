#include "solver/geometry/mass_properties.h"

#include <cmath>

#include <gtest/gtest.h>

#include "geometry/test_shapes.h"
#include "solver/common/constants.h"
#include "solver/common/rng.h"
#include "solver/geometry/random_grain.h"

namespace crush {
namespace {

// Closed forms are compared to 1e-12 relative (issue requirement): the divergence-theorem sums are
// exact up to a few roundings per face.
constexpr double kRel = 1e-12;

void expect_rel(double got, double want, double rel = kRel) {
  EXPECT_NEAR(got, want, rel * std::max(1.0, std::abs(want))) << "got " << got << " want " << want;
}

void expect_mat_rel(const Mat3& got, const Mat3& want, double scale, double rel = kRel) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(got(i, j), want(i, j), rel * scale) << "(" << i << "," << j << ")";
}

TEST(MassProperties, UnitCube) {
  const auto p = test::make_box(0.5, 0.5, 0.5);
  const auto mp = compute_mass_properties(p, 1.0);
  expect_rel(mp.volume, 1.0);
  EXPECT_NEAR(mp.centroid.norm(), 0.0, kRel);
  expect_mat_rel(mp.inertia, Mat3::Identity() / 6.0, 1.0 / 6.0);
}

TEST(MassProperties, BoxWithDensity) {
  const double a = 2.0, b = 3.0, c = 5.0, rho = 2500.0;  // full edge lengths
  const auto p = test::make_box(a / 2, b / 2, c / 2);
  const auto mp = compute_mass_properties(p, rho);
  const double m = rho * a * b * c;
  expect_rel(mp.volume, a * b * c);
  expect_rel(mp.mass, m);
  Mat3 want = Mat3::Zero();
  want(0, 0) = m * (b * b + c * c) / 12.0;
  want(1, 1) = m * (a * a + c * c) / 12.0;
  want(2, 2) = m * (a * a + b * b) / 12.0;
  expect_mat_rel(mp.inertia, want, want.norm());
  // Principal moments in the paper's order I1 >= I2 >= I3: the smallest about the longest (z) axis.
  expect_rel(mp.principal_moments[0], want(0, 0));
  expect_rel(mp.principal_moments[2], want(2, 2));
  EXPECT_NEAR(std::abs(mp.principal_axes.col(2).z()), 1.0, 1e-12);
  EXPECT_NEAR(mp.principal_axes.determinant(), 1.0, 1e-12);
}

TEST(MassProperties, CornerTetrahedron) {
  // Tetra (0, a e1, b e2, c e3): V = abc/6, centroid (a, b, c)/4, and with unit density the second
  // moments about the origin: int x^2 = V a^2/10, int xy = V ab/20.
  const double a = 1.0, b = 2.0, c = 3.0;
  const auto p = test::make_corner_tetrahedron(a, b, c);
  const auto mp = compute_mass_properties(p, 1.0);
  const double v = a * b * c / 6.0;
  expect_rel(mp.volume, v);
  EXPECT_NEAR((mp.centroid - Vec3(a, b, c) / 4.0).norm(), 0.0, kRel);
  const Vec3 g(a, b, c);
  Mat3 c0;
  c0 << a * a / 10, a * b / 20, a * c / 20, a * b / 20, b * b / 10, b * c / 20, a * c / 20, b * c / 20, c * c / 10;
  c0 *= v;
  const Mat3 ccom = c0 - v * (g / 4.0) * (g / 4.0).transpose();
  const Mat3 want = ccom.trace() * Mat3::Identity() - ccom;
  expect_mat_rel(mp.inertia, want, want.norm());
}

TEST(MassProperties, RegularOctahedron) {
  // Octahedron with vertices at distance r: V = 4 r^3 / 3, I = m r^2 / 5 (isotropic).
  const double r = 1.7;
  const auto p = test::make_octahedron(r);
  const auto mp = compute_mass_properties(p, 1.0);
  const double v = 4.0 * r * r * r / 3.0;
  expect_rel(mp.volume, v);
  expect_mat_rel(mp.inertia, Mat3::Identity() * v * r * r / 5.0, v * r * r / 5.0);
}

class MassInvariance : public ::testing::TestWithParam<int> {};

TEST_P(MassInvariance, RotationAndTranslation) {
  // Volume and principal moments are invariant; the centroid moves with the body; the inertia tensor
  // rotates as R I R^T. Relative 1e-12 even 1e3 sizes away from the origin.
  Rng rng(static_cast<std::uint64_t>(GetParam()));
  const auto hull = random_grain(rng, 30, {1.0, 0.9, 0.85});
  ASSERT_EQ(hull.status, GeometryStatus::kOk);
  const auto mp = compute_mass_properties(hull.polyhedron);
  Pose pose;
  pose.rotation = rng.rotation();
  pose.translation = Vec3(rng.uniform(-1e3, 1e3), rng.uniform(-1e3, 1e3), rng.uniform(-1e3, 1e3));
  const auto moved = compute_mass_properties(hull.polyhedron.transformed(pose));
  expect_rel(moved.volume, mp.volume);
  EXPECT_NEAR((moved.centroid - pose.apply(mp.centroid)).norm(), 0.0, 1e-12 * pose.translation.norm());
  const Mat3 r = pose.rotation.toRotationMatrix();
  expect_mat_rel(moved.inertia, r * mp.inertia * r.transpose(), mp.inertia.norm(), 1e-11);
  for (int k = 0; k < 3; ++k) expect_rel(moved.principal_moments[k], mp.principal_moments[k], 1e-11);
}

INSTANTIATE_TEST_SUITE_P(Seeds, MassInvariance, ::testing::Range(1, 21));

TEST(GrainMeasures, BoxExtentsAndDiameters) {
  const auto p = test::make_box(1.5, 0.5, 1.0);  // edges 3, 1, 2
  const auto g = measure_grain(p);
  expect_rel(g.extents[0], 1.0);
  expect_rel(g.extents[1], 2.0);
  expect_rel(g.extents[2], 3.0);
  expect_rel(g.circumscribed_diameter, std::sqrt(9.0 + 1.0 + 4.0));
  expect_rel(g.volume_equivalent_diameter, std::cbrt(6.0 * 6.0 / kPi));
  // The longest extent lies along x.
  EXPECT_NEAR(std::abs(g.extent_axes.col(2).x()), 1.0, 1e-12);
}

TEST(GrainMeasures, EmptyPolyhedronGivesZeroVolume) {
  const ConvexPolyhedron empty;
  EXPECT_EQ(compute_mass_properties(empty).volume, 0.0);
}

}  // namespace
}  // namespace crush
