#include "solver/geometry/enclosing_sphere.h"

#include <cmath>
#include <cstring>
#include <limits>

#include <gtest/gtest.h>

#include "solver/common/rng.h"
#include "solver/geometry/mass_properties.h"
#include "solver/geometry/random_grain.h"

namespace crush {
namespace {

// Closed forms to 1e-12 of the extent: the support points enter one small linear solve, a few roundings.
constexpr double kTol = 1e-12;

// The smallest sphere by brute force: of the balls with 1 to 4 of the points on their boundary (the
// diametral ball of every pair, the circumcircle ball of every triple, the circumsphere of every
// quadruple), the smallest that contains every point. Independent of the nested-loop algorithm.
double brute_force_radius(const std::vector<Vec3>& p) {
  const std::size_t n = p.size();
  double best = std::numeric_limits<double>::infinity();
  auto consider = [&](const Vec3& c, double r) {
    if (!(r < best)) return;
    for (const Vec3& q : p)
      if ((q - c).norm() > r * (1.0 + 1e-9) + 1e-12) return;
    best = r;
  };
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      consider(0.5 * (p[i] + p[j]), 0.5 * (p[i] - p[j]).norm());
      for (std::size_t k = j + 1; k < n; ++k) {
        const Vec3 ab = p[j] - p[i], ac = p[k] - p[i], nn = ab.cross(ac);
        if (nn.squaredNorm() < 1e-24) continue;
        const Vec3 off = (ac.squaredNorm() * nn.cross(ab) + ab.squaredNorm() * ac.cross(nn)) / (2.0 * nn.squaredNorm());
        consider(p[i] + off, off.norm());
        for (std::size_t l = k + 1; l < n; ++l) {
          Mat3 m;
          m.row(0) = (p[j] - p[i]).transpose();
          m.row(1) = (p[k] - p[i]).transpose();
          m.row(2) = (p[l] - p[i]).transpose();
          if (std::abs(m.determinant()) < 1e-14) continue;
          const Vec3 rhs(0.5 * m.row(0).squaredNorm(), 0.5 * m.row(1).squaredNorm(), 0.5 * m.row(2).squaredNorm());
          const Vec3 x = m.partialPivLu().solve(rhs);
          consider(p[i] + x, x.norm());
        }
      }
    }
  return best;
}

void expect_encloses(const std::vector<Vec3>& p, const EnclosingSphere& s, double extent) {
  for (const Vec3& q : p) EXPECT_LE((q - s.centre).norm(), s.radius + 1e-11 * extent);
}

TEST(EnclosingSphere, SinglePointHasRadiusZero) {
  const auto s = smallest_enclosing_sphere({Vec3(1, 2, 3)});
  ASSERT_EQ(s.status, EnclosingSphereStatus::kOk);
  EXPECT_EQ(s.radius, 0.0);
  EXPECT_EQ(s.centre, Vec3(1, 2, 3));
}

TEST(EnclosingSphere, TwoPointsGiveTheDiametralSphere) {
  const auto s = smallest_enclosing_sphere({Vec3(0, 0, 0), Vec3(2, 0, 0)});
  EXPECT_NEAR(s.radius, 1.0, kTol);
  EXPECT_NEAR((s.centre - Vec3(1, 0, 0)).norm(), 0.0, kTol);
}

TEST(EnclosingSphere, ObtuseTriangleUsesItsLongestEdge) {
  // The circumcircle of an obtuse triangle is larger than the diametral ball of its longest edge.
  const auto s = smallest_enclosing_sphere({Vec3(-1, 0, 0), Vec3(1, 0, 0), Vec3(0, 0.2, 0)});
  EXPECT_NEAR(s.radius, 1.0, kTol);
  EXPECT_NEAR(s.centre.norm(), 0.0, kTol);
}

TEST(EnclosingSphere, EquilateralTriangleUsesItsCircumcircle) {
  const double a = 2.0;
  const auto s = smallest_enclosing_sphere({Vec3(0, 0, 0), Vec3(a, 0, 0), Vec3(a / 2, a * std::sqrt(3.0) / 2, 0)});
  EXPECT_NEAR(s.radius, a / std::sqrt(3.0), kTol);
  EXPECT_NEAR((s.centre - Vec3(a / 2, a / (2 * std::sqrt(3.0)), 0)).norm(), 0.0, kTol);
}

TEST(EnclosingSphere, RegularTetrahedronUsesItsCircumsphere) {
  const std::vector<Vec3> p = {Vec3(1, 1, 1), Vec3(1, -1, -1), Vec3(-1, 1, -1), Vec3(-1, -1, 1)};
  const auto s = smallest_enclosing_sphere(p);
  EXPECT_NEAR(s.radius, std::sqrt(3.0), kTol);
  EXPECT_NEAR(s.centre.norm(), 0.0, kTol);
}

TEST(EnclosingSphere, BoxVerticesGiveHalfTheDiagonal) {
  std::vector<Vec3> p;
  for (int i = 0; i < 8; ++i) p.emplace_back((i & 1) ? 3.0 : -1.0, (i & 2) ? 1.0 : -1.0, (i & 4) ? 0.5 : -0.5);
  const auto s = smallest_enclosing_sphere(p);
  EXPECT_NEAR(s.radius, 0.5 * std::sqrt(16.0 + 4.0 + 1.0), kTol * 5);
  EXPECT_NEAR((s.centre - Vec3(1, 0, 0)).norm(), 0.0, kTol * 5);
}

TEST(EnclosingSphere, CoplanarConcyclicPointsUseTheCircle) {
  // Four points on one circle: the circumsphere of four coplanar points does not exist; the answer is
  // the circle's ball (the degenerate branch).
  const std::vector<Vec3> p = {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(-1, 0, 0), Vec3(0, -1, 0), Vec3(0.6, 0.8, 0)};
  const auto s = smallest_enclosing_sphere(p);
  EXPECT_NEAR(s.radius, 1.0, kTol);
  EXPECT_NEAR(s.centre.norm(), 0.0, kTol);
}

TEST(EnclosingSphere, CollinearAndDuplicatePointsGiveTheSegmentBall) {
  const std::vector<Vec3> p = {Vec3(0, 0, 1), Vec3(0, 0, 1), Vec3(0, 0, -3), Vec3(0, 0, 0), Vec3(0, 0, -3)};
  const auto s = smallest_enclosing_sphere(p);
  EXPECT_NEAR(s.radius, 2.0, kTol);
  EXPECT_NEAR((s.centre - Vec3(0, 0, -1)).norm(), 0.0, kTol);
}

TEST(EnclosingSphere, PointsSpreadOverASphereGiveThatSphere) {
  // 30 random directions (their hull contains the centre), on a sphere of radius 0.7 about (5, -2, 1).
  Rng rng(7);
  std::vector<Vec3> p;
  const Vec3 c(5, -2, 1);
  for (const Vec3& u : sample_ellipsoid_surface(rng, 30, Vec3(1, 1, 1))) p.push_back(c + 0.7 * u);
  const auto s = smallest_enclosing_sphere(p);
  EXPECT_NEAR(s.radius, 0.7, 1e-11);
  EXPECT_NEAR((s.centre - c).norm(), 0.0, 1e-11);
}

TEST(EnclosingSphere, MatchesBruteForceOnRandomClouds) {
  Rng rng(11);
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 4 + trial % 9;
    std::vector<Vec3> p;
    for (int i = 0; i < n; ++i) p.emplace_back(rng.uniform(-1, 1), rng.uniform(-0.5, 0.5), rng.uniform(-0.2, 0.2));
    const auto s = smallest_enclosing_sphere(p);
    ASSERT_EQ(s.status, EnclosingSphereStatus::kOk);
    expect_encloses(p, s, 2.0);
    EXPECT_NEAR(s.radius, brute_force_radius(p), 1e-9) << "trial " << trial << " n " << n;
  }
}

TEST(EnclosingSphere, FarFromTheOriginKeepsRelativePrecision) {
  const std::vector<Vec3> p = {Vec3(1, 1, 1), Vec3(1, -1, -1), Vec3(-1, 1, -1), Vec3(-1, -1, 1)};
  std::vector<Vec3> far;
  for (const Vec3& q : p) far.push_back(q + Vec3(1e6, -1e6, 1e6));
  const auto s = smallest_enclosing_sphere(far);
  EXPECT_NEAR(s.radius, std::sqrt(3.0), 1e-9);
}

TEST(EnclosingSphere, EmptyAndNonFiniteInputAreNamed) {
  EXPECT_EQ(smallest_enclosing_sphere({}).status, EnclosingSphereStatus::kEmpty);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(smallest_enclosing_sphere({Vec3(0, 0, 0), Vec3(nan, 0, 0)}).status, EnclosingSphereStatus::kNonFiniteInput);
  EXPECT_EQ(smallest_enclosing_sphere({Vec3(0, std::numeric_limits<double>::infinity(), 0)}).status,
            EnclosingSphereStatus::kNonFiniteInput);
  EXPECT_STREQ(to_string(EnclosingSphereStatus::kNonFiniteInput), "non_finite_input");
}

TEST(EnclosingSphere, SameInputSameBits) {
  Rng rng(3);
  std::vector<Vec3> p;
  for (int i = 0; i < 25; ++i) p.emplace_back(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
  const auto a = smallest_enclosing_sphere(p), b = smallest_enclosing_sphere(p);
  EXPECT_EQ(std::memcmp(&a.radius, &b.radius, sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(a.centre.data(), b.centre.data(), 3 * sizeof(double)), 0);
}

TEST(EnclosingSphere, RandomSphereGrainsAreSmallerThanTheCentroidMeasure) {
  // The reason for this module: for 10 random vertices on a sphere of radius 1, the circumscribed
  // sphere is that sphere (up to the rare grain whose vertices leave the centre outside their hull),
  // while 2 max |v - centroid| is larger because the centroid is off centre.
  double sum_ratio = 0.0;
  int n = 0;
  for (std::uint64_t seed = 1; seed <= 50; ++seed) {
    const HullResult h = random_grain(10, seed, Vec3(1, 1, 1));
    if (h.status != GeometryStatus::kOk) continue;
    const GrainMeasures g = measure_grain(h.polyhedron);
    EXPECT_LE(g.circumscribed_diameter, 2.0 + 1e-12);
    EXPECT_LE(g.circumscribed_diameter, g.centroid_diameter + 1e-12);
    sum_ratio += g.centroid_diameter / g.circumscribed_diameter;
    ++n;
  }
  ASSERT_GT(n, 40);
  EXPECT_GT(sum_ratio / n, 1.05);  // measured 1.1x (see the case comment in strength_scaling.cpp)
}

}  // namespace
}  // namespace crush
