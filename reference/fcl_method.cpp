// "fcl_libccd" and "fcl_indep": FCL 0.7 (Debian libfcl-dev) convex-convex collision on fcl::Convexd.
//
// Overlap: fcl::collide with enable_contact and one contact; apart: fcl::distance with nearest points (same
// GJK solver) for the gap, the normal being the direction between the two nearest points.
//
// Conventions found on this machine (tests/reference/contact_methods_test.cpp, KnownCaseConventions):
//   - GST_LIBCCD: Contact::normal is in the world frame and points from o1 (A) to o2 (B), as documented;
//     penetration_depth is positive. Used as is.
//   - GST_INDEP: Contact::normal comes back expressed in o1's (A's) body frame and penetration_depth is
//     negative (A rotated 90 degrees about z, B offset along world +x: normal (0, -1, 0), depth -0.1).
//     We rotate the normal by A's rotation and negate the depth; nothing else is corrected, so the
//     solver's own wrong answers (deep pairs, aligned cubes) are measured as they are.
//   - fcl::distance: min_distance is the distance; nearest_points[0] on A and [1] on B, both in the
//     world frame, for both solvers.
// FCL reports no iteration counts: `iterations` stays 0.
#include <exception>
#include <limits>
#include <memory>
#include <vector>

#include <fcl/geometry/shape/convex.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>

#include "reference/contact_method.h"

namespace crush::ref {
namespace {

class FclShape final : public PreparedShape {
 public:
  explicit FclShape(const ConvexPolyhedron& s) : PreparedShape(s) {
    auto vertices = std::make_shared<std::vector<fcl::Vector3d>>(s.vertices().begin(), s.vertices().end());
    // FCL's face list: [n, i0, ..., i_{n-1}, n, ...], outward counter-clockwise like ours.
    auto faces = std::make_shared<std::vector<int>>();
    for (int f = 0; f < s.face_count(); ++f) {
      const IndexRange loop = s.face(f);
      faces->push_back(loop.size());
      for (int v : loop) faces->push_back(v);
    }
    convex_ = std::make_shared<fcl::Convexd>(vertices, s.face_count(), faces);
    convex_->computeLocalAABB();
  }
  const fcl::Convexd* convex() const { return convex_.get(); }

 private:
  std::shared_ptr<fcl::Convexd> convex_;
};

fcl::Transform3d to_fcl(const Pose& p) {
  fcl::Transform3d t = fcl::Transform3d::Identity();
  t.linear() = p.rotation.normalized().toRotationMatrix();
  t.translation() = p.translation;
  return t;
}

class FclMethod final : public ContactMethod {
 public:
  explicit FclMethod(bool independent) : independent_(independent) {}
  std::string name() const override { return independent_ ? "fcl_indep" : "fcl_libccd"; }
  std::unique_ptr<PreparedShape> prepare(const ConvexPolyhedron& body_shape) const override {
    return std::make_unique<FclShape>(body_shape);
  }
  ContactResult query(const PreparedShape& a, const Pose& pose_a, const PreparedShape& b, const Pose& pose_b,
                      PairCache* /*cache*/) const override {
    ContactResult r;
    const auto* fa = dynamic_cast<const FclShape*>(&a);
    const auto* fb = dynamic_cast<const FclShape*>(&b);
    if (!fa || !fb || !detail::pose_is_finite(pose_a) || !detail::pose_is_finite(pose_b)) {
      r.status = ContactStatus::kInvalidInput;
      return r;
    }
    const fcl::GJKSolverType solver = independent_ ? fcl::GST_INDEP : fcl::GST_LIBCCD;
    const fcl::Transform3d ta = to_fcl(pose_a), tb = to_fcl(pose_b);
    try {
      fcl::CollisionRequestd request(1, true);
      request.gjk_solver_type = solver;
      fcl::CollisionResultd result;
      fcl::collide(fa->convex(), ta, fb->convex(), tb, request, result);
      if (result.isCollision()) {
        const fcl::Contactd& c = result.getContact(0);
        Vec3 normal = c.normal;
        double depth = c.penetration_depth;
        if (independent_) {  // documented convention difference of GST_INDEP (see the file comment)
          normal = ta.linear() * normal;
          depth = -depth;
        }
        r.status = ContactStatus::kOk;
        r.type = ContactType::kPoint;
        r.normal = normal;
        r.gap = -depth;
        r.add_point(c.pos, -depth);
        return detail::checked(r, false);
      }
      fcl::DistanceRequestd drequest(true);
      drequest.gjk_solver_type = solver;
      fcl::DistanceResultd dresult;
      fcl::distance(fa->convex(), ta, fb->convex(), tb, drequest, dresult);
      const double dist = dresult.min_distance;
      const Vec3 pa = dresult.nearest_points[0], pb = dresult.nearest_points[1];
      const Vec3 ab = pb - pa;
      // collide said apart but distance says in contact (FCL's "-1"), or no direction between the nearest
      // points: the two queries disagree, which is a failure, not a gap.
      if (!(dist > 0.0) || !(ab.norm() > 0.0)) {
        r.status = ContactStatus::kMethodFailed;
        return r;
      }
      r.status = ContactStatus::kOk;
      r.type = ContactType::kPoint;
      r.normal = ab / ab.norm();
      r.gap = dist;
      r.add_point(0.5 * (pa + pb), dist);
      return detail::checked(r, false);
    } catch (const std::exception&) {
      r.status = ContactStatus::kMethodFailed;
      return r;
    }
  }

 private:
  bool independent_;
};

}  // namespace

std::unique_ptr<ContactMethod> detail::make_fcl_method(bool independent_gjk) {
  return std::make_unique<FclMethod>(independent_gjk);
}

}  // namespace crush::ref
