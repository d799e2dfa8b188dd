#include "solver/contact/wall_contact.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "solver/geometry/random_grain.h"

namespace crush {
namespace {

ConvexPolyhedron cube(double h) {
  std::vector<Vec3> v = {{-h, -h, -h}, {h, -h, -h}, {h, h, -h}, {-h, h, -h}, {-h, -h, h}, {h, -h, h}, {h, h, h}, {-h, h, h}};
  std::vector<std::vector<int>> f = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {2, 3, 7, 6}, {1, 2, 6, 5}, {0, 4, 7, 3}};
  ConvexPolyhedron p;
  EXPECT_EQ(ConvexPolyhedron::from_faces(v, f, p), GeometryStatus::kOk);
  return p;
}

Pose pose(const Vec3& t, const Quat& q = Quat::Identity()) {
  Pose p;
  p.rotation = q;
  p.translation = t;
  return p;
}

TEST(PlaneWall, CubeRestingOnPlaneGivesFourPoints) {
  const ConvexPolyhedron c = cube(0.5);
  const double depth = 1e-3;
  const ContactResult r = plane_wall_contact(c, pose(Vec3(0.2, -0.3, 0.5 - depth)), PlaneWall{});
  ASSERT_EQ(r.status, ContactStatus::kOk);
  EXPECT_EQ(r.type, ContactType::kArea);
  ASSERT_EQ(r.point_count, 4);
  EXPECT_NEAR(r.gap, -depth, 1e-15);
  EXPECT_EQ(r.normal, Vec3::UnitZ());
  for (int k = 0; k < 4; ++k) {
    const ContactPoint& p = r.points[static_cast<std::size_t>(k)];
    EXPECT_NEAR(p.gap, -depth, 1e-15);
    EXPECT_NEAR(p.position.z(), -0.5 * depth, 1e-15);   // midway between the vertex and the plane
    EXPECT_NEAR(std::fabs(p.position.x() - 0.2), 0.5, 1e-15);
    EXPECT_NEAR(std::fabs(p.position.y() + 0.3), 0.5, 1e-15);
  }
}

TEST(PlaneWall, TiltedCubeGivesOnePointAndMarginAddsNeighbours) {
  const ConvexPolyhedron c = cube(0.5);
  // Rotated so that one corner points down: the lowest vertex at distance sqrt(3)/2 below the centre.
  const Quat q = Quat::FromTwoVectors(Vec3(-1, -1, -1).normalized(), -Vec3::UnitZ());
  const double lowest = std::sqrt(3.0) / 2.0;
  const ContactResult r = plane_wall_contact(c, pose(Vec3(0, 0, lowest - 0.01), q), PlaneWall{});
  ASSERT_EQ(r.status, ContactStatus::kOk);
  EXPECT_EQ(r.type, ContactType::kPoint);
  ASSERT_EQ(r.point_count, 1);
  EXPECT_NEAR(r.gap, -0.01, 1e-14);
  EXPECT_NEAR(r.points[0].position.z(), -0.005, 1e-14);
  // The three next vertices are 1/sqrt(3) higher: a margin of 0.6 reports them with positive gap.
  WallContactOptions opt;
  opt.margin = 0.6;
  const ContactResult m = plane_wall_contact(c, pose(Vec3(0, 0, lowest - 0.01), q), PlaneWall{}, opt);
  EXPECT_EQ(m.type, ContactType::kPoint);
  ASSERT_EQ(m.point_count, 4);
  int positive = 0;
  for (int k = 0; k < 4; ++k) {
    if (m.points[static_cast<std::size_t>(k)].gap > 0.0) {
      ++positive;
      EXPECT_NEAR(m.points[static_cast<std::size_t>(k)].gap, 1.0 / std::sqrt(3.0) - 0.01, 1e-14);
    }
  }
  EXPECT_EQ(positive, 3);
}

TEST(PlaneWall, EdgeOnPlaneIsALineAndTopPlateNormalPointsDown) {
  const ConvexPolyhedron c = cube(0.5);
  const Quat q(Eigen::AngleAxisd(M_PI / 4, Vec3::UnitX()));
  // Top plate at z = 2 with its normal into the domain (down).
  const double h = std::sqrt(0.5);
  const ContactResult r = plane_wall_contact(c, pose(Vec3(0, 0, 2.0 - h + 0.002), q), PlaneWall{Vec3(0, 0, 2), -Vec3::UnitZ()});
  ASSERT_EQ(r.status, ContactStatus::kOk);
  EXPECT_EQ(r.type, ContactType::kLine);
  EXPECT_EQ(r.point_count, 2);
  EXPECT_NEAR(r.gap, -0.002, 1e-14);
  EXPECT_EQ(r.normal, -Vec3::UnitZ());
}

TEST(PlaneWall, SeparatedBeyondMarginGivesNoPointsButTheGap) {
  const ConvexPolyhedron c = cube(0.5);
  const ContactResult r = plane_wall_contact(c, pose(Vec3(0, 0, 0.75)), PlaneWall{});
  EXPECT_EQ(r.status, ContactStatus::kOk);
  EXPECT_EQ(r.type, ContactType::kNone);
  EXPECT_EQ(r.point_count, 0);
  EXPECT_NEAR(r.gap, 0.25, 1e-15);
}

TEST(PlaneWall, FarFromOriginKeepsSmallGaps) {
  const ConvexPolyhedron c = cube(0.5);
  const Vec3 far(2e4, -2e4, 2e4);
  const ContactResult r = plane_wall_contact(c, pose(far + Vec3(0, 0, 0.5 - 1e-6)), PlaneWall{far, Vec3::UnitZ()});
  ASSERT_EQ(r.point_count, 4);
  EXPECT_NEAR(r.gap, -1e-6, 1e-11);   // inputs at 2e4 carry 4e-12 of representation error
}

TEST(PlaneWall, BadInput) {
  const ConvexPolyhedron c = cube(0.5);
  Pose bad = pose(Vec3(0, 0, std::numeric_limits<double>::quiet_NaN()));
  EXPECT_EQ(plane_wall_contact(c, bad, PlaneWall{}).status, ContactStatus::kInvalidInput);
  EXPECT_EQ(plane_wall_contact(c, Pose(), PlaneWall{Vec3::Zero(), Vec3::Zero()}).status, ContactStatus::kInvalidInput);
  WallContactOptions opt;
  opt.margin = -1.0;
  EXPECT_EQ(plane_wall_contact(c, Pose(), PlaneWall{}, opt).status, ContactStatus::kInvalidInput);
  EXPECT_EQ(plane_wall_contact(ConvexPolyhedron(), Pose(), PlaneWall{}).status, ContactStatus::kDegenerate);
}

TEST(CylinderWall, CubeTouchingTheWallGivesRadialNormalAndGaps) {
  const ConvexPolyhedron c = cube(0.5);
  const double R = 3.0;
  // Centre at radius R - 0.5 + depth along x: the face x = +0.5 is pushed into the wall; only its
  // corners at y = +-0.5 lie at radius sqrt(x^2 + 0.25) > x, so the corners are deepest.
  const double x = R - 0.5 - 0.01;
  const Vec3 axis(1.0, 2.0, 0.0);
  const ContactResult r = cylinder_wall_contact(c, pose(axis + Vec3(x, 0, 5.0)), CylinderWall{axis, R});
  ASSERT_EQ(r.status, ContactStatus::kOk);
  const double rho = std::hypot(x + 0.5, 0.5);
  EXPECT_NEAR(r.gap, R - rho, 1e-14);
  EXPECT_EQ(r.type, ContactType::kArea);   // four corners (two heights x two sides) equally deep
  EXPECT_EQ(r.point_count, 4);
  EXPECT_LT(r.normal.x(), 0.0);            // inward
  EXPECT_NEAR(r.normal.z(), 0.0, 0.0);
  EXPECT_NEAR(r.normal.norm(), 1.0, 1e-15);
  for (int k = 0; k < r.point_count; ++k) {
    const ContactPoint& p = r.points[static_cast<std::size_t>(k)];
    EXPECT_NEAR(p.gap, R - rho, 1e-14);
    // Midway between the vertex (radius rho) and the wall (radius R) along the radial line.
    EXPECT_NEAR(std::hypot(p.position.x() - axis.x(), p.position.y() - axis.y()), 0.5 * (R + rho), 1e-13);
  }
}

TEST(CylinderWall, GrainInsideWithMarginAndOnePoint) {
  HullResult g = random_grain(30, 3, Vec3(1.0, 0.9, 0.85));
  ASSERT_EQ(g.status, GeometryStatus::kOk);
  const ConvexPolyhedron& p = g.polyhedron;
  const double R = 10.0;
  // Place the grain so that its farthest vertex along +x just reaches radius R + 1e-3.
  double far = -INFINITY;
  for (const Vec3& v : p.vertices()) far = std::max(far, v.x());
  const ContactResult r = cylinder_wall_contact(p, pose(Vec3(R + 1e-3 - far, 0, 0)), CylinderWall{Vec3::Zero(), R});
  ASSERT_EQ(r.status, ContactStatus::kOk);
  EXPECT_LE(r.gap, -1e-3 + 1e-12);   // at least as deep as the vertex on the x axis line (hypot >= x)
  EXPECT_GE(r.point_count, 1);
  EXPECT_EQ(r.type, ContactType::kPoint);
  // Far from the wall: nothing, with the exact gap.
  const ContactResult none = cylinder_wall_contact(p, pose(Vec3::Zero()), CylinderWall{Vec3::Zero(), R});
  EXPECT_EQ(none.point_count, 0);
  EXPECT_GT(none.gap, 8.0);
  WallContactOptions opt;
  opt.margin = 20.0;   // everything within the margin: all vertices, reduced to kMaxContactPoints
  const ContactResult all = cylinder_wall_contact(p, pose(Vec3::Zero()), CylinderWall{Vec3::Zero(), R}, opt);
  EXPECT_EQ(all.point_count, kMaxContactPoints);
  for (int k = 0; k < all.point_count; ++k) EXPECT_GT(all.points[static_cast<std::size_t>(k)].gap, 0.0);
}

TEST(CylinderWall, BadInputAndDeterminism) {
  const ConvexPolyhedron c = cube(0.5);
  EXPECT_EQ(cylinder_wall_contact(c, Pose(), CylinderWall{Vec3::Zero(), -1.0}).status, ContactStatus::kInvalidInput);
  EXPECT_EQ(cylinder_wall_contact(c, Pose(), CylinderWall{Vec3::Zero(), std::numeric_limits<double>::infinity()}).status,
            ContactStatus::kInvalidInput);
  const Pose p = pose(Vec3(2.3, 0.4, 1.0), Quat(Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized())));
  const ContactResult a = cylinder_wall_contact(c, p, CylinderWall{Vec3::Zero(), 3.0});
  const ContactResult b = cylinder_wall_contact(c, p, CylinderWall{Vec3::Zero(), 3.0});
  ASSERT_EQ(a.point_count, b.point_count);
  EXPECT_EQ(a.gap, b.gap);
  for (int k = 0; k < a.point_count; ++k)
    EXPECT_EQ(a.points[static_cast<std::size_t>(k)].position, b.points[static_cast<std::size_t>(k)].position);
}

}  // namespace
}  // namespace crush
