#include "solver/geometry/random_grain.h"

#include <cmath>
#include <cstring>

#include <gtest/gtest.h>

#include "solver/common/constants.h"
#include "solver/geometry/mass_properties.h"

namespace crush {
namespace {

// Surface area of the ellipsoid part where pred(x) holds, by a fine midpoint quadrature over the
// (theta, phi) parametrisation with the exact area element |r_theta x r_phi|. Independent of the sampler.
template <class Pred>
double ellipsoid_area(const Vec3& h, Pred pred, int n = 1500) {
  double area = 0.0;
  const double dt = kPi / n, dp = 2.0 * kPi / n;
  for (int i = 0; i < n; ++i) {
    const double t = (i + 0.5) * dt;
    for (int j = 0; j < n; ++j) {
      const double p = (j + 0.5) * dp;
      const Vec3 x(h.x() * std::sin(t) * std::cos(p), h.y() * std::sin(t) * std::sin(p), h.z() * std::cos(t));
      if (!pred(x)) continue;
      const Vec3 rt(h.x() * std::cos(t) * std::cos(p), h.y() * std::cos(t) * std::sin(p), -h.z() * std::sin(t));
      const Vec3 rp(-h.x() * std::sin(t) * std::sin(p), h.y() * std::sin(t) * std::cos(p), 0.0);
      area += rt.cross(rp).norm() * dt * dp;
    }
  }
  return area;
}

struct Region {
  const char* name;
  Vec3 half_axes;
  int axis;
  double threshold;  // region: x[axis] > threshold * half_axes[axis]
};

class AreaUniform : public ::testing::TestWithParam<Region> {};

TEST_P(AreaUniform, FractionInRegionMatchesArea) {
  const Region r = GetParam();
  auto in_region = [&](const Vec3& x) { return x[r.axis] > r.threshold * r.half_axes[r.axis]; };
  const double p = ellipsoid_area(r.half_axes, in_region) / ellipsoid_area(r.half_axes, [](const Vec3&) { return true; });
  Rng rng(12345);
  const int n = 200000;
  const auto pts = sample_ellipsoid_surface(rng, n, r.half_axes);
  ASSERT_EQ(static_cast<int>(pts.size()), n);
  int hits = 0;
  for (const Vec3& x : pts) {
    // On the surface (to rounding).
    const double s = std::pow(x.x() / r.half_axes.x(), 2) + std::pow(x.y() / r.half_axes.y(), 2) +
                     std::pow(x.z() / r.half_axes.z(), 2);
    ASSERT_NEAR(s, 1.0, 1e-12);
    hits += in_region(x);
  }
  const double f = static_cast<double>(hits) / n;
  // Binomial standard error; 4.5 sigma keeps the false-failure rate below 1e-5 for this fixed seed
  // (the seed is fixed, so the test is deterministic: the bound says how surprising a failure is).
  const double se = std::sqrt(p * (1.0 - p) / n);
  EXPECT_NEAR(f, p, 4.5 * se) << r.name << ": area fraction " << p;

  // The same count without the area correction (sphere points mapped onto the ellipsoid) must be
  // detectably wrong on these strongly non-spherical shapes: the test can fail.
  Rng rng2(12345);
  int naive_hits = 0;
  for (int i = 0; i < n; ++i) {
    const Vec3 u = rng2.unit_vector();
    naive_hits += in_region(u.cwiseProduct(r.half_axes));
  }
  EXPECT_GT(std::abs(static_cast<double>(naive_hits) / n - p), 6.0 * se) << "naive sampler not distinguishable";
}

INSTANTIATE_TEST_SUITE_P(Ellipsoids, AreaUniform,
                         ::testing::Values(Region{"oblate_cap_z", {1.0, 1.0, 0.3}, 2, 0.6},
                                           Region{"prolate_cap_x", {1.0, 0.35, 0.35}, 0, 0.8},
                                           Region{"triaxial_band_y", {1.0, 0.5, 0.25}, 1, 0.5}),
                         [](const ::testing::TestParamInfo<Region>& param_info) { return std::string(param_info.param.name); });

TEST(AreaUniform, PaperEllipsoidCapFraction) {
  // The paper's ellipsoid (1, 0.9, 0.85): mild, but the sampler must still be right there.
  const Vec3 h(1.0, 0.9, 0.85);
  auto in_region = [&](const Vec3& x) { return x.z() > 0.5 * h.z(); };
  const double p = ellipsoid_area(h, in_region) / ellipsoid_area(h, [](const Vec3&) { return true; });
  Rng rng(7);
  const int n = 200000;
  int hits = 0;
  for (const Vec3& x : sample_ellipsoid_surface(rng, n, h)) hits += in_region(x);
  EXPECT_NEAR(static_cast<double>(hits) / n, p, 4.5 * std::sqrt(p * (1 - p) / n));
}

TEST(RandomGrain, SameSeedSameBits) {
  const auto a = random_grain(30, 42, {1.0, 0.9, 0.85});
  const auto b = random_grain(30, 42, {1.0, 0.9, 0.85});
  ASSERT_EQ(a.status, GeometryStatus::kOk);
  ASSERT_EQ(a.polyhedron.vertex_count(), b.polyhedron.vertex_count());
  EXPECT_EQ(0, std::memcmp(a.polyhedron.vertices().data(), b.polyhedron.vertices().data(),
                           sizeof(Vec3) * static_cast<std::size_t>(a.polyhedron.vertex_count())));
  EXPECT_EQ(a.polyhedron.face_lists(), b.polyhedron.face_lists());
  const auto c = random_grain(30, 43, {1.0, 0.9, 0.85});
  EXPECT_NE(a.polyhedron.vertex(0), c.polyhedron.vertex(0));
}

TEST(RandomGrain, PinnedFirstSample) {
  // The generator uses only the raw mt19937_64 output, +, *, / and sqrt: these exact bits must come out
  // on every platform. A change here changes every scene's grains: it must be deliberate.
  Rng rng(1);
  const auto pts = sample_ellipsoid_surface(rng, 2, {1.0, 0.9, 0.85});
  std::uint64_t bits[3];
  std::memcpy(bits, pts[0].data(), sizeof(bits));
  EXPECT_EQ(bits[0], 0xbfaaf597ae68b523ULL) << std::hexfloat << pts[0].x();
  EXPECT_EQ(bits[1], 0xbfddc70a51ae9827ULL) << std::hexfloat << pts[0].y();
  EXPECT_EQ(bits[2], 0xbfe73d3bf1a09475ULL) << std::hexfloat << pts[0].z();
}

TEST(RandomGrain, HullHasAllPointsOnConvexSurface) {
  // Points on a strictly convex surface are all hull vertices.
  for (int n : {8, 30, 100}) {
    const auto g = random_grain(n, 3, {1.0, 0.9, 0.85});
    ASSERT_EQ(g.status, GeometryStatus::kOk) << n;
    EXPECT_EQ(g.polyhedron.vertex_count(), n);
    EXPECT_EQ(g.polyhedron.vertex_count() - g.polyhedron.edge_count() + g.polyhedron.face_count(), 2);
  }
}

TEST(RandomGrain, BadInput) {
  EXPECT_EQ(random_grain(3, 1, {1, 1, 1}).status, GeometryStatus::kTooFewPoints);
  EXPECT_EQ(random_grain(30, 1, {1, -1, 1}).status, GeometryStatus::kInvalidInput);
  EXPECT_EQ(random_grain(30, 1, {1, NAN, 1}).status, GeometryStatus::kInvalidInput);
  EXPECT_EQ(random_grain(30, 1, {0, 1, 1}).status, GeometryStatus::kInvalidInput);
}

}  // namespace
}  // namespace crush
