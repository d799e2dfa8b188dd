// Every method behind crush::ref::ContactMethod: the registry, the conventions on a known case (two unit
// cubes overlapping by 0.1 along x), the agreement with the exact oracle on random 30-vertex grain pairs
// (with each library's known accuracy as the tolerance), the known failures as expected results, bad input
// and determinism.
#include "reference/contact_method.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "geometry/test_shapes.h"
#include "reference/oracle.h"
#include "solver/common/rng.h"
#include "solver/geometry/random_grain.h"

namespace crush::ref {
namespace {

Pose at(const Vec3& t, const Quat& q = Quat::Identity()) {
  Pose p;
  p.rotation = q;
  p.translation = t;
  return p;
}

double angle_deg(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / M_PI;
}

const std::vector<std::string> kReferenceMethods = {"fcl_libccd", "fcl_indep",      "libccd_gjk_epa", "libccd_mpr",
                                                    "bullet_gjk_epa", "bullet_clipping", "oracle"};
// Methods that measure the distance of a separated pair (the others report gap = +inf, type kNone).
bool measures_distance(const std::string& name) {
  return name == "fcl_libccd" || name == "fcl_indep" || name == "bullet_gjk_epa" || name == "oracle" ||
         name == "common_plane";
}

ContactResult run(const std::string& method, const ConvexPolyhedron& a, const Pose& pa, const ConvexPolyhedron& b,
                  const Pose& pb) {
  const auto m = make_contact_method(method);
  EXPECT_NE(m, nullptr) << method;
  if (!m) return {};
  const auto sa = m->prepare(a), sb = m->prepare(b);
  return m->query(*sa, pa, *sb, pb, nullptr);
}

// ---------------------------------------------------------------- registry

TEST(ContactMethods, RegistryNamesAndOrder) {
  const std::vector<std::string> names = contact_method_names();
  const std::vector<std::string> expected = {"common_plane", "fcl_libccd", "fcl_indep", "libccd_gjk_epa",
                                             "libccd_mpr", "bullet_gjk_epa", "bullet_clipping", "oracle"};
  EXPECT_EQ(names, expected);
  for (const std::string& n : names) {
    const auto m = make_contact_method(n);
    ASSERT_NE(m, nullptr) << n;
    EXPECT_EQ(m->name(), n);
    EXPECT_EQ(m->has_manifold(), n == "common_plane" || n == "bullet_clipping") << n;
    EXPECT_EQ(m->make_cache() != nullptr, n == "common_plane") << n;
  }
  EXPECT_EQ(make_contact_method("gjk"), nullptr);
  EXPECT_EQ(make_contact_method(""), nullptr);
}

// ---------------------------------------------------------------- the known case

// A is turned 90 degrees about z, so that a normal left in A's body frame (world +x is A's -y) shows; B is
// offset slightly in y and z and turned by 0.01 rad about x so that no two faces are exactly aligned (the
// exactly aligned case is a known failure, tested below). True answer: normal +x, gap -0.1.
struct KnownCase {
  ConvexPolyhedron cube = test::make_box(0.5, 0.5, 0.5);
  Pose pa = at(Vec3::Zero(), Quat(Eigen::AngleAxisd(M_PI / 2.0, Vec3::UnitZ())));
  Pose pb = at(Vec3(0.9, 0.05, 0.02), Quat(Eigen::AngleAxisd(0.01, Vec3::UnitX())));
};

TEST(ContactMethods, KnownCaseConventions) {
  const KnownCase k;
  // B's turn about x leaves its x extent unchanged (its face x = 0.4 stays put), so the exact depth is 0.1;
  // the oracle confirms it first.
  const ContactResult exact = oracle_contact(k.cube, k.pa, k.cube, k.pb);
  ASSERT_EQ(exact.status, ContactStatus::kOk);
  EXPECT_NEAR(exact.gap, -0.1, 1e-12);
  EXPECT_NEAR(angle_deg(exact.normal, Vec3::UnitX()), 0.0, 1e-9);
  for (const std::string& name : kReferenceMethods) {
    SCOPED_TRACE(name);
    const ContactResult r = run(name, k.cube, k.pa, k.cube, k.pb);
    ASSERT_EQ(r.status, ContactStatus::kOk);
    ASSERT_GE(r.point_count, 1);
    // Every method gets this one exactly up to rounding (face-face, distinct axis): 1e-9 length, 1e-6 deg.
    EXPECT_NEAR(r.gap, -0.1, 1e-9);
    EXPECT_NEAR(angle_deg(r.normal, Vec3::UnitX()), 0.0, 1e-6);
    for (int i = 0; i < r.point_count; ++i) {
      const Vec3& x = r.points[static_cast<std::size_t>(i)].position;
      // Contact points lie in the overlap slab 0.4 <= x <= 0.5 (midpoints at 0.45 for the methods that
      // return midpoints; libccd and FCL's libccd return MPR/EPA points in the slab too).
      EXPECT_GE(x.x(), 0.4 - 1e-9);
      EXPECT_LE(x.x(), 0.5 + 1e-9);
    }
  }
}

TEST(ContactMethods, KnownCaseApart) {
  KnownCase k;
  k.pb.translation.x() = 1.5;  // 0.5 apart
  for (const std::string& name : kReferenceMethods) {
    SCOPED_TRACE(name);
    const ContactResult r = run(name, k.cube, k.pa, k.cube, k.pb);
    ASSERT_EQ(r.status, ContactStatus::kOk);
    if (measures_distance(name)) {
      EXPECT_NEAR(r.gap, 0.5, 1e-9);
      EXPECT_NEAR(angle_deg(r.normal, Vec3::UnitX()), 0.0, 1e-6);
      EXPECT_EQ(r.type, ContactType::kPoint);
    } else {
      // libccd and Bullet's clipping do not measure separation: "apart, distance not measured".
      EXPECT_TRUE(std::isinf(r.gap) && r.gap > 0.0);
      EXPECT_EQ(r.type, ContactType::kNone);
      EXPECT_EQ(r.point_count, 0);
    }
  }
}

TEST(ContactMethods, BulletClippingGivesTheFaceManifold) {
  const KnownCase k;
  const ContactResult r = run("bullet_clipping", k.cube, k.pa, k.cube, k.pb);
  ASSERT_EQ(r.status, ContactStatus::kOk);
  // B's face x = 0.4 clipped by A's face x = 0.5 (B is offset by 0.05, 0.02: the clipped quad keeps 4 corners).
  // B's face x = 0.4 (turned by 0.01 rad, offset by 0.05, 0.02) clipped by A's face x = 0.5: a pentagon,
  // since B's face corner reaches past A's edge z = 0.5 while A's corner (0.5, 0.5, 0.5) lies inside B's face.
  EXPECT_EQ(r.type, ContactType::kArea);
  EXPECT_EQ(r.point_count, 5);
  for (int i = 0; i < r.point_count; ++i) {
    const ContactPoint& p = r.points[static_cast<std::size_t>(i)];
    EXPECT_NEAR(p.gap, -0.1, 1e-9);
    EXPECT_NEAR(p.position.x(), 0.45, 1e-9);
    EXPECT_LE(std::abs(p.position.y()), 0.5 + 1e-9);  // inside A's face
    EXPECT_LE(std::abs(p.position.z()), 0.5 + 0.03);  // inside B's face (turned, offset 0.02)
  }
}

// ---------------------------------------------------------------- known failures, as expected results

TEST(ContactMethods, KnownFailureAlignedIdenticalCubes) {
  // Identical cubes, faces exactly aligned, B offset along x by 0.9 (true: normal +x, depth 0.1).
  // Known failure (docs/reference_codes.md, "Known hard cases"): Bullet GJK-EPA and FCL independent return depth
  // delta / sqrt(3) with a diagonal normal (54.7 degrees off). This asserts today's behaviour so that a
  // library upgrade that fixes it is noticed (then: move the method to the list of correct ones below).
  const ConvexPolyhedron cube = test::make_box(0.5, 0.5, 0.5);
  const Pose pa = at(Vec3::Zero()), pb = at(Vec3(0.9, 0.0, 0.0));
  // Measured here (Bullet 3.24 float64, FCL 0.7.0): normal (1, -1, 1) / sqrt(3), gap -0.1 / sqrt(3) for both.
  for (const std::string name : {"bullet_gjk_epa", "fcl_indep"}) {
    SCOPED_TRACE(name);
    const ContactResult r = run(name, cube, pa, cube, pb);
    ASSERT_EQ(r.status, ContactStatus::kOk);
    EXPECT_NEAR(angle_deg(r.normal, Vec3::UnitX()), std::acos(1.0 / std::sqrt(3.0)) * 180.0 / M_PI, 1e-6);
    EXPECT_NEAR(r.gap, -0.1 / std::sqrt(3.0), 1e-9);
  }
  // The methods that get it right today, and the oracle.
  for (const std::string name : {"oracle", "bullet_clipping", "libccd_mpr", "fcl_libccd", "libccd_gjk_epa"}) {
    SCOPED_TRACE(name);
    const ContactResult r = run(name, cube, pa, cube, pb);
    ASSERT_EQ(r.status, ContactStatus::kOk);
    EXPECT_NEAR(r.gap, -0.1, 1e-9);
    EXPECT_NEAR(angle_deg(r.normal, Vec3::UnitX()), 0.0, 1e-6);
  }
}

TEST(ContactMethods, KnownFailureExactlyTouchingAlignedCubes) {
  // Identical cubes touching face to face (B at x = 1, gap exactly 0). Known (docs/reference_codes.md): libccd GJK+EPA
  // returns a NaN normal when exactly touching; the adapter turns it into kMethodFailed. Measured here too:
  // FCL with libccd says "no collision" while its distance query says "in contact" (min_distance <= 0), which
  // the adapter reports as kMethodFailed rather than choosing one. Asserted as today's behaviour.
  const ConvexPolyhedron cube = test::make_box(0.5, 0.5, 0.5);
  const Pose pa = at(Vec3::Zero()), pb = at(Vec3(1.0, 0.0, 0.0));
  EXPECT_EQ(run("libccd_gjk_epa", cube, pa, cube, pb).status, ContactStatus::kMethodFailed);
  EXPECT_EQ(run("fcl_libccd", cube, pa, cube, pb).status, ContactStatus::kMethodFailed);
  for (const std::string name : {"oracle", "bullet_gjk_epa", "bullet_clipping", "fcl_indep"}) {
    SCOPED_TRACE(name);
    const ContactResult r = run(name, cube, pa, cube, pb);
    ASSERT_EQ(r.status, ContactStatus::kOk);
    EXPECT_NEAR(r.gap, 0.0, 1e-12);
    EXPECT_NEAR(angle_deg(r.normal, Vec3::UnitX()), 0.0, 1e-6);
  }
}

// ---------------------------------------------------------------- random grain pairs against the oracle

struct GrainPair {
  ConvexPolyhedron a, b;
  Pose pose_a, pose_b;
  double delta;  // overlap along the construction axis (< 0: apart)
};

// The distance from A's centre along u at which B (rotated by qb) just touches A: where the ray leaves the
// boundary of A - B0 (B0: B at the origin), found without a hull, independently of the oracle.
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

// 50 pairs of 30-vertex grains on the paper's ellipsoid (half axes 1, 0.9, 0.85: diameter d about 2), B moved
// from touching along a random axis u: every fifth pair apart by 0.5%-10% of d, the others overlapping by
// 1%-20% of d along u (the penetration depth is at most that).
std::vector<GrainPair> make_pairs() {
  std::vector<GrainPair> pairs;
  Rng rng(2024);
  for (int i = 0; i < 50; ++i) {
    GrainPair p;
    const HullResult ha = random_grain(30, 5000 + 2 * static_cast<std::uint64_t>(i), Vec3(1.0, 0.9, 0.85));
    const HullResult hb = random_grain(30, 5001 + 2 * static_cast<std::uint64_t>(i), Vec3(1.0, 0.9, 0.85));
    EXPECT_EQ(ha.status, GeometryStatus::kOk);
    EXPECT_EQ(hb.status, GeometryStatus::kOk);
    p.a = ha.polyhedron;
    p.b = hb.polyhedron;
    p.delta = i % 5 == 4 ? -rng.uniform(0.01, 0.2) : rng.uniform(0.02, 0.4);
    p.pose_a = at(Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)), rng.rotation());
    p.pose_b.rotation = rng.rotation();
    const Vec3 u = rng.unit_vector();
    p.pose_b.translation = p.pose_a.translation + u * (ray_exit(p.a, p.pose_a, p.b, p.pose_b.rotation, u) - p.delta);
    pairs.push_back(p);
  }
  return pairs;
}

const std::vector<GrainPair>& pairs() {
  static const std::vector<GrainPair> p = make_pairs();
  return p;
}

const std::vector<ContactResult>& oracle_results() {
  static const std::vector<ContactResult> r = [] {
    std::vector<ContactResult> out;
    for (const GrainPair& p : pairs()) out.push_back(oracle_contact(p.a, p.pose_a, p.b, p.pose_b));
    return out;
  }();
  return r;
}

struct Agreement {
  int overlapping = 0, separated = 0;
  int failed = 0;            // status other than kOk
  int missed = 0;            // overlapping pair reported apart (or apart reported overlapping)
  std::vector<double> depth_err;   // |gap - exact| on overlapping pairs, fraction of d = 2
  std::vector<double> angle_err;   // normal angle to the exact one on overlapping pairs, degrees
  std::vector<double> dist_err;    // |gap - exact| on separated pairs (methods that measure it), fraction of d
  double worst(const std::vector<double>& v) const { return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()); }
  double median(std::vector<double> v) const {
    if (v.empty()) return 0.0;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  }
};

constexpr double kDiameter = 2.0;

Agreement compare_with_oracle(const std::string& method) {
  Agreement ag;
  const auto m = make_contact_method(method);
  for (std::size_t i = 0; i < pairs().size(); ++i) {
    const GrainPair& p = pairs()[i];
    const ContactResult& exact = oracle_results()[i];
    EXPECT_EQ(exact.status, ContactStatus::kOk);
    const auto sa = m->prepare(p.a), sb = m->prepare(p.b);
    const ContactResult r = m->query(*sa, p.pose_a, *sb, p.pose_b, nullptr);
    const bool overlap = exact.gap < 0.0;
    (overlap ? ag.overlapping : ag.separated)++;
    if (r.status != ContactStatus::kOk) {
      ++ag.failed;
      continue;
    }
    const bool says_overlap = r.gap < 0.0;
    if (says_overlap != overlap) {
      ++ag.missed;
      continue;
    }
    if (overlap) {
      ag.depth_err.push_back(std::abs(r.gap - exact.gap) / kDiameter);
      ag.angle_err.push_back(angle_deg(r.normal, exact.normal));
    } else if (std::isfinite(r.gap)) {
      ag.dist_err.push_back(std::abs(r.gap - exact.gap) / kDiameter);
    }
  }
  std::printf("[ agreement ] %-16s overlap %d apart %d failed %d missed %d | depth err/d median %.2e max %.2e | "
              "normal deg median %.2e max %.2e | dist err/d max %.2e\n",
              method.c_str(), ag.overlapping, ag.separated, ag.failed, ag.missed, ag.median(ag.depth_err),
              ag.worst(ag.depth_err), ag.median(ag.angle_err), ag.worst(ag.angle_err), ag.worst(ag.dist_err));
  return ag;
}

TEST(ContactMethods, RandomPairsSetIsMixed) {
  int overlapping = 0;
  for (const ContactResult& r : oracle_results()) overlapping += r.gap < 0.0 ? 1 : 0;
  EXPECT_EQ(overlapping, 40);  // the construction's 40 overlapping pairs, 10 apart
}


// What each method is held to on the 50 pairs, from its known accuracy (docs/reference_codes.md) and what was measured
// here (in brackets: depth error as a fraction of d, normal error in degrees, on 40 overlapping pairs; distance
// error on the 10 separated pairs for the methods that measure it). A negative bound is not asserted.
struct Bounds {
  double median_depth, median_angle, max_depth, max_angle, max_dist;
};

void expect_agreement(const std::string& method, const Bounds& b) {
  SCOPED_TRACE(method);
  const Agreement ag = compare_with_oracle(method);
  EXPECT_EQ(ag.overlapping, 40);
  EXPECT_EQ(ag.failed, 0);
  EXPECT_EQ(ag.missed, 0);
  EXPECT_LE(ag.median(ag.depth_err), b.median_depth);
  EXPECT_LE(ag.median(ag.angle_err), b.median_angle);
  if (b.max_depth >= 0.0) {
    EXPECT_LE(ag.worst(ag.depth_err), b.max_depth);
  }
  if (b.max_angle >= 0.0) {
    EXPECT_LE(ag.worst(ag.angle_err), b.max_angle);
  }
  if (b.max_dist >= 0.0) {
    EXPECT_EQ(static_cast<int>(ag.dist_err.size()), ag.separated);
    EXPECT_LE(ag.worst(ag.dist_err), b.max_dist);
  } else {
    EXPECT_TRUE(ag.dist_err.empty());  // no distance measured
  }
}

TEST(ContactMethods, RandomPairsBulletGjkEpa) {
  // Known: matches the exact answer to 1e-13 on random pairs [2e-16 d, 3e-13 deg; dist 4e-17 d].
  expect_agreement("bullet_gjk_epa", {1e-9, 1e-6, 1e-9, 1e-6, 1e-9});
}

TEST(ContactMethods, RandomPairsFclLibccd) {
  // Known: libccd's MPR inside FCL: median exact, but MPR does not seek the minimum translation (p99 normal
  // 35 deg on deep pairs), so only the median is asserted [median 8e-17 d, 5e-14 deg; max 3e-2 d, 34 deg].
  // Distance: FCL's GJK with distance_tolerance 1e-6 [1e-16 d].
  expect_agreement("fcl_libccd", {1e-9, 1e-6, -1.0, -1.0, 1e-6});
}

TEST(ContactMethods, RandomPairsFclIndependent) {
  // Known: even with the frame and sign corrected, many deep pairs wrong [median 3e-16 d, 2e-14 deg; max
  // 8e-2 d, 92 deg]: only the median is asserted. Distance [2e-16 d].
  expect_agreement("fcl_indep", {1e-9, 1e-6, -1.0, -1.0, 1e-6});
}

TEST(ContactMethods, RandomPairsLibccdGjkEpa) {
  // Known: EPA stops at an absolute tolerance of 1e-4 (libccd default), so the worst pairs are off by about
  // that in support distance [median 1e-17 d, 2e-14 deg; max 8e-4 d, 1.4 deg]. No distance measured.
  expect_agreement("libccd_gjk_epa", {1e-9, 1e-6, 1e-2, 5.0, -1.0});
}

TEST(ContactMethods, RandomPairsLibccdMpr) {
  // Known: median exact, p99 normal 2.7 deg shallow, 35 deg deep: only the median is asserted
  // [median 3e-17 d, 3e-14 deg; max 3e-2 d, 34 deg]. No distance measured.
  expect_agreement("libccd_mpr", {1e-9, 1e-6, -1.0, -1.0, -1.0});
}

TEST(ContactMethods, RandomPairsBulletClipping) {
  // Known: the depth is that of the deepest clipped point to one face plane (13-20% off at p99,
  // docs/reference_codes.md); the axis comes from the face normals of Bullet's own merged hull faces and the edge pairs,
  // so it is close but not exact [median 2e-4 d, 1e-2 deg; max 2e-2 d, 6e-2 deg]. No distance measured.
  expect_agreement("bullet_clipping", {1e-3, 0.1, 0.05, 1.0, -1.0});
}

// ---------------------------------------------------------------- bad input, determinism

TEST(ContactMethods, NonFinitePoseIsInvalidInput) {
  const ConvexPolyhedron cube = test::make_box(0.5, 0.5, 0.5);
  Pose bad = at(Vec3(std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0));
  Pose zero_quat = at(Vec3::Zero());
  zero_quat.rotation.coeffs().setZero();
  for (const std::string& name : contact_method_names()) {
    SCOPED_TRACE(name);
    EXPECT_EQ(run(name, cube, at(Vec3::Zero()), cube, bad).status, ContactStatus::kInvalidInput);
    EXPECT_EQ(run(name, cube, zero_quat, cube, at(Vec3::Ones())).status, ContactStatus::kInvalidInput);
  }
}

TEST(ContactMethods, ShapePreparedByAnotherMethodIsInvalidInput) {
  // The library adapters need their own representation; a shape prepared by another method is refused,
  // not misread. (The oracle and the common plane use only the polyhedron, so any prepared shape works.)
  const ConvexPolyhedron cube = test::make_box(0.5, 0.5, 0.5);
  const auto oracle = make_contact_method("oracle");
  const auto foreign = oracle->prepare(cube);
  for (const std::string& name : {std::string("fcl_libccd"), std::string("fcl_indep"), std::string("libccd_gjk_epa"),
                                  std::string("libccd_mpr"), std::string("bullet_gjk_epa"),
                                  std::string("bullet_clipping")}) {
    SCOPED_TRACE(name);
    const auto m = make_contact_method(name);
    const auto own = m->prepare(cube);
    EXPECT_EQ(m->query(*own, at(Vec3::Zero()), *foreign, at(Vec3(0.9, 0, 0)), nullptr).status,
              ContactStatus::kInvalidInput);
  }
}

TEST(ContactMethods, SameQuerySameBits) {
  const GrainPair& p = pairs()[3];
  for (const std::string& name : kReferenceMethods) {
    SCOPED_TRACE(name);
    const auto m = make_contact_method(name);
    const auto sa = m->prepare(p.a), sb = m->prepare(p.b);
    const ContactResult r1 = m->query(*sa, p.pose_a, *sb, p.pose_b, nullptr);
    const ContactResult r2 = m->query(*sa, p.pose_a, *sb, p.pose_b, nullptr);
    ASSERT_EQ(r1.status, ContactStatus::kOk);
    EXPECT_EQ(std::memcmp(&r1.gap, &r2.gap, sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(r1.normal.data(), r2.normal.data(), 3 * sizeof(double)), 0);
    EXPECT_EQ(r1.point_count, r2.point_count);
  }
}

// ---------------------------------------------------------------- the common plane adapter

TEST(ContactMethods, CommonPlaneAdapterForwardsAndKeepsTheCache) {
  // The adapter only forwards to crush::common_plane_contact (tested in tests/contact); here: it runs, its
  // cache is the CommonPlanePairCache, and on the known case its answer is the exact one.
  const KnownCase k;
  const auto m = make_contact_method("common_plane");
  const auto sa = m->prepare(k.cube), sb = m->prepare(k.cube);
  auto cache = m->make_cache();
  auto* cp = dynamic_cast<CommonPlanePairCache*>(cache.get());
  ASSERT_NE(cp, nullptr);
  const ContactResult cold = m->query(*sa, k.pa, *sb, k.pb, nullptr);
  const ContactResult warm1 = m->query(*sa, k.pa, *sb, k.pb, cache.get());
  const ContactResult warm2 = m->query(*sa, k.pa, *sb, k.pb, cache.get());
  for (const ContactResult* r : {&cold, &warm1, &warm2}) {
    ASSERT_EQ(r->status, ContactStatus::kOk) << to_string(r->status);
    EXPECT_NEAR(r->gap, -0.1, 1e-9);
    EXPECT_NEAR(angle_deg(r->normal, Vec3::UnitX()), 0.0, 1e-6);
  }
  EXPECT_TRUE(cp->cache.valid);
}

}  // namespace
}  // namespace crush::ref
