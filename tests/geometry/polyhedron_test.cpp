#include "solver/geometry/polyhedron.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "geometry/test_shapes.h"

namespace crush {
namespace {

TEST(Polyhedron, CubeTopology) {
  const auto c = test::make_box(1, 1, 1);
  EXPECT_EQ(c.vertex_count(), 8);
  EXPECT_EQ(c.face_count(), 6);
  EXPECT_EQ(c.edge_count(), 12);
  for (int v = 0; v < 8; ++v) EXPECT_EQ(c.neighbors(v).size(), 3);
  for (int e = 0; e < c.edge_count(); ++e) {
    const auto f = c.edge_faces(e);
    EXPECT_NE(f[0], f[1]);
    EXPECT_NEAR(c.face_normal(f[0]).dot(c.face_normal(f[1])), 0.0, 1e-15);  // adjacent cube faces are orthogonal
  }
  EXPECT_EQ(c.support_index({1, 1, 1}), 6);
  EXPECT_EQ(c.face_normal(1), Vec3(0, 0, 1));
  EXPECT_DOUBLE_EQ(c.face_offset(1), 1.0);
}

// The one box builder: its faces are the six axis planes at the half-extents, and it refuses a flat box.
TEST(Polyhedron, MakeBox) {
  const ConvexPolyhedron b = make_box(Vec3(0.5, 1.0, 1.5));
  ASSERT_EQ(b.vertex_count(), 8);
  ASSERT_EQ(b.face_count(), 6);
  for (int f = 0; f < 6; ++f) {
    const Vec3 n = b.face_normal(f);
    int axis = 0;
    n.cwiseAbs().maxCoeff(&axis);
    EXPECT_EQ(n.cwiseAbs().sum(), 1.0) << f;  // exactly axis-aligned
    EXPECT_EQ(b.face_offset(f), Vec3(0.5, 1.0, 1.5)[axis]) << f;
  }
  for (const Vec3& v : b.vertices()) EXPECT_EQ(v.cwiseAbs(), Vec3(0.5, 1.0, 1.5));
  EXPECT_EQ(make_box(Vec3(0.5, 0.0, 1.5)).vertex_count(), 0);
  EXPECT_EQ(make_box(Vec3(-1.0, 1.0, 1.0)).vertex_count(), 0);
  EXPECT_EQ(make_box(Vec3(std::nan(""), 1.0, 1.0)).vertex_count(), 0);
}

TEST(Polyhedron, RejectsOpenWrongWoundAndNonConvex) {
  std::vector<Vec3> v = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  ConvexPolyhedron p;
  // Missing a face: not closed.
  EXPECT_EQ(ConvexPolyhedron::from_faces(v, {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}}, p), GeometryStatus::kTooFewPoints);
  EXPECT_EQ(ConvexPolyhedron::from_faces(v, {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 3, 2}}, p),
            GeometryStatus::kNotClosed);  // one face wound the wrong way
  // All faces inverted: closed, but inward.
  EXPECT_EQ(ConvexPolyhedron::from_faces(v, {{0, 1, 2}, {0, 3, 1}, {0, 2, 3}, {1, 3, 2}}, p),
            GeometryStatus::kNotOutward);
  // Out-of-range index and NaN.
  EXPECT_EQ(ConvexPolyhedron::from_faces(v, {{0, 2, 9}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}}, p),
            GeometryStatus::kInvalidInput);
  auto bad = v;
  bad[1].x() = NAN;
  EXPECT_EQ(ConvexPolyhedron::from_faces(bad, {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}}, p),
            GeometryStatus::kInvalidInput);
  // A non-convex closed shape: a cube whose top-face centre is pushed in (top split into 4 triangles).
  std::vector<Vec3> cv = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1}, {-1, -1, 1},
                          {1, -1, 1},   {1, 1, 1},   {-1, 1, 1}, {0, 0, 0.5}};
  std::vector<std::vector<int>> cf = {{0, 3, 2, 1}, {0, 1, 5, 4}, {2, 3, 7, 6}, {1, 2, 6, 5}, {0, 4, 7, 3},
                                      {4, 5, 8},    {5, 6, 8},    {6, 7, 8},    {7, 4, 8}};
  EXPECT_EQ(ConvexPolyhedron::from_faces(cv, cf, p), GeometryStatus::kNotConvex);
  EXPECT_EQ(p.vertex_count(), 0);  // left unchanged on failure
}

TEST(Polyhedron, TransformedMovesPlanes) {
  const auto c = test::make_box(1, 1, 1);
  Pose pose;
  pose.rotation = Quat(Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()));
  pose.translation = Vec3(5, -2, 7);
  const auto m = c.transformed(pose);
  for (int f = 0; f < m.face_count(); ++f)
    for (int v : m.face(f)) EXPECT_NEAR(m.face_normal(f).dot(m.vertex(v)), m.face_offset(f), 1e-13);
}

TEST(Polyhedron, OriginRadiusKeptFromConstruction) {
  // A box of half-extents (1, 2, 3): every corner is at sqrt(14) from the origin, exactly 14 squared.
  const auto c = test::make_box(1, 2, 3);
  EXPECT_EQ(c.origin_radius_squared(), 14.0);
  // Moved: the largest |v|^2 of the moved vertices, the same bits as a scan of them.
  Pose p;
  p.rotation = Quat(Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()));
  p.translation = Vec3(5, -1, 2);
  const ConvexPolyhedron m = c.transformed(p);
  double scan = 0.0;
  for (const Vec3& v : m.vertices()) scan = std::max(scan, v.squaredNorm());
  EXPECT_EQ(m.origin_radius_squared(), scan);
  EXPECT_GT(m.origin_radius_squared(), c.origin_radius_squared());
  // Default-constructed (no vertices): zero.
  EXPECT_EQ(ConvexPolyhedron().origin_radius_squared(), 0.0);
}

TEST(Polyhedron, StatusNames) {
  EXPECT_STREQ(to_string(GeometryStatus::kCoplanar), "coplanar");
  EXPECT_STREQ(to_string(GeometryStatus::kNotClosed), "not_closed");
}

}  // namespace
}  // namespace crush

namespace crush {
namespace {

// adopt_face_planes: planes a hair off (rotation round-off) are taken exactly; wrong sizes, NaN and
// planes of another shape are refused and leave the shape unchanged.
TEST(AdoptFacePlanes, TakesNearbyPlanesAndRefusesOthers) {
  std::vector<Vec3> v = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1}, {-1, -1, 1}, {1, -1, 1}, {1, 1, 1}, {-1, 1, 1}};
  std::vector<std::vector<int>> f = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {2, 3, 7, 6}, {1, 2, 6, 5}, {0, 4, 7, 3}};
  ConvexPolyhedron p;
  ASSERT_EQ(ConvexPolyhedron::from_faces(v, f, p), GeometryStatus::kOk);
  std::vector<Vec3> n;
  std::vector<double> o;
  for (int i = 0; i < p.face_count(); ++i) {
    n.push_back(p.face_normal(i) + Vec3(1e-15, -1e-15, 0.0));
    o.push_back(p.face_offset(i) * (1.0 + 1e-15));
  }
  ConvexPolyhedron q = p;
  ASSERT_EQ(q.adopt_face_planes(n, o), GeometryStatus::kOk);
  for (int i = 0; i < q.face_count(); ++i) {
    EXPECT_EQ(q.face_normal(i), n[static_cast<std::size_t>(i)]);
    EXPECT_EQ(q.face_offset(i), o[static_cast<std::size_t>(i)]);
  }
  ConvexPolyhedron r = p;
  std::vector<Vec3> far = n;
  far[2] = Vec3(0, 0, 1);  // another face's normal
  EXPECT_EQ(r.adopt_face_planes(far, o), GeometryStatus::kInvalidInput);
  EXPECT_EQ(r.adopt_face_planes(std::vector<Vec3>(n.begin(), n.end() - 1), o), GeometryStatus::kInvalidInput);
  std::vector<double> bad = o;
  bad[0] = std::nan("");
  EXPECT_EQ(r.adopt_face_planes(n, bad), GeometryStatus::kInvalidInput);
  for (int i = 0; i < r.face_count(); ++i) EXPECT_EQ(r.face_normal(i), p.face_normal(i));
}

}  // namespace
}  // namespace crush
