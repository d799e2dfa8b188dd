// "bullet_gjk_epa" and "bullet_clipping": Bullet 3.24 in its double-precision build (BT_USE_DOUBLE_PRECISION,
// BulletCollision-float64, LinearMath-float64) on btConvexHullShape with zero margin.
//
// bullet_gjk_epa: btGjkPairDetector with btVoronoiSimplexSolver and btGjkEpaPenetrationDepthSolver,
// getClosestPoints into a btPointCollector: one point, the exact GJK distance when apart.
// bullet_clipping: btPolyhedralContactClipping::findSeparatingAxis (all face normals and edge x edge axes)
// then clipHullAgainstHull (B's face most anti-parallel to the axis clipped against A's side planes),
// on the hulls' polyhedral features (initializePolyhedralFeatures). A multi-point manifold.
//
// Conventions (Bullet's documented ones, checked in tests/reference/contact_methods_test.cpp,
// KnownCaseConventions): Result::addContactPoint receives normalOnBInWorld pointing from B to A, a point on
// B in world coordinates and a signed distance (negative = penetration); the point on A is
// pointOnB + normalOnB * distance. Our normal is -normalOnB; our contact point is the midpoint
// pointOnB + normalOnB * distance / 2.
//
// findSeparatingAxis measures no distance: a pair it finds apart is status kOk, type kNone, gap = +inf
// ("separated, distance not measured"). An overlapping pair for which the clipping yields no point (a known
// failure on flat slivers) is kMethodFailed. The edge-edge point that findSeparatingAxis itself adds for an
// edge-edge axis is kept, as Bullet's own btConvexConvexAlgorithm keeps it.
#include <cmath>
#include <limits>
#include <memory>

#include <btBulletCollisionCommon.h>
#include <BulletCollision/CollisionShapes/btConvexPolyhedron.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkEpaPenetrationDepthSolver.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkPairDetector.h>
#include <BulletCollision/NarrowPhaseCollision/btPointCollector.h>
#include <BulletCollision/NarrowPhaseCollision/btPolyhedralContactClipping.h>
#include <BulletCollision/NarrowPhaseCollision/btVoronoiSimplexSolver.h>

#include "reference/contact_method.h"

namespace crush::ref {
namespace {

// clipHullAgainstHull keeps clipped points whose signed distance to A's reference face is at most this:
// 0 keeps only penetrating points (no speculative contacts within a breaking threshold). Unit: length.
constexpr btScalar kClippingMaxDistance = 0.0;
// ... and clamps distances below this one up to it; Bullet passes -1e30 (no clamp) when it has no GJK depth.
constexpr btScalar kClippingMinDistance = -1e30;

class BulletShape final : public PreparedShape {
 public:
  BulletShape(const ConvexPolyhedron& s, bool polyhedral) : PreparedShape(s) {
    for (const Vec3& v : s.vertices()) hull_.addPoint(btVector3(v.x(), v.y(), v.z()), false);
    hull_.recalcLocalAabb();
    // Zero margin: the shapes are the polyhedra themselves, not rounded by a collision margin.
    hull_.setMargin(0.0);
    if (polyhedral) polyhedral_ok_ = hull_.initializePolyhedralFeatures() && hull_.getConvexPolyhedron() != nullptr;
  }
  const btConvexHullShape& hull() const { return hull_; }
  bool polyhedral_ok() const { return polyhedral_ok_; }

 private:
  btConvexHullShape hull_;
  bool polyhedral_ok_ = false;
};

btTransform to_bullet(const Pose& p) {
  const Mat3 r = p.rotation.normalized().toRotationMatrix();
  return btTransform(btMatrix3x3(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2)),
                     btVector3(p.translation.x(), p.translation.y(), p.translation.z()));
}

Vec3 to_vec(const btVector3& v) { return Vec3(v.x(), v.y(), v.z()); }

bool valid_pair(const PreparedShape& a, const Pose& pose_a, const PreparedShape& b, const Pose& pose_b,
                const BulletShape*& ba, const BulletShape*& bb) {
  ba = dynamic_cast<const BulletShape*>(&a);
  bb = dynamic_cast<const BulletShape*>(&b);
  return ba && bb && detail::pose_is_finite(pose_a) && detail::pose_is_finite(pose_b);
}

class BulletGjkEpaMethod final : public ContactMethod {
 public:
  std::string name() const override { return "bullet_gjk_epa"; }
  std::unique_ptr<PreparedShape> prepare(const ConvexPolyhedron& body_shape) const override {
    return std::make_unique<BulletShape>(body_shape, false);
  }
  ContactResult query(const PreparedShape& a, const Pose& pose_a, const PreparedShape& b, const Pose& pose_b,
                      PairCache* /*cache*/) const override {
    ContactResult r;
    const BulletShape *ba = nullptr, *bb = nullptr;
    if (!valid_pair(a, pose_a, b, pose_b, ba, bb)) {
      r.status = ContactStatus::kInvalidInput;
      return r;
    }
    btVoronoiSimplexSolver simplex;
    btGjkEpaPenetrationDepthSolver epa;
    btGjkPairDetector detector(&ba->hull(), &bb->hull(), &simplex, &epa);
    btDiscreteCollisionDetectorInterface::ClosestPointInput input;
    input.m_transformA = to_bullet(pose_a);
    input.m_transformB = to_bullet(pose_b);
    btPointCollector out;
    detector.getClosestPoints(input, out, nullptr);
    r.iterations = detector.m_curIter;
    if (!out.m_hasResult) {  // GJK and EPA both gave up
      r.status = ContactStatus::kMethodFailed;
      return r;
    }
    const Vec3 normal_on_b = to_vec(out.m_normalOnBInWorld);
    const double dist = out.m_distance;
    r.status = ContactStatus::kOk;
    r.type = ContactType::kPoint;
    r.normal = -normal_on_b;
    r.gap = dist;
    r.add_point(to_vec(out.m_pointInWorld) + 0.5 * dist * normal_on_b, dist);
    return detail::checked(r, false);
  }
};

// Collects every point Bullet's clipping reports (the manifold); the deepest sets the gap.
struct ManifoldCollector final : public btDiscreteCollisionDetectorInterface::Result {
  ContactResult* result;
  int reported = 0;
  double min_distance = std::numeric_limits<double>::infinity();
  bool finite = true;
  explicit ManifoldCollector(ContactResult* r) : result(r) {}
  void setShapeIdentifiersA(int, int) override {}
  void setShapeIdentifiersB(int, int) override {}
  void addContactPoint(const btVector3& normal_on_b, const btVector3& point_on_b, btScalar distance) override {
    const Vec3 n = to_vec(normal_on_b), p = to_vec(point_on_b);
    finite = finite && n.allFinite() && p.allFinite() && std::isfinite(distance);
    ++reported;
    min_distance = std::min(min_distance, static_cast<double>(distance));
    result->add_point(p + 0.5 * distance * n, distance);  // beyond kMaxContactPoints the rest are dropped
  }
};

class BulletClippingMethod final : public ContactMethod {
 public:
  std::string name() const override { return "bullet_clipping"; }
  bool has_manifold() const override { return true; }
  std::unique_ptr<PreparedShape> prepare(const ConvexPolyhedron& body_shape) const override {
    return std::make_unique<BulletShape>(body_shape, true);
  }
  ContactResult query(const PreparedShape& a, const Pose& pose_a, const PreparedShape& b, const Pose& pose_b,
                      PairCache* /*cache*/) const override {
    ContactResult r;
    const BulletShape *ba = nullptr, *bb = nullptr;
    if (!valid_pair(a, pose_a, b, pose_b, ba, bb)) {
      r.status = ContactStatus::kInvalidInput;
      return r;
    }
    if (!ba->polyhedral_ok() || !bb->polyhedral_ok()) {
      r.status = ContactStatus::kMethodFailed;
      return r;
    }
    const btConvexPolyhedron& pa = *ba->hull().getConvexPolyhedron();
    const btConvexPolyhedron& pb = *bb->hull().getConvexPolyhedron();
    const btTransform ta = to_bullet(pose_a), tb = to_bullet(pose_b);
    ManifoldCollector out(&r);
    btVector3 sep(0, 0, 0);
    if (!btPolyhedralContactClipping::findSeparatingAxis(pa, pb, ta, tb, sep, out)) {
      r.status = ContactStatus::kOk;  // apart; clipping measures no distance
      r.type = ContactType::kNone;
      r.point_count = 0;
      r.gap = std::numeric_limits<double>::infinity();
      return detail::checked(r, true);
    }
    btVertexArray verts_1, verts_2;
    btPolyhedralContactClipping::clipHullAgainstHull(sep, pa, pb, ta, tb, kClippingMinDistance, kClippingMaxDistance,
                                                     verts_1, verts_2, out);
    if (out.reported == 0 || !out.finite) {
      r.status = ContactStatus::kMethodFailed;
      r.point_count = 0;
      return r;
    }
    // sep points from B to A (findSeparatingAxis orients it along centre A - centre B).
    const double len = to_vec(sep).norm();
    r.status = ContactStatus::kOk;
    r.normal = len > 0.0 ? Vec3(-to_vec(sep) / len) : Vec3(Vec3::Constant(std::numeric_limits<double>::quiet_NaN()));
    r.gap = out.min_distance;
    r.type = detail::type_for_point_count(r.point_count);
    return detail::checked(r, false);
  }
};

}  // namespace

std::unique_ptr<ContactMethod> detail::make_bullet_gjk_epa_method() { return std::make_unique<BulletGjkEpaMethod>(); }
std::unique_ptr<ContactMethod> detail::make_bullet_clipping_method() {
  return std::make_unique<BulletClippingMethod>();
}

}  // namespace crush::ref
