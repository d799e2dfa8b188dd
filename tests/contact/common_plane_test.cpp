// Tests of the common plane narrow phase against closed forms and an exhaustive oracle written here
// (independent of solver/contact/cp_*): the full separating-axis test over every face normal and every
// edge-edge cross product for overlapping pairs, and a brute-force feature-pair distance for separated ones.
#include "solver/contact/common_plane.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "solver/common/rng.h"
#include "solver/contact/contact_tolerances.h"
#include "solver/geometry/random_grain.h"

namespace crush {
namespace {

ConvexPolyhedron box(double hx, double hy, double hz) {
  ConvexPolyhedron p = make_box(Vec3(hx, hy, hz));
  EXPECT_EQ(p.vertex_count(), 8);
  return p;
}

ConvexPolyhedron grain(int n, std::uint64_t seed) {
  HullResult h = random_grain(n, seed, Vec3(1.0, 0.9, 0.85));
  EXPECT_EQ(h.status, GeometryStatus::kOk);
  return h.polyhedron;
}

Pose pose(const Vec3& t, const Quat& q = Quat::Identity()) {
  Pose p;
  p.rotation = q;
  p.translation = t;
  return p;
}

Quat axis_angle(double angle, const Vec3& axis) { return Quat(Eigen::AngleAxisd(angle, axis.normalized())); }

double angle_between(const Vec3& a, const Vec3& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

// ---------------------------------------------------------------- the oracle
std::vector<Vec3> world(const ConvexPolyhedron& p, const Pose& x) {
  std::vector<Vec3> out;
  for (const Vec3& v : p.vertices()) out.push_back(x.apply(v));
  return out;
}

double separation(const std::vector<Vec3>& a, const std::vector<Vec3>& b, const Vec3& n) {
  double ha = -INFINITY, lb = INFINITY;
  for (const Vec3& x : a) ha = std::max(ha, n.dot(x));
  for (const Vec3& x : b) lb = std::min(lb, n.dot(x));
  return lb - ha;
}

struct Oracle {
  double gap = 0.0;
  Vec3 normal = Vec3::UnitZ();
  // The best separation among axes more than 1e-6 rad away from the best normal: how far the optimum
  // is from a tie (the normal is only defined when this is clearly below gap).
  double runner_up = -INFINITY;
};

// Exhaustive separating axes: every face normal of both and every edge x edge (both signs).
Oracle sat_oracle(const ConvexPolyhedron& a, const Pose& pa, const ConvexPolyhedron& b, const Pose& pb) {
  const std::vector<Vec3> av = world(a, pa), bv = world(b, pb);
  std::vector<Vec3> axes;
  for (int f = 0; f < a.face_count(); ++f) axes.push_back(pa.rotation * a.face_normal(f));
  for (int f = 0; f < b.face_count(); ++f) axes.push_back(-(pb.rotation * b.face_normal(f)));
  for (const auto& ea : a.edges()) {
    const Vec3 da = pa.rotation * (a.vertex(ea[1]) - a.vertex(ea[0]));
    for (const auto& eb : b.edges()) {
      const Vec3 db = pb.rotation * (b.vertex(eb[1]) - b.vertex(eb[0]));
      const Vec3 c = da.cross(db);
      if (c.norm() <= 1e-12 * da.norm() * db.norm()) continue;
      axes.push_back(c.normalized());
      axes.push_back(-c.normalized());
    }
  }
  Oracle o;
  o.gap = -INFINITY;
  std::vector<double> s(axes.size());
  for (std::size_t k = 0; k < axes.size(); ++k) {
    s[k] = separation(av, bv, axes[k]);
    if (s[k] > o.gap) {
      o.gap = s[k];
      o.normal = axes[k];
    }
  }
  for (std::size_t k = 0; k < axes.size(); ++k)
    if (angle_between(axes[k], o.normal) > 1e-6) o.runner_up = std::max(o.runner_up, s[k]);
  return o;
}

void closest_segments(const Vec3& p1, const Vec3& q1, const Vec3& p2, const Vec3& q2, Vec3& c1, Vec3& c2) {
  const Vec3 d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r), c = d1.dot(r), b = d1.dot(d2);
  const double den = a * e - b * b;
  double s = den > 0.0 ? std::clamp((b * f - c * e) / den, 0.0, 1.0) : 0.0;
  double t = (b * s + f) / e;
  if (t < 0.0) {
    t = 0.0;
    s = std::clamp(-c / a, 0.0, 1.0);
  } else if (t > 1.0) {
    t = 1.0;
    s = std::clamp((b - c) / a, 0.0, 1.0);
  }
  c1 = p1 + d1 * s;
  c2 = p2 + d2 * t;
}

// Brute-force distance of disjoint polytopes: vertex-face (foot inside the face) and edge-edge pairs.
Oracle distance_oracle(const ConvexPolyhedron& a, const Pose& pa, const ConvexPolyhedron& b, const Pose& pb) {
  const std::vector<Vec3> av = world(a, pa), bv = world(b, pb);
  Oracle o;
  o.gap = INFINITY;
  auto consider = [&](const Vec3& x, const Vec3& y) {
    const double d = (y - x).norm();
    if (d < o.gap) {
      o.gap = d;
      o.normal = (y - x) / d;
    }
  };
  auto faces = [&](const ConvexPolyhedron& p, const Pose& pp, const std::vector<Vec3>& pv,
                   const std::vector<Vec3>& other, bool p_is_a) {
    for (int f = 0; f < p.face_count(); ++f) {
      const Vec3 n = pp.rotation * p.face_normal(f);
      const IndexRange fr = p.face(f);
      for (const Vec3& x : other) {
        const Vec3 foot = x - n * n.dot(x - pv[static_cast<std::size_t>(fr[0])]);
        bool inside = true;
        for (int k = 0; k < fr.size(); ++k) {
          const Vec3& p0 = pv[static_cast<std::size_t>(fr[k])];
          const Vec3& p1 = pv[static_cast<std::size_t>(fr[(k + 1) % fr.size()])];
          inside = inside && (p1 - p0).cross(foot - p0).dot(n) >= 0.0;
        }
        if (inside) p_is_a ? consider(foot, x) : consider(x, foot);
      }
    }
  };
  faces(a, pa, av, bv, true);
  faces(b, pb, bv, av, false);
  for (const auto& ea : a.edges())
    for (const auto& eb : b.edges()) {
      Vec3 c1, c2;
      closest_segments(av[static_cast<std::size_t>(ea[0])], av[static_cast<std::size_t>(ea[1])],
                       bv[static_cast<std::size_t>(eb[0])], bv[static_cast<std::size_t>(eb[1])], c1, c2);
      consider(c1, c2);
    }
  return o;
}

Oracle oracle(const ConvexPolyhedron& a, const Pose& pa, const ConvexPolyhedron& b, const Pose& pb) {
  const Oracle s = sat_oracle(a, pa, b, pb);
  if (s.gap <= 0.0) return s;
  return distance_oracle(a, pa, b, pb);
}

// Places B along direction u from A (B rotated by q) so that the common plane's gap is `target`
// (bisection on the offset distance, using the method under test only to place; checks use the oracle).
Pose place(const ConvexPolyhedron& a, const ConvexPolyhedron& b, const Vec3& u, const Quat& q, double target) {
  double lo = 0.0, hi = 10.0;
  CommonPlaneOptions opt;
  opt.manifold = false;
  for (int k = 0; k < 100; ++k) {
    const double mid = 0.5 * (lo + hi);
    const ContactResult r = common_plane_contact(a, Pose(), b, pose(mid * u, q), opt);
    (r.gap < target ? lo : hi) = mid;
  }
  return pose(0.5 * (lo + hi) * u, q);
}

void expect_point_near(const ContactResult& r, const Vec3& x, double tol) {
  double best = INFINITY;
  for (int k = 0; k < r.point_count; ++k) best = std::min(best, (r.points[static_cast<std::size_t>(k)].position - x).norm());
  EXPECT_LE(best, tol) << "no contact point near " << x.transpose();
}

// ---------------------------------------------------------------- closed forms
TEST(CommonPlane, IdenticalCubesFaceOverlapGivesOverlapSquare) {
  const ConvexPolyhedron c = box(0.5, 0.5, 0.5);
  const double depth = 0.01;
  const ContactResult r = common_plane_contact(c, Pose(), c, pose(Vec3(0.3, 0.2, 1.0 - depth)));
  ASSERT_EQ(r.status, ContactStatus::kOk);
  EXPECT_NEAR(r.gap, -depth, 1e-15);
  EXPECT_LE(angle_between(r.normal, Vec3::UnitZ()), 1e-15);
  ASSERT_EQ(r.type, ContactType::kArea);
  ASSERT_EQ(r.point_count, 4);
  const double z = 0.5 - 0.5 * depth;
  for (const Vec3& x : {Vec3(-0.2, -0.3, z), Vec3(0.5, -0.3, z), Vec3(0.5, 0.5, z), Vec3(-0.2, 0.5, z)})
    expect_point_near(r, x, 1e-14);
  for (int k = 0; k < r.point_count; ++k) EXPECT_NEAR(r.points[static_cast<std::size_t>(k)].gap, -depth, 1e-15);
}

TEST(CommonPlane, AlignedIdenticalCubesCentredGiveFaceNormalNotDiagonal) {
  // The case that breaks GJK-EPA in Bullet and FCL (diagonal normal, depth / sqrt(3)).
  const ConvexPolyhedron c = box(0.5, 0.5, 0.5);
  for (double depth : {1e-6, 1e-3, 0.2}) {
    const ContactResult r = common_plane_contact(c, Pose(), c, pose(Vec3(0, 0, 1.0 - depth)));
    ASSERT_EQ(r.status, ContactStatus::kOk);
    EXPECT_NEAR(r.gap, -depth, 1e-14);
    EXPECT_LE(angle_between(r.normal, Vec3::UnitZ()), 1e-14);
    EXPECT_EQ(r.point_count, 4);
  }
}

TEST(CommonPlane, CubesAtKnownOffsetsAndRotations) {
  const ConvexPolyhedron c = box(0.5, 0.5, 0.5);
  // B rotated about the common normal keeps the face-face contact: gap and normal exact,
  // the manifold is the octagon (square cut by the rotated square).
  for (double ang : {0.1, 0.5, M_PI / 4}) {
    const double depth = 0.03;
    const ContactResult r = common_plane_contact(c, Pose(), c, pose(Vec3(0, 0, 1.0 - depth), axis_angle(ang, Vec3::UnitZ())));
    ASSERT_EQ(r.status, ContactStatus::kOk);
    EXPECT_NEAR(r.gap, -depth, 1e-14);
    EXPECT_LE(angle_between(r.normal, Vec3::UnitZ()), 1e-14);
    EXPECT_EQ(r.type, ContactType::kArea);
    EXPECT_EQ(r.point_count, 8);
    for (int k = 0; k < r.point_count; ++k) {
      const Vec3& x = r.points[static_cast<std::size_t>(k)].position;
      EXPECT_LE(std::max(std::fabs(x.x()), std::fabs(x.y())), 0.5 + 1e-14);
      EXPECT_NEAR(x.z(), 0.5 - 0.5 * depth, 1e-14);
    }
  }
  // Side contact along -x with a lateral offset.
  const ContactResult r = common_plane_contact(c, Pose(), c, pose(Vec3(-0.95, 0.4, -0.1)));
  EXPECT_NEAR(r.gap, -0.05, 1e-14);
  EXPECT_LE(angle_between(r.normal, -Vec3::UnitX()), 1e-14);
}

TEST(CommonPlane, ExactlyTouchingCubesGiveZeroGap) {
  const ConvexPolyhedron c = box(0.5, 0.5, 0.5);
  const ContactResult r = common_plane_contact(c, Pose(), c, pose(Vec3(0.25, 0.0, 1.0)));
  ASSERT_EQ(r.status, ContactStatus::kOk);
  EXPECT_NEAR(r.gap, 0.0, 1e-15);
  EXPECT_TRUE(r.normal.allFinite());
  EXPECT_LE(angle_between(r.normal, Vec3::UnitZ()), 1e-12);
  EXPECT_EQ(r.point_count, 4);
}

TEST(CommonPlane, SeparatedCubesCornerToCornerGiveEuclideanDistance) {
  const ConvexPolyhedron c = box(0.5, 0.5, 0.5);
  for (double g : {1e-3, 0.05, 0.7}) {
    const ContactResult r = common_plane_contact(c, Pose(), c, pose(Vec3(1 + g, 1 + g, 1 + g)));
    ASSERT_EQ(r.status, ContactStatus::kOk);
    EXPECT_NEAR(r.gap, std::sqrt(3.0) * g, 1e-14);   // not the face-plane distance g
    EXPECT_LE(angle_between(r.normal, Vec3(1, 1, 1).normalized()), 1e-12);
    ASSERT_EQ(r.point_count, 1);
    EXPECT_EQ(r.type, ContactType::kPoint);
    expect_point_near(r, Vec3::Constant(0.5 + 0.5 * g), 1e-13);
    EXPECT_NEAR(r.points[0].gap, std::sqrt(3.0) * g, 1e-14);
  }
}

TEST(CommonPlane, CrossingEdgesGiveOnePoint) {
  const ConvexPolyhedron c = box(0.5, 0.5, 0.5);
  const double h = std::sqrt(0.5);   // half diagonal: an edge on top after 45 degrees
  const double depth = 0.02;
  const Pose pa = pose(Vec3::Zero(), axis_angle(M_PI / 4, Vec3::UnitX()));   // top edge along x
  const Pose pb = pose(Vec3(0, 0, 2 * h - depth), axis_angle(M_PI / 4, Vec3::UnitY()));   // bottom edge along y
  const ContactResult r = common_plane_contact(c, pa, c, pb);
  ASSERT_EQ(r.status, ContactStatus::kOk);
  EXPECT_NEAR(r.gap, -depth, 1e-14);
  EXPECT_LE(angle_between(r.normal, Vec3::UnitZ()), 1e-13);
  ASSERT_EQ(r.type, ContactType::kPoint);
  ASSERT_EQ(r.point_count, 1);
  EXPECT_LE((r.points[0].position - Vec3(0, 0, h - 0.5 * depth)).norm(), 1e-13);
  EXPECT_NEAR(r.points[0].gap, -depth, 1e-14);
}

TEST(CommonPlane, EdgePressedOntoFaceGivesTwoPoints) {
  const ConvexPolyhedron c = box(0.5, 0.5, 0.5);
  const double h = std::sqrt(0.5);
  const double depth = 0.01;
  const ContactResult r =
      common_plane_contact(c, Pose(), c, pose(Vec3(0, 0.1, 0.5 + h - depth), axis_angle(M_PI / 4, Vec3::UnitX())));
  ASSERT_EQ(r.status, ContactStatus::kOk);
  EXPECT_NEAR(r.gap, -depth, 1e-14);
  EXPECT_LE(angle_between(r.normal, Vec3::UnitZ()), 1e-13);
  ASSERT_EQ(r.type, ContactType::kLine);
  ASSERT_EQ(r.point_count, 2);
  expect_point_near(r, Vec3(-0.5, 0.1, 0.5 - 0.5 * depth), 1e-13);
  expect_point_near(r, Vec3(0.5, 0.1, 0.5 - 0.5 * depth), 1e-13);
}

TEST(CommonPlane, FlatSliverFaceDown) {
  const ConvexPolyhedron floor = box(0.5, 0.5, 0.5);
  const ConvexPolyhedron sliver = box(0.3, 0.2, 0.0005);   // thickness 1e-3 of its diameter order
  for (double depth : {1e-5, 2e-4, 5e-4}) {
    const ContactResult r = common_plane_contact(floor, Pose(), sliver, pose(Vec3(0.1, -0.1, 0.5 + 0.0005 - depth)));
    ASSERT_EQ(r.status, ContactStatus::kOk);
    EXPECT_NEAR(r.gap, -depth, 1e-14);
    EXPECT_LE(angle_between(r.normal, Vec3::UnitZ()), 1e-13);
    EXPECT_EQ(r.point_count, 4);
  }
}

TEST(CommonPlane, SizeRatioOneToHundredAtSmallDepth) {
  const ConvexPolyhedron big = grain(30, 11);
  const ConvexPolyhedron small_box = box(0.01, 0.01, 0.01);
  Rng rng(5);
  for (int k = 0; k < 20; ++k) {
    const Vec3 u = rng.unit_vector();
    const Quat q = rng.rotation();
    const Pose pb = place(big, small_box, u, q, -2e-4);   // 1% of the small body's size
    const ContactResult r = common_plane_contact(big, Pose(), small_box, pb);
    const Oracle o = oracle(big, Pose(), small_box, pb);
    ASSERT_EQ(r.status, ContactStatus::kOk);
    EXPECT_NEAR(r.gap, o.gap, 1e-14);
    if (o.runner_up < o.gap - 1e-9) {
      EXPECT_LE(angle_between(r.normal, o.normal), 1e-9);
    }
    EXPECT_GT(r.normal.dot(u), 0.0);   // never reversed
    EXPECT_GE(r.point_count, 1);
  }
}

TEST(CommonPlane, FarFromOriginMatchesTheSamePairAtTheOrigin) {
  const ConvexPolyhedron a = grain(30, 21), b = grain(30, 22);
  const Quat qb = axis_angle(0.7, Vec3(1, 2, 3));
  const Pose pb = place(a, b, Vec3(0.3, -0.5, 0.8).normalized(), qb, -0.02);
  const ContactResult r0 = common_plane_contact(a, Pose(), b, pb);
  const Vec3 far(1e4 * 2.0, -1e4 * 2.0, 1e4 * 2.0);   // 1e4 d (d = 2)
  const Quat common = axis_angle(1.1, Vec3(-1, 0.5, 2));
  const Pose pa_far = pose(far, common);
  const Pose pb_far = pose(common * pb.translation + far, common * pb.rotation);
  const ContactResult r1 = common_plane_contact(a, pa_far, b, pb_far);
  ASSERT_EQ(r1.status, ContactStatus::kOk);
  // Inputs far away carry a representation error of 2e4 * 1.1e-16 = 2e-12 in the relative position.
  EXPECT_NEAR(r1.gap, r0.gap, 1e-11);
  EXPECT_LE(angle_between(r1.normal, common * r0.normal), 1e-9);
  EXPECT_EQ(r1.point_count, r0.point_count);
}

TEST(CommonPlane, NearParallelFacesKeepExactNormalAndAreaManifold) {
  const ConvexPolyhedron c = box(0.5, 0.5, 0.5);
  for (double ang : {1e-2, 1e-4, 1e-6, 1e-9}) {
    const double depth = 0.02;
    // B tilted by ang about an axis in the contact plane: faces ang apart.
    const Quat q = axis_angle(ang, Vec3(1, 0.3, 0));
    // A smaller cube B over the middle of A's top face (no overhang: the contact is face-face).
    const ConvexPolyhedron b = box(0.3, 0.3, 0.3);
    // Put B's lowest point `depth` into A's top face.
    const Pose probe = pose(Vec3(0.05, 0.02, 0.8), q);
    const ContactResult r0 = common_plane_contact(c, Pose(), b, probe);
    const Pose pb = pose(probe.translation - Vec3(0, 0, r0.gap + depth), q);
    const ContactResult r = common_plane_contact(c, Pose(), b, pb);
    const Oracle o = sat_oracle(c, Pose(), b, pb);
    ASSERT_EQ(r.status, ContactStatus::kOk);
    EXPECT_NEAR(r.gap, o.gap, 1e-14) << ang;
    EXPECT_LE(angle_between(r.normal, o.normal), 1e-12) << ang;
    EXPECT_GE(r.point_count, 3) << ang;
    EXPECT_EQ(r.type, ContactType::kArea) << ang;
  }
}

TEST(CommonPlane, DeepOverlapMatchesOracle) {
  const ConvexPolyhedron c = box(0.5, 0.5, 0.5);
  const ContactResult r = common_plane_contact(c, Pose(), c, pose(Vec3(0.1, 0.05, 0.6), axis_angle(0.3, Vec3(1, 1, 0))));
  const Oracle o = sat_oracle(c, Pose(), c, pose(Vec3(0.1, 0.05, 0.6), axis_angle(0.3, Vec3(1, 1, 0))));
  ASSERT_EQ(r.status, ContactStatus::kOk);
  EXPECT_NEAR(r.gap, o.gap, 1e-14);
  EXPECT_LE(angle_between(r.normal, o.normal), 1e-12);
}

// ---------------------------------------------------------------- random grains against the oracle
struct Errors {
  std::vector<double> normal, gap_rel;
  int failures = 0;
  int ties = 0;
};

double p99(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(0.99 * static_cast<double>(v.size() - 1))];
}

Errors random_pairs(double target_over_d, int count, std::uint64_t seed) {
  Errors e;
  Rng rng(seed);
  for (int k = 0; k < count; ++k) {
    const ConvexPolyhedron a = grain(30, rng.next_u64());
    const ConvexPolyhedron b = grain(30, rng.next_u64());
    const double d = 2.0 * std::max(a.max_distance_from(Vec3::Zero()), b.max_distance_from(Vec3::Zero()));
    const Vec3 u = rng.unit_vector();
    const Quat q = rng.rotation();
    const Pose pb = place(a, b, u, q, target_over_d * d);
    const ContactResult r = common_plane_contact(a, Pose(), b, pb);
    const Oracle o = oracle(a, Pose(), b, pb);
    if (r.status != ContactStatus::kOk || r.point_count < 1) {
      ++e.failures;
      continue;
    }
    e.gap_rel.push_back(std::fabs(r.gap - o.gap) / std::fabs(o.gap));
    if (o.gap > 0.0 || o.runner_up < o.gap - 1e-9 * d) {
      e.normal.push_back(angle_between(r.normal, o.normal));
    } else {
      ++e.ties;   // two axes within 1e-9 d: the normal is not defined by the gap alone
    }
  }
  return e;
}

TEST(CommonPlane, RandomGrainsShallowMatchExhaustiveOracle) {
  const Errors e = random_pairs(-0.01, 60, 101);
  EXPECT_EQ(e.failures, 0);
  EXPECT_LE(p99(e.normal), 1e-6);
  EXPECT_LE(p99(e.gap_rel), 1e-6);
  EXPECT_LE(*std::max_element(e.normal.begin(), e.normal.end()), 1e-6);
  EXPECT_LE(*std::max_element(e.gap_rel.begin(), e.gap_rel.end()), 1e-6);
}

TEST(CommonPlane, RandomGrainsDeepMatchExhaustiveOracle) {
  const Errors e = random_pairs(-0.2, 60, 202);
  EXPECT_EQ(e.failures, 0);
  EXPECT_LE(*std::max_element(e.normal.begin(), e.normal.end()), 1e-6);
  EXPECT_LE(*std::max_element(e.gap_rel.begin(), e.gap_rel.end()), 1e-6);
}

TEST(CommonPlane, RandomGrainsSeparatedGiveExactDistance) {
  const Errors e = random_pairs(0.05, 60, 303);
  EXPECT_EQ(e.failures, 0);
  EXPECT_LE(*std::max_element(e.normal.begin(), e.normal.end()), 1e-6);
  EXPECT_LE(*std::max_element(e.gap_rel.begin(), e.gap_rel.end()), 1e-10);
}

// ---------------------------------------------------------------- invariances, warm start, determinism
TEST(CommonPlane, InvariantUnderCommonRigidMotionAndSwap) {
  Rng rng(404);
  for (int k = 0; k < 30; ++k) {
    const ConvexPolyhedron a = grain(30, rng.next_u64()), b = grain(30, rng.next_u64());
    const double target = (k % 3 == 0) ? 0.05 : (k % 3 == 1 ? -0.02 : -0.3);
    const Pose pb = place(a, b, rng.unit_vector(), rng.rotation(), target);
    const ContactResult r = common_plane_contact(a, Pose(), b, pb);
    const Quat m = rng.rotation();
    const Vec3 t = 3.0 * rng.unit_vector();
    const Pose pa2 = pose(t, m), pb2 = pose(m * pb.translation + t, m * pb.rotation);
    const ContactResult r2 = common_plane_contact(a, pa2, b, pb2);
    EXPECT_NEAR(r2.gap, r.gap, 1e-13);
    EXPECT_LE(angle_between(r2.normal, m * r.normal), 1e-9);
    const ContactResult s = common_plane_contact(b, pb, a, Pose());
    EXPECT_NEAR(s.gap, r.gap, 1e-13);
    EXPECT_LE(angle_between(s.normal, -r.normal), 1e-9);
  }
}

// One warm query at `moved` with `cache`, checked against the cold query there: the gap to 1e-13 (the EPA
// bracket is 1e-13 s), the normal to 1e-9 rad, the same manifold point count. Returns the warm path's stats.
CommonPlaneStats expect_warm_is_cold(const ConvexPolyhedron& a, const ConvexPolyhedron& b, const Pose& moved,
                                     CommonPlaneCache& cache, double* cold_gap = nullptr) {
  CommonPlaneStats st;
  const ContactResult w = common_plane_contact_with_stats(a, Pose(), b, moved, {}, &cache, &st);
  CommonPlaneOptions cold_opt;
  cold_opt.warm_start = false;
  const ContactResult c = common_plane_contact(a, Pose(), b, moved, cold_opt);
  EXPECT_EQ(w.status, ContactStatus::kOk);
  EXPECT_NEAR(w.gap, c.gap, 1e-13);
  EXPECT_LE(angle_between(w.normal, c.normal), 1e-9);
  EXPECT_EQ(w.point_count, c.point_count);
  if (cold_gap) *cold_gap = c.gap;
  return st;
}

TEST(CommonPlane, WarmStartGivesTheColdAnswerAfterSmallMotions) {
  Rng rng(505);
  int warm_epa = 0, overlapping = 0;
  for (int k = 0; k < 40; ++k) {
    const ConvexPolyhedron a = grain(30, rng.next_u64()), b = grain(30, rng.next_u64());
    const double target = (k % 4 == 0) ? 0.05 : -0.01 * (1 + k % 3);
    const Pose pb = place(a, b, rng.unit_vector(), rng.rotation(), target);
    CommonPlaneCache cache;
    common_plane_contact(a, Pose(), b, pb, {}, &cache);
    Pose moved = pb;
    for (int step = 0; step < 5; ++step) {
      // 0.5 degrees and 0.1% of d per step.
      moved.rotation = axis_angle(0.5 * M_PI / 180.0, rng.unit_vector()) * moved.rotation;
      moved.translation += 0.002 * rng.unit_vector();
      double cold_gap = 0.0;
      const CommonPlaneStats st = expect_warm_is_cold(a, b, moved, cache, &cold_gap);
      if (cold_gap < 0.0) ++overlapping;
      if (st.path == CommonPlanePath::kWarmEpa || st.path == CommonPlanePath::kWarmFace) ++warm_epa;
    }
  }
  // The warm path must actually be taken for most overlapping steps (else the cache does nothing).
  EXPECT_GT(warm_epa, overlapping / 2);
}

// The cheap warm certificate (the cached closest face and apex, one support query: kWarmFace) answers most
// shallow steps, and its answer is the cold one (expect_warm_is_cold). Deep overlaps (20% of d) need the whole
// cached polytope (kWarmEpa).
TEST(CommonPlane, WarmFaceCertificateAnswersShallowStepsExactly) {
  Rng rng(515);
  int steps = 0, warm_face = 0, deep_steps = 0, deep_warm = 0;
  for (int k = 0; k < 24; ++k) {
    const ConvexPolyhedron a = grain(30, rng.next_u64()), b = grain(30, rng.next_u64());
    const bool deep = k % 4 == 3;
    const Pose pb = place(a, b, rng.unit_vector(), rng.rotation(), deep ? -0.2 : -0.01);
    CommonPlaneCache cache;
    common_plane_contact(a, Pose(), b, pb, {}, &cache);
    ASSERT_EQ(cache.feature_kind, CommonPlaneFeature::kOverlapping);
    Pose moved = pb;
    for (int step = 0; step < 4; ++step) {
      moved.rotation = axis_angle(0.5 * M_PI / 180.0, rng.unit_vector()) * moved.rotation;
      moved.translation += 0.002 * rng.unit_vector();
      const CommonPlaneStats st = expect_warm_is_cold(a, b, moved, cache);
      if (deep) {
        ++deep_steps;
        deep_warm += st.path == CommonPlanePath::kWarmEpa || st.path == CommonPlanePath::kWarmFace;
      } else {
        ++steps;
        warm_face += st.path == CommonPlanePath::kWarmFace;
        if (st.path == CommonPlanePath::kWarmFace) {
          EXPECT_EQ(st.support_calls, 1);
        }
      }
    }
  }
  EXPECT_GT(warm_face, steps / 2);
  EXPECT_GT(deep_warm, deep_steps / 2);
}

// The certificate is checked at the new poses, never assumed: a cache from a pose far away (30 degrees, a
// tenth of d) or from another pair of grains with as many vertices gives the cold answer all the same.
TEST(CommonPlane, StaleOrForeignCacheGivesTheColdAnswer) {
  Rng rng(525);
  for (int k = 0; k < 16; ++k) {
    const ConvexPolyhedron a = grain(30, rng.next_u64()), b = grain(30, rng.next_u64());
    const ConvexPolyhedron c = grain(30, rng.next_u64()), e = grain(30, rng.next_u64());
    const Pose pb = place(a, b, rng.unit_vector(), rng.rotation(), -0.01 * (1 + k % 5));
    CommonPlaneCache stale, foreign;
    Pose far = pb;
    far.rotation = axis_angle(30.0 * M_PI / 180.0, rng.unit_vector()) * far.rotation;
    far.translation += 0.2 * rng.unit_vector();
    common_plane_contact(a, Pose(), b, far, {}, &stale);
    common_plane_contact(c, Pose(), e, place(c, e, rng.unit_vector(), rng.rotation(), -0.02), {}, &foreign);
    CommonPlaneOptions cold_opt;
    cold_opt.warm_start = false;
    const ContactResult cold = common_plane_contact(a, Pose(), b, pb, cold_opt);
    for (CommonPlaneCache* cache : {&stale, &foreign}) {
      const ContactResult w = common_plane_contact(a, Pose(), b, pb, {}, cache);
      ASSERT_EQ(w.status, ContactStatus::kOk);
      EXPECT_NEAR(w.gap, cold.gap, 1e-13);
      EXPECT_LE(angle_between(w.normal, cold.normal), 1e-9);
    }
  }
}

TEST(CommonPlane, ExhaustiveFallbackIsExactWhenTheFastPathGivesUp) {
  // An iteration cap of 1 makes GJK / EPA give up on almost every pair: the answer must then come from
  // the exhaustive fallback (separating axes / feature-pair distance) and still match the oracle.
  Rng rng(606);
  CommonPlaneOptions opt;
  opt.max_iterations = 1;
  int fallback = 0;
  for (int k = 0; k < 20; ++k) {
    const ConvexPolyhedron a = grain(30, rng.next_u64()), b = grain(30, rng.next_u64());
    const double target = (k % 2 == 0) ? 0.05 : -0.05;
    const Pose pb = place(a, b, rng.unit_vector(), rng.rotation(), target);
    CommonPlaneStats st;
    const ContactResult r = common_plane_contact_with_stats(a, Pose(), b, pb, opt, nullptr, &st);
    const Oracle o = oracle(a, Pose(), b, pb);
    ASSERT_EQ(r.status, ContactStatus::kOk);
    EXPECT_NEAR(r.gap, o.gap, 1e-13);
    if (o.gap > 0.0 || o.runner_up < o.gap - 1e-9) {
      EXPECT_LE(angle_between(r.normal, o.normal), 1e-9);
    }
    EXPECT_GE(r.point_count, 1);
    fallback += st.path == CommonPlanePath::kFallbackSat || st.path == CommonPlanePath::kFallbackDistance;
  }
  EXPECT_GE(fallback, 15);
}

TEST(CommonPlane, DeterministicBits) {
  const ConvexPolyhedron a = grain(30, 7), b = grain(30, 8);
  const Pose pb = pose(Vec3(0.4, 1.2, 0.9), axis_angle(0.4, Vec3(0, 1, 1)));
  const ContactResult r1 = common_plane_contact(a, Pose(), b, pb);
  const ContactResult r2 = common_plane_contact(a, Pose(), b, pb);
  EXPECT_EQ(r1.gap, r2.gap);
  EXPECT_EQ(r1.normal, r2.normal);
  ASSERT_EQ(r1.point_count, r2.point_count);
  for (int k = 0; k < r1.point_count; ++k) {
    EXPECT_EQ(r1.points[static_cast<std::size_t>(k)].position, r2.points[static_cast<std::size_t>(k)].position);
    EXPECT_EQ(r1.points[static_cast<std::size_t>(k)].gap, r2.points[static_cast<std::size_t>(k)].gap);
  }
}

TEST(CommonPlane, BadInput) {
  const ConvexPolyhedron c = box(0.5, 0.5, 0.5);
  Pose bad = pose(Vec3(0, 0, 0.9));
  bad.translation.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(common_plane_contact(c, Pose(), c, bad).status, ContactStatus::kInvalidInput);
  Pose badq = pose(Vec3(0, 0, 0.9));
  badq.rotation = Quat(std::numeric_limits<double>::infinity(), 0, 0, 0);
  EXPECT_EQ(common_plane_contact(c, badq, c, Pose()).status, ContactStatus::kInvalidInput);
  Pose zeroq = pose(Vec3(0, 0, 0.9));
  zeroq.rotation = Quat(0, 0, 0, 0);
  EXPECT_EQ(common_plane_contact(c, Pose(), c, zeroq).status, ContactStatus::kInvalidInput);
  const ConvexPolyhedron empty;
  EXPECT_EQ(common_plane_contact(empty, Pose(), c, Pose()).status, ContactStatus::kDegenerate);
  // Coincident centres of identical cubes: a valid (deep) contact, not a crash.
  const ContactResult r = common_plane_contact(c, Pose(), c, Pose());
  EXPECT_EQ(r.status, ContactStatus::kOk);
  EXPECT_NEAR(r.gap, -1.0, 1e-14);
}

// ---------------------------------------------------------------- the stop tolerance knobs
// CommonPlaneOptions::tolerance (EPA) and gjk_tolerance (GJK) default to the certificate constants, so a
// default query is the exact search of the tests above.
TEST(CommonPlaneTolerance, DefaultsAreTheCertificateConstants) {
  const CommonPlaneOptions o;
  EXPECT_EQ(o.tolerance, contact_tol::kEpaStop);
  EXPECT_EQ(o.gjk_tolerance, contact_tol::kGjkRelative);
}

// A loose tolerance stops EPA earlier but inside its certificate: the reported depth is the upper bound of a
// bracket narrower than tolerance * s, so |gap - gap_exact| <= tolerance * s (+ the exact search's own 1e-13 s).
// It must also do something: fewer EPA iterations in total and a gap error above rounding on some pair. On
// polytopes EPA usually ends on its exact test (the support point is already a vertex of the closest face), so
// the knob bites only from about 1e-2 s on (measured here: 1e-3 changed nothing on these 30 pairs, 1e-2 saved
// 16 of 293 iterations, 1e-1 saved 77).
TEST(CommonPlaneTolerance, LooseEpaToleranceStaysInsideItsBracket) {
  constexpr double kLoose = 1e-2;
  Rng rng(404);
  int iterations_exact = 0, iterations_loose = 0, visibly_inexact = 0;
  for (int k = 0; k < 30; ++k) {
    const ConvexPolyhedron a = grain(30, rng.next_u64());
    const ConvexPolyhedron b = grain(30, rng.next_u64());
    const double s = std::max(a.max_distance_from(Vec3::Zero()), b.max_distance_from(Vec3::Zero()));
    const Pose pb = place(a, b, rng.unit_vector(), rng.rotation(), -0.2 * 2.0 * s);
    CommonPlaneOptions exact, loose;
    loose.tolerance = kLoose;
    CommonPlaneStats se, sl;
    const ContactResult re = common_plane_contact_with_stats(a, Pose(), b, pb, exact, nullptr, &se);
    const ContactResult rl = common_plane_contact_with_stats(a, Pose(), b, pb, loose, nullptr, &sl);
    ASSERT_EQ(re.status, ContactStatus::kOk);
    ASSERT_EQ(rl.status, ContactStatus::kOk);
    ASSERT_LT(re.gap, 0.0);
    EXPECT_LE(std::fabs(rl.gap - re.gap), kLoose * s + 1e-12 * s) << "pair " << k;
    // The depth reported is an upper bound: never shallower than the exact depth (beyond rounding).
    EXPECT_LE(rl.gap, re.gap + 1e-12 * s) << "pair " << k;
    iterations_exact += se.epa_iterations;
    iterations_loose += sl.epa_iterations;
    visibly_inexact += std::fabs(rl.gap - re.gap) > 1e-12 * s;
  }
  EXPECT_LT(iterations_loose, iterations_exact);
  EXPECT_GT(visibly_inexact, 0);
}

// GJK's knob on separated pairs: the distance is within gjk_tolerance of the exact one (relative), plus the
// absolute rounding floor kGjkAbsolute * s.
TEST(CommonPlaneTolerance, LooseGjkToleranceStaysInsideItsBound) {
  constexpr double kLoose = 1e-3;
  Rng rng(505);
  for (int k = 0; k < 30; ++k) {
    const ConvexPolyhedron a = grain(30, rng.next_u64());
    const ConvexPolyhedron b = grain(30, rng.next_u64());
    const double s = std::max(a.max_distance_from(Vec3::Zero()), b.max_distance_from(Vec3::Zero()));
    const Pose pb = place(a, b, rng.unit_vector(), rng.rotation(), 0.05 * 2.0 * s);
    CommonPlaneOptions loose;
    loose.gjk_tolerance = kLoose;
    const ContactResult re = common_plane_contact(a, Pose(), b, pb);
    const ContactResult rl = common_plane_contact(a, Pose(), b, pb, loose);
    ASSERT_EQ(rl.status, ContactStatus::kOk);
    ASSERT_GT(re.gap, 0.0);
    // GJK's iterate |v| is an upper bound of the distance; the duality gap bounds its excess.
    EXPECT_LE(std::fabs(rl.gap - re.gap), kLoose * re.gap + 1e-12 * s) << "pair " << k;
  }
}

TEST(CommonPlaneTolerance, BadToleranceIsInvalidInput) {
  const ConvexPolyhedron c = box(0.5, 0.5, 0.5);
  const Pose pb = pose(Vec3(0.1, 0.0, 0.95));
  for (double bad : {-1e-6, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    CommonPlaneOptions o1, o2;
    o1.tolerance = bad;
    o2.gjk_tolerance = bad;
    EXPECT_EQ(common_plane_contact(c, Pose(), c, pb, o1).status, ContactStatus::kInvalidInput) << bad;
    EXPECT_EQ(common_plane_contact(c, Pose(), c, pb, o2).status, ContactStatus::kInvalidInput) << bad;
  }
  // Zero is allowed: EPA and GJK then stop only on their exact tests (or the fallback answers).
  CommonPlaneOptions zero;
  zero.tolerance = 0.0;
  zero.gjk_tolerance = 0.0;
  const ContactResult r = common_plane_contact(c, Pose(), c, pb, zero);
  ASSERT_EQ(r.status, ContactStatus::kOk);
  EXPECT_NEAR(r.gap, -0.05, 1e-14);
}

}  // namespace
}  // namespace crush
