#include "solver/geometry/hull.h"

#include <cmath>

#include <gtest/gtest.h>

#include "solver/common/rng.h"
#include "solver/geometry/mass_properties.h"

namespace crush {
namespace {

std::vector<Vec3> cube_corners(double s) {
  std::vector<Vec3> v;
  for (int i = 0; i < 8; ++i) v.emplace_back((i & 1) ? s : 0.0, (i & 2) ? s : 0.0, (i & 4) ? s : 0.0);
  return v;
}

TEST(Hull, CubeHasSixQuadFaces) {
  auto pts = cube_corners(2.0);
  pts.emplace_back(1.0, 1.0, 1.0);  // interior point is not a vertex
  pts.emplace_back(1.0, 1.0, 0.0);  // a point inside a face is not a vertex either
  const auto h = convex_hull(pts);
  ASSERT_EQ(h.status, GeometryStatus::kOk);
  EXPECT_EQ(h.polyhedron.vertex_count(), 8);
  EXPECT_EQ(h.polyhedron.face_count(), 6);
  EXPECT_EQ(h.polyhedron.edge_count(), 12);
  for (int f = 0; f < 6; ++f) EXPECT_EQ(h.polyhedron.face(f).size(), 4);
  EXPECT_NEAR(compute_mass_properties(h.polyhedron).volume, 8.0, 1e-12);
}

TEST(Hull, FacesAreOutwardAndVerticesInside) {
  Rng rng(5);
  std::vector<Vec3> pts;
  for (int i = 0; i < 200; ++i) pts.emplace_back(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
  const auto h = convex_hull(pts);
  ASSERT_EQ(h.status, GeometryStatus::kOk);
  const auto& p = h.polyhedron;
  for (int f = 0; f < p.face_count(); ++f)
    for (const Vec3& x : pts) EXPECT_LE(p.face_normal(f).dot(x) - p.face_offset(f), 1e-12);
  EXPECT_EQ(p.vertex_count() - p.edge_count() + p.face_count(), 2);
}

TEST(Hull, TooFewPoints) {
  EXPECT_EQ(convex_hull({}).status, GeometryStatus::kTooFewPoints);
  EXPECT_EQ(convex_hull({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}).status, GeometryStatus::kTooFewPoints);
  EXPECT_EQ(convex_hull({{1, 1, 1}, {1, 1, 1}, {1, 1, 1}, {1, 1, 1}}).status, GeometryStatus::kTooFewPoints);
}

TEST(Hull, CoplanarAndCollinear) {
  std::vector<Vec3> plane;
  for (int i = 0; i < 10; ++i) plane.emplace_back(i, i * i % 7, 0.0);
  EXPECT_EQ(convex_hull(plane).status, GeometryStatus::kCoplanar);
  std::vector<Vec3> line;
  for (int i = 0; i < 10; ++i) line.emplace_back(i, 2 * i, 3 * i);
  EXPECT_EQ(convex_hull(line).status, GeometryStatus::kCoplanar);
  // Nearly coplanar: 1e-12 out of plane on a unit-size set.
  auto near = plane;
  near[3].z() = 1e-12;
  EXPECT_EQ(convex_hull(near).status, GeometryStatus::kCoplanar);
}

TEST(Hull, NonFiniteInput) {
  EXPECT_EQ(convex_hull({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, NAN}}).status, GeometryStatus::kInvalidInput);
  EXPECT_EQ(convex_hull({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, INFINITY}}).status, GeometryStatus::kInvalidInput);
}

TEST(Hull, ThinButSolidSetIsAccepted) {
  // A 1e-6-thin slab (well above the coplanar ratio) is a valid solid with a named, not crashing, outcome.
  std::vector<Vec3> pts = cube_corners(1.0);
  for (auto& x : pts) x.z() *= 1e-6;
  const auto h = convex_hull(pts);
  ASSERT_EQ(h.status, GeometryStatus::kOk);
  EXPECT_NEAR(compute_mass_properties(h.polyhedron).volume, 1e-6, 1e-18);
}

}  // namespace
}  // namespace crush
