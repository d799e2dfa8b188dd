#include "solver/geometry/plane_split.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "geometry/test_shapes.h"
#include "solver/common/rng.h"
#include "solver/geometry/hull.h"
#include "solver/geometry/mass_properties.h"
#include "solver/geometry/random_grain.h"

namespace crush {
namespace {

// Independent cut area: intersect every edge with the plane, project to 2-D, take the convex hull by
// Andrew's monotone chain and the shoelace area. Shares no code with split_by_plane.
double independent_cut_area(const ConvexPolyhedron& p, const Vec3& n, const Vec3& q) {
  std::vector<Vec3> pts;
  for (const auto& e : p.edges()) {
    const double da = n.dot(p.vertex(e[0]) - q), db = n.dot(p.vertex(e[1]) - q);
    if ((da < 0) != (db < 0)) pts.push_back(p.vertex(e[0]) + da / (da - db) * (p.vertex(e[1]) - p.vertex(e[0])));
  }
  Vec3 u = n.unitOrthogonal(), w = n.cross(u);
  std::vector<std::pair<double, double>> xy;
  for (const Vec3& x : pts) xy.emplace_back(u.dot(x - q), w.dot(x - q));
  std::sort(xy.begin(), xy.end());
  auto cross = [](auto o, auto a, auto b) {
    return (a.first - o.first) * (b.second - o.second) - (a.second - o.second) * (b.first - o.first);
  };
  std::vector<std::pair<double, double>> h(2 * xy.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < xy.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], xy[i]) <= 0) --k;
    h[k++] = xy[i];
  }
  for (std::size_t i = xy.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], xy[i - 1]) <= 0) --k;
    h[k++] = xy[i - 1];
  }
  h.resize(k > 0 ? k - 1 : 0);
  double area = 0.0;
  for (std::size_t i = 0; i < h.size(); ++i) {
    const auto& a = h[i];
    const auto& b = h[(i + 1) % h.size()];
    area += a.first * b.second - a.second * b.first;
  }
  return 0.5 * std::abs(area);
}

void expect_closed_convex(const ConvexPolyhedron& p) {
  EXPECT_EQ(p.vertex_count() - p.edge_count() + p.face_count(), 2);
  const double scale = 2.0 * p.max_distance_from(p.vertex(0));
  for (int f = 0; f < p.face_count(); ++f)
    for (const Vec3& v : p.vertices()) EXPECT_LE(p.face_normal(f).dot(v) - p.face_offset(f), 1e-12 * scale);
}

TEST(PlaneSplit, ThousandRandomGrainsConserveVolumeAndMoments) {
  // Issue requirement: volumes and first moments of the parts add up to the parent's to 1e-12 relative,
  // both parts closed and convex, the cut area equal to an independent computation.
  Rng rng(2024);
  int checked = 0;
  for (int i = 0; i < 1000; ++i) {
    const int nv = 8 + static_cast<int>(rng.below(60));
    const auto g = random_grain(rng, nv, {1.0, 0.9, 0.85});
    ASSERT_EQ(g.status, GeometryStatus::kOk);
    const auto parent = compute_mass_properties(g.polyhedron);
    const Vec3 n = rng.unit_vector();
    const auto s = split_by_plane(g.polyhedron, n, parent.centroid);
    ASSERT_EQ(s.status, SplitStatus::kOk) << "grain " << i << ": " << to_string(s.status);
    const auto lo = compute_mass_properties(s.below), hi = compute_mass_properties(s.above);
    EXPECT_NEAR(lo.volume + hi.volume, parent.volume, 1e-12 * parent.volume);
    const Vec3 moment = lo.volume * lo.centroid + hi.volume * hi.centroid;
    EXPECT_NEAR((moment - parent.volume * parent.centroid).norm(), 0.0, 1e-12 * parent.volume);
    expect_closed_convex(s.below);
    expect_closed_convex(s.above);
    // Each part lies on its side of the plane.
    for (const Vec3& v : s.below.vertices()) EXPECT_LE(n.dot(v - parent.centroid), 1e-12);
    for (const Vec3& v : s.above.vertices()) EXPECT_GE(n.dot(v - parent.centroid), -1e-12);
    EXPECT_NEAR(s.cut_area, independent_cut_area(g.polyhedron, n, parent.centroid), 1e-12 * s.cut_area);
    // The cut polygon is counter-clockwise seen along +normal.
    EXPECT_GT(polygon_vector_area(s.cut_polygon).dot(n), 0.0);
    ++checked;
  }
  EXPECT_EQ(checked, 1000);
}

TEST(PlaneSplit, CubeThroughCentre) {
  const auto cube = test::make_box(0.5, 0.5, 0.5);
  const auto s = split_by_plane(cube, {0, 0, 1}, {0, 0, 0.25});
  ASSERT_EQ(s.status, SplitStatus::kOk);
  EXPECT_NEAR(compute_mass_properties(s.below).volume, 0.75, 1e-15);
  EXPECT_NEAR(compute_mass_properties(s.above).volume, 0.25, 1e-15);
  EXPECT_NEAR(s.cut_area, 1.0, 1e-15);
  EXPECT_EQ(s.cut_polygon.size(), 4u);
  // Diagonal cut through two opposite edges: a rectangle of area sqrt(2).
  const auto d = split_by_plane(cube, {1, 1, 0}, {0, 0, 0});
  ASSERT_EQ(d.status, SplitStatus::kOk);
  EXPECT_NEAR(d.cut_area, std::sqrt(2.0), 1e-14);
  EXPECT_EQ(s.below.face_count(), 6);
  EXPECT_EQ(d.below.face_count(), 5);  // a triangular prism
}

TEST(PlaneSplit, PlaneThroughVertices) {
  // Through the cube's centre and two opposite corners' diagonal plane x = y: vertices lie on the plane
  // and are shared by both parts.
  const auto cube = test::make_box(0.5, 0.5, 0.5);
  const auto s = split_by_plane(cube, {1, -1, 0}, {0, 0, 0});
  ASSERT_EQ(s.status, SplitStatus::kOk);
  EXPECT_EQ(s.below.vertex_count(), 6);
  EXPECT_EQ(s.above.vertex_count(), 6);
  EXPECT_NEAR(compute_mass_properties(s.below).volume, 0.5, 1e-15);
  // Through a single vertex of a tetrahedron and the opposite edge's midpoint.
  const auto t = test::make_corner_tetrahedron(1, 1, 1);
  const auto st = split_by_plane(t, {1, -1, 0}, {0, 0, 0});
  ASSERT_EQ(st.status, SplitStatus::kOk);
  EXPECT_NEAR(compute_mass_properties(st.below).volume + compute_mass_properties(st.above).volume, 1.0 / 6.0, 1e-15);
  EXPECT_EQ(st.below.vertex_count(), 4);  // two tetrahedra
}

TEST(PlaneSplit, PlaneAlongAFaceOrOutsideMisses) {
  const auto cube = test::make_box(0.5, 0.5, 0.5);
  EXPECT_EQ(split_by_plane(cube, {0, 0, 1}, {0, 0, 0.5}).status, SplitStatus::kPlaneMissesBody);
  EXPECT_EQ(split_by_plane(cube, {0, 0, 1}, {0, 0, -0.5}).status, SplitStatus::kPlaneMissesBody);
  EXPECT_EQ(split_by_plane(cube, {0, 0, 1}, {0, 0, 3.0}).status, SplitStatus::kPlaneMissesBody);
  // Within the on-plane tolerance of a face: still a miss, not a zero-volume sliver.
  EXPECT_EQ(split_by_plane(cube, {0, 0, 1}, {0, 0, 0.5 - 1e-13}).status, SplitStatus::kPlaneMissesBody);
}

TEST(PlaneSplit, InvalidPlane) {
  const auto cube = test::make_box(0.5, 0.5, 0.5);
  EXPECT_EQ(split_by_plane(cube, {0, 0, 0}, {0, 0, 0}).status, SplitStatus::kInvalidPlane);
  EXPECT_EQ(split_by_plane(cube, {NAN, 0, 1}, {0, 0, 0}).status, SplitStatus::kInvalidPlane);
  EXPECT_EQ(split_by_plane(cube, {0, 0, 1}, {0, INFINITY, 0}).status, SplitStatus::kInvalidPlane);
  EXPECT_EQ(split_by_plane(cube, {0, 0, 1}, {0, 0, 0}, -1.0).status, SplitStatus::kInvalidPlane);
}

TEST(PlaneSplit, MinimumVolumeRefusal) {
  const auto cube = test::make_box(0.5, 0.5, 0.5);
  const auto s = split_by_plane(cube, {0, 0, 1}, {0, 0, 0.49}, 0.05);
  EXPECT_EQ(s.status, SplitStatus::kPartBelowMinVolume);
  EXPECT_EQ(split_by_plane(cube, {0, 0, 1}, {0, 0, 0.4}, 0.05).status, SplitStatus::kOk);
}

TEST(PlaneSplit, TetrahedronAndThinSliver) {
  const auto t = test::make_corner_tetrahedron(1, 2, 3);
  const auto st = split_by_plane(t, {1, 1, 1}, compute_mass_properties(t).centroid);
  ASSERT_EQ(st.status, SplitStatus::kOk);
  expect_closed_convex(st.below);
  expect_closed_convex(st.above);
  // A 1e-6-thin sliver: cut across (fine) and cut along its thin direction (fine, or a named refusal).
  const auto sliver = test::make_box(0.5, 0.5, 0.5e-6);
  const auto across = split_by_plane(sliver, {1, 0.3, 0}, {0, 0, 0});
  ASSERT_EQ(across.status, SplitStatus::kOk);
  EXPECT_NEAR(compute_mass_properties(across.below).volume + compute_mass_properties(across.above).volume, 1e-6,
              1e-18);
  const auto along = split_by_plane(sliver, {0, 0, 1}, {0, 0, 0});
  EXPECT_TRUE(along.status == SplitStatus::kOk || along.status == SplitStatus::kDegenerateHull ||
              along.status == SplitStatus::kPlaneMissesBody)
      << to_string(along.status);
  const auto tilted = split_by_plane(sliver, {1e-3, 0, 1}, {0, 0, 0});
  EXPECT_TRUE(tilted.status == SplitStatus::kOk || tilted.status == SplitStatus::kDegenerateHull)
      << to_string(tilted.status);
}

TEST(PlaneSplit, NearCoplanarPointSetsGiveNamedStatus) {
  Rng rng(9);
  for (int i = 0; i < 50; ++i) {
    std::vector<Vec3> pts;
    for (int k = 0; k < 20; ++k) pts.emplace_back(rng.uniform(-1, 1), rng.uniform(-1, 1), 1e-11 * rng.uniform(-1, 1));
    EXPECT_EQ(convex_hull(pts).status, GeometryStatus::kCoplanar);
  }
}

TEST(PlaneSplit, Deterministic) {
  const auto g = random_grain(40, 77, {1.0, 0.9, 0.85});
  const auto a = split_by_plane(g.polyhedron, {0.3, -0.2, 0.9}, {0.01, 0.02, 0.0});
  const auto b = split_by_plane(g.polyhedron, {0.3, -0.2, 0.9}, {0.01, 0.02, 0.0});
  ASSERT_EQ(a.status, SplitStatus::kOk);
  EXPECT_EQ(a.below.vertices(), b.below.vertices());
  EXPECT_EQ(a.above.face_lists(), b.above.face_lists());
  EXPECT_EQ(a.cut_area, b.cut_area);
}

}  // namespace
}  // namespace crush
