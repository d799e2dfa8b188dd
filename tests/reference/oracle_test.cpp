// The exact Minkowski-difference oracle against closed forms and against two independent brute-force
// computations (separating axes for the depth, all feature pairs for the distance).
#include "reference/oracle.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "geometry/test_shapes.h"
#include "solver/common/rng.h"
#include "solver/geometry/random_grain.h"

namespace crush::ref {
namespace {

// Closed forms are evaluated in double on shapes of size 1: the oracle is exact up to rounding of a few
// operations on coordinates of order 1. Unit: length (cube side 1).
constexpr double kExact = 1e-12;
// Bodies 1e4 sizes from the origin: their coordinates carry about 1e4 * 2^-52 = 2e-12 of rounding each.
constexpr double kFarExact = 1e-10;

Pose at(const Vec3& t, const Quat& q = Quat::Identity()) {
  Pose p;
  p.rotation = q;
  p.translation = t;
  return p;
}

const ConvexPolyhedron& unit_cube() {
  static const ConvexPolyhedron cube = test::make_box(0.5, 0.5, 0.5);
  return cube;
}

TEST(Oracle, AlignedCubesOverlapAlongEachAxis) {
  for (int axis = 0; axis < 3; ++axis) {
    for (double sign : {1.0, -1.0}) {
      for (double overlap : {0.1, 0.3, 0.01}) {
        // A small sideways offset keeps the face-face contact but breaks the symmetry of the witness.
        Vec3 t = Vec3::Constant(0.13);
        t[axis] = sign * (1.0 - overlap);
        const ContactResult r = oracle_contact(unit_cube(), at(Vec3::Zero()), unit_cube(), at(t));
        ASSERT_EQ(r.status, ContactStatus::kOk);
        Vec3 expected = Vec3::Zero();
        expected[axis] = sign;
        EXPECT_NEAR(r.gap, -overlap, kExact) << "axis " << axis << " sign " << sign;
        EXPECT_NEAR((r.normal - expected).norm(), 0.0, kExact);
        EXPECT_EQ(r.type, ContactType::kPoint);
        ASSERT_EQ(r.point_count, 1);
        EXPECT_DOUBLE_EQ(r.points[0].gap, r.gap);
        // The witness lies in the overlap slab, midway between the faces.
        EXPECT_NEAR(r.points[0].position[axis], sign * (0.5 - overlap / 2.0), kExact);
      }
    }
  }
}

TEST(Oracle, AlignedCubesApartAlongEachAxis) {
  for (int axis = 0; axis < 3; ++axis) {
    Vec3 t = Vec3::Constant(0.2);
    t[axis] = -1.7;
    const ContactResult r = oracle_contact(unit_cube(), at(Vec3::Zero()), unit_cube(), at(t));
    ASSERT_EQ(r.status, ContactStatus::kOk);
    Vec3 expected = Vec3::Zero();
    expected[axis] = -1.0;
    EXPECT_NEAR(r.gap, 0.7, kExact);
    EXPECT_NEAR((r.normal - expected).norm(), 0.0, kExact);
    EXPECT_NEAR(r.points[0].position[axis], -0.5 - 0.35, kExact);
  }
}

TEST(Oracle, CornerToCornerCubesAtSqrt3TimesSide) {
  for (double s : {1.0, 0.25, 3.0}) {
    const ConvexPolyhedron cube = test::make_box(s / 2, s / 2, s / 2);
    // Centres 2s apart on the diagonal: the nearest corners are s (1, 1, 1) apart.
    const ContactResult r = oracle_contact(cube, at(Vec3::Zero()), cube, at(Vec3::Constant(2.0 * s)));
    ASSERT_EQ(r.status, ContactStatus::kOk);
    EXPECT_NEAR(r.gap, std::sqrt(3.0) * s, kExact * s);
    EXPECT_NEAR((r.normal - Vec3::Constant(1.0 / std::sqrt(3.0))).norm(), 0.0, kExact);
    EXPECT_NEAR((r.points[0].position - Vec3::Constant(s)).norm(), 0.0, kExact * s);
  }
}

TEST(Oracle, RotatedCubeEdgeIntoFace) {
  // A turned 45 degrees about z presents a vertical edge at x = sqrt(2)/2 to B's face at x_B - 1/2.
  // Pushed in by delta, the minimum translation is delta along +x (the diagonal faces of A need more).
  const Quat q(Eigen::AngleAxisd(M_PI / 4.0, Vec3::UnitZ()));
  for (double delta : {0.02, 0.1}) {
    const Vec3 tb(std::sqrt(0.5) + 0.5 - delta, 0.1, 0.05);
    const ContactResult r = oracle_contact(unit_cube(), at(Vec3::Zero(), q), unit_cube(), at(tb));
    ASSERT_EQ(r.status, ContactStatus::kOk);
    EXPECT_NEAR(r.gap, -delta, kExact);
    EXPECT_NEAR((r.normal - Vec3::UnitX()).norm(), 0.0, kExact);
    // The witness is on A's edge (x = sqrt(2)/2, y = 0), pulled back by half the depth.
    EXPECT_NEAR(r.points[0].position.x(), std::sqrt(0.5) - delta / 2.0, kExact);
    EXPECT_NEAR(r.points[0].position.y(), 0.0, kExact);
  }
}

TEST(Oracle, RigidMotionOfThePairMovesTheResult) {
  // The same configuration, rotated as a whole by R and moved 1e4 sizes away: gap unchanged, normal R n.
  const Quat qa(Eigen::AngleAxisd(M_PI / 4.0, Vec3::UnitZ()));
  const Vec3 tb(std::sqrt(0.5) + 0.5 - 0.1, 0.1, 0.05);
  Rng rng(7);
  for (int k = 0; k < 4; ++k) {
    const Quat rot = rng.rotation();
    const Vec3 shift = k < 2 ? Vec3(rng.unit_vector()) : Vec3(1e4, -2e4, 3e4);
    const ContactResult r =
        oracle_contact(unit_cube(), at(shift, rot * qa), unit_cube(), at(rot * tb + shift, rot));
    ASSERT_EQ(r.status, ContactStatus::kOk);
    EXPECT_NEAR(r.gap, -0.1, kFarExact);
    EXPECT_NEAR((r.normal - rot * Vec3::UnitX()).norm(), 0.0, kFarExact);
  }
}

TEST(Oracle, TetrahedraVertexOntoSlantedFace) {
  // A = conv{0, e_x, e_y, e_z}; B = A + c (1, 1, 1). B's corner faces A's face x + y + z = 1: the distance is
  // (3c - 1) / sqrt(3) (apart for c > 1/3, overlap for c < 1/3), the normal (1, 1, 1) / sqrt(3).
  const ConvexPolyhedron tet = test::make_corner_tetrahedron(1.0, 1.0, 1.0);
  for (double c : {0.4, 0.34, 0.3, 0.32}) {
    const ContactResult r = oracle_contact(tet, at(Vec3::Zero()), tet, at(Vec3::Constant(c)));
    ASSERT_EQ(r.status, ContactStatus::kOk);
    EXPECT_NEAR(r.gap, (3.0 * c - 1.0) / std::sqrt(3.0), kExact) << "c = " << c;
    EXPECT_NEAR((r.normal - Vec3::Constant(1.0 / std::sqrt(3.0))).norm(), 0.0, kExact);
  }
}

TEST(Oracle, WorldFrameOverloadAgreesWithPoses) {
  const Quat q(Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()));
  const Pose pa = at(Vec3(0.1, 0.2, 0.3), q), pb = at(Vec3(0.9, 0.4, 0.1), q.conjugate());
  const ContactResult r1 = oracle_contact(unit_cube(), pa, unit_cube(), pb);
  const ContactResult r2 = oracle_contact(unit_cube().transformed(pa), unit_cube().transformed(pb));
  ASSERT_EQ(r1.status, ContactStatus::kOk);
  ASSERT_EQ(r2.status, ContactStatus::kOk);
  EXPECT_NEAR(r1.gap, r2.gap, kExact);
  EXPECT_NEAR((r1.normal - r2.normal).norm(), 0.0, kExact);
}

TEST(Oracle, TouchingCubesHaveZeroGapAndAFaceNormal) {
  const ContactResult r = oracle_contact(unit_cube(), at(Vec3::Zero()), unit_cube(), at(Vec3(1.0, 0.3, 0.2)));
  ASSERT_EQ(r.status, ContactStatus::kOk);
  EXPECT_NEAR(r.gap, 0.0, kExact);
  EXPECT_NEAR((r.normal - Vec3::UnitX()).norm(), 0.0, kExact);
}

TEST(Oracle, BadInputIsNamed) {
  Pose nan_pose = at(Vec3(std::numeric_limits<double>::quiet_NaN(), 0, 0));
  EXPECT_EQ(oracle_contact(unit_cube(), at(Vec3::Zero()), unit_cube(), nan_pose).status,
            ContactStatus::kInvalidInput);
  Pose zero_quat = at(Vec3::Ones());
  zero_quat.rotation.coeffs().setZero();
  EXPECT_EQ(oracle_contact(unit_cube(), zero_quat, unit_cube(), at(Vec3::Zero())).status,
            ContactStatus::kInvalidInput);
  const ConvexPolyhedron empty;
  EXPECT_EQ(oracle_contact(empty, at(Vec3::Zero()), unit_cube(), at(Vec3::Zero())).status,
            ContactStatus::kInvalidInput);
  EXPECT_EQ(oracle_contact(unit_cube(), empty).status, ContactStatus::kInvalidInput);
}

// ---------------------------------------------------------------- random grains, brute force

struct WorldPair {
  ConvexPolyhedron a, b;       // body frames
  Pose pose_a, pose_b;
  std::vector<Vec3> wa, wb;    // world vertices
};

// B is moved from A's centre along u to where it just touches A, then back by delta (overlap) or further
// by -delta (apart). Touching: where the ray t_a + s u leaves A - B0 (B0: B rotated, at the origin), found
// without a hull (an independent code path from the oracle's).
double ray_exit(const ConvexPolyhedron& a, const Pose& pa, const ConvexPolyhedron& b, const Quat& qb, const Vec3& u) {
  std::vector<Vec3> wa, wb;
  for (const Vec3& x : a.vertices()) wa.push_back(pa.rotation * x);
  for (const Vec3& y : b.vertices()) wb.push_back(qb * y);
  // D = A - B0 is the intersection of the half-spaces n . x <= h_A(n) + h_B0(-n) over its facet normals, all
  // of which are face normals of A, of B or edge x edge cross products (either sign): the ray leaves D at the
  // smallest (h_D(n) - n . t_a) / (n . u) over those candidates with n . u > 0. No hull needed.
  std::vector<Vec3> axes;
  for (int f = 0; f < a.face_count(); ++f) axes.push_back(pa.rotation * a.face_normal(f));
  for (int f = 0; f < b.face_count(); ++f) axes.push_back(qb * b.face_normal(f));
  for (const auto& ea : a.edges())
    for (const auto& eb : b.edges()) {
      const Vec3 c = (wa[static_cast<std::size_t>(ea[1])] - wa[static_cast<std::size_t>(ea[0])])
                         .cross(wb[static_cast<std::size_t>(eb[1])] - wb[static_cast<std::size_t>(eb[0])]);
      if (c.norm() > 1e-9) axes.push_back(c.normalized());
    }
  double s = std::numeric_limits<double>::infinity();
  for (const Vec3& n0 : axes)
    for (double sign : {1.0, -1.0}) {
      const Vec3 n = sign * n0;
      const double nu = n.dot(u);
      if (!(nu > 0.0)) continue;
      double h = -1e300, g = -1e300;
      for (const Vec3& x : wa) h = std::max(h, n.dot(x));
      for (const Vec3& y : wb) g = std::max(g, -n.dot(y));
      s = std::min(s, (h + g) / nu);
    }
  return s;
}

WorldPair random_pair(std::uint64_t seed, double delta) {
  WorldPair p;
  const HullResult ha = random_grain(30, 2 * seed + 1, Vec3(1.0, 0.9, 0.85));
  const HullResult hb = random_grain(30, 2 * seed + 2, Vec3(1.0, 0.9, 0.85));
  EXPECT_EQ(ha.status, GeometryStatus::kOk);
  EXPECT_EQ(hb.status, GeometryStatus::kOk);
  p.a = ha.polyhedron;
  p.b = hb.polyhedron;
  Rng rng(seed);
  p.pose_a = at(Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)), rng.rotation());
  p.pose_b.rotation = rng.rotation();
  const Vec3 u = rng.unit_vector();
  p.pose_b.translation = p.pose_a.translation + u * (ray_exit(p.a, p.pose_a, p.b, p.pose_b.rotation, u) - delta);
  for (const Vec3& x : p.a.vertices()) p.wa.push_back(p.pose_a.apply(x));
  for (const Vec3& x : p.b.vertices()) p.wb.push_back(p.pose_b.apply(x));
  return p;
}

// Penetration depth by separating axes: over every face normal of A and B and every edge x edge cross
// product (the only candidates for a facet normal of A - B), the smallest overlap of the projections.
double sat_depth(const WorldPair& p) {
  std::vector<Vec3> axes;
  for (int f = 0; f < p.a.face_count(); ++f) axes.push_back(p.pose_a.rotation * p.a.face_normal(f));
  for (int f = 0; f < p.b.face_count(); ++f) axes.push_back(p.pose_b.rotation * p.b.face_normal(f));
  for (const auto& ea : p.a.edges())
    for (const auto& eb : p.b.edges()) {
      const Vec3 c = (p.wa[static_cast<std::size_t>(ea[1])] - p.wa[static_cast<std::size_t>(ea[0])])
                         .cross(p.wb[static_cast<std::size_t>(eb[1])] - p.wb[static_cast<std::size_t>(eb[0])]);
      if (c.norm() > 1e-9) axes.push_back(c.normalized());
    }
  double depth = std::numeric_limits<double>::infinity();
  for (const Vec3& n0 : axes)
    for (double s : {1.0, -1.0}) {
      const Vec3 n = s * n0;
      double max_a = -1e300, min_b = 1e300;
      for (const Vec3& x : p.wa) max_a = std::max(max_a, n.dot(x));
      for (const Vec3& x : p.wb) min_b = std::min(min_b, n.dot(x));
      depth = std::min(depth, max_a - min_b);
    }
  return depth;
}

// Distance between segments p0p1 and q0q1 (Ericson, Real-Time Collision Detection, Sec. 5.1.9).
double segment_distance(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1) {
  const Vec3 d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  const double c = d1.dot(r), b = d1.dot(d2), denom = a * e - b * b;
  double s = denom > 0.0 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
  double t = (b * s + f) / e;
  if (t < 0.0) {
    t = 0.0;
    s = std::clamp(-c / a, 0.0, 1.0);
  } else if (t > 1.0) {
    t = 1.0;
    s = std::clamp((b - c) / a, 0.0, 1.0);
  }
  return ((p0 + s * d1) - (q0 + t * d2)).norm();
}

// Distance from x to the convex polygon face f of a world-vertex polyhedron (inside: plane distance,
// outside: the nearest boundary edge).
double point_face_distance(const Vec3& x, const ConvexPolyhedron& s, const std::vector<Vec3>& w, const Vec3& n,
                           int f) {
  const IndexRange loop = s.face(f);
  const Vec3& o = w[static_cast<std::size_t>(loop[0])];
  bool inside = true;
  for (int k = 0; k < loop.size(); ++k) {
    const Vec3& v0 = w[static_cast<std::size_t>(loop[k])];
    const Vec3& v1 = w[static_cast<std::size_t>(loop[(k + 1) % loop.size()])];
    if ((v1 - v0).cross(x - v0).dot(n) < 0.0) inside = false;
  }
  if (inside) return std::abs(n.dot(x - o));
  double best = 1e300;
  for (int k = 0; k < loop.size(); ++k) {
    const Vec3& v0 = w[static_cast<std::size_t>(loop[k])];
    const Vec3& v1 = w[static_cast<std::size_t>(loop[(k + 1) % loop.size()])];
    best = std::min(best, segment_distance(x, x, v0, v1));
  }
  return best;
}

// Distance of two disjoint convex polyhedra: the minimum over vertex-face, face-vertex and edge-edge pairs.
double brute_distance(const WorldPair& p) {
  double best = 1e300;
  for (int f = 0; f < p.b.face_count(); ++f)
    for (const Vec3& x : p.wa)
      best = std::min(best, point_face_distance(x, p.b, p.wb, p.pose_b.rotation * p.b.face_normal(f), f));
  for (int f = 0; f < p.a.face_count(); ++f)
    for (const Vec3& x : p.wb)
      best = std::min(best, point_face_distance(x, p.a, p.wa, p.pose_a.rotation * p.a.face_normal(f), f));
  for (const auto& ea : p.a.edges())
    for (const auto& eb : p.b.edges())
      best = std::min(best, segment_distance(p.wa[static_cast<std::size_t>(ea[0])], p.wa[static_cast<std::size_t>(ea[1])],
                                             p.wb[static_cast<std::size_t>(eb[0])], p.wb[static_cast<std::size_t>(eb[1])]));
  return best;
}

// On grains of diameter about 2 the brute-force references are exact up to rounding: 1e-12 in length.
constexpr double kGrainExact = 1e-12;

TEST(Oracle, RandomGrainsDepthEqualsSeparatingAxes) {
  for (std::uint64_t seed = 0; seed < 12; ++seed) {
    const double delta = 0.02 + 0.03 * static_cast<double>(seed);  // 1% to 20% of the diameter
    const WorldPair p = random_pair(seed, delta);
    const ContactResult r = oracle_contact(p.a, p.pose_a, p.b, p.pose_b);
    ASSERT_EQ(r.status, ContactStatus::kOk);
    const double depth = sat_depth(p);
    ASSERT_GT(depth, 0.0);
    EXPECT_NEAR(-r.gap, depth, kGrainExact) << "seed " << seed;
    EXPECT_LE(-r.gap, delta + kGrainExact);  // the construction's own axis is an upper bound
    // Pushing B along the normal by the depth leaves the pair touching, not overlapping.
    Pose moved = p.pose_b;
    moved.translation += (-r.gap) * r.normal;
    const ContactResult after = oracle_contact(p.a, p.pose_a, p.b, moved);
    EXPECT_NEAR(after.gap, 0.0, kGrainExact) << "seed " << seed;
  }
}

TEST(Oracle, RandomGrainsDistanceEqualsAllFeaturePairs) {
  for (std::uint64_t seed = 100; seed < 108; ++seed) {
    const double delta = -0.01 - 0.05 * static_cast<double>(seed - 100);
    const WorldPair p = random_pair(seed, delta);
    const ContactResult r = oracle_contact(p.a, p.pose_a, p.b, p.pose_b);
    ASSERT_EQ(r.status, ContactStatus::kOk);
    EXPECT_NEAR(r.gap, brute_distance(p), kGrainExact) << "seed " << seed;
    // Moving B back along -normal by the gap makes it touch.
    Pose moved = p.pose_b;
    moved.translation -= r.gap * r.normal;
    EXPECT_NEAR(oracle_contact(p.a, p.pose_a, p.b, moved).gap, 0.0, kGrainExact);
  }
}

TEST(Oracle, SwapSymmetry) {
  for (std::uint64_t seed = 200; seed < 206; ++seed) {
    const double delta = seed % 2 == 0 ? 0.15 : -0.1;
    const WorldPair p = random_pair(seed, delta);
    const ContactResult ab = oracle_contact(p.a, p.pose_a, p.b, p.pose_b);
    const ContactResult ba = oracle_contact(p.b, p.pose_b, p.a, p.pose_a);
    ASSERT_EQ(ab.status, ContactStatus::kOk);
    ASSERT_EQ(ba.status, ContactStatus::kOk);
    EXPECT_NEAR(ab.gap, ba.gap, kGrainExact);
    EXPECT_NEAR((ab.normal + ba.normal).norm(), 0.0, 1e-9);
    // The witness is the midpoint of the same pair of surface points, up to a different choice among
    // equivalent decompositions, which random grains (no parallel features) do not have.
    EXPECT_NEAR((ab.points[0].position - ba.points[0].position).norm(), 0.0, 1e-9);
  }
}

TEST(Oracle, DeterministicBits) {
  const WorldPair p = random_pair(300, 0.1);
  const ContactResult r1 = oracle_contact(p.a, p.pose_a, p.b, p.pose_b);
  const ContactResult r2 = oracle_contact(p.a, p.pose_a, p.b, p.pose_b);
  EXPECT_EQ(std::memcmp(&r1.gap, &r2.gap, sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(r1.normal.data(), r2.normal.data(), 3 * sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(r1.points[0].position.data(), r2.points[0].position.data(), 3 * sizeof(double)), 0);
}

}  // namespace
}  // namespace crush::ref
