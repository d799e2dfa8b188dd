// "libccd_gjk_epa" and "libccd_mpr": libccd 2.1 (double build, CCD_DOUBLE) ccdGJKPenetration and
// ccdMPRPenetration on support functions over each body's vertex array.
//
// Conventions found on this machine (tests/reference/contact_methods_test.cpp, KnownCaseConventions):
// `dir` is the unit direction in which obj2 (B) must move by `depth` to just touch obj1 (A), i.e. the normal
// from A to B; `depth` is positive; `pos` is in world coordinates. Used as is.
//
// libccd has no distance query: for a pair it finds apart (return value -1) the result is status kOk, type
// kNone and gap = +infinity, meaning "separated, distance not measured" (contact-check counts that as no gap
// measurement for separated pairs, not as an error). Return -2 (allocation failure) is kMethodFailed.
// libccd's tolerances are left at their defaults (CCD_INIT: epa_tolerance and mpr_tolerance absolute 1e-4),
// since that is what its users get; only the iteration cap is finite (see kLibccdMaxIterations).
// libccd reports no iteration counts: `iterations` stays 0.
#include <limits>
#include <vector>

#include <ccd/ccd.h>
#include <ccd/vec3.h>

#include "reference/contact_method.h"

namespace crush::ref {
namespace {

// CCD_INIT leaves max_iterations at (unsigned long)-1, i.e. unbounded. A cap keeps a degenerate pair from
// hanging a benchmark; libccd cannot tell "cap reached" from "apart" (both return -1), so a capped pair would
// read as separated. 1000 is far beyond the tens of iterations GJK takes on 30-vertex hulls. Unit: iterations.
constexpr unsigned long kLibccdMaxIterations = 1000;

class LibccdShape final : public PreparedShape {
 public:
  explicit LibccdShape(const ConvexPolyhedron& s) : PreparedShape(s) {}
};

// What libccd's callbacks see of one body: its body-frame vertices and pose.
struct CcdBody {
  const ConvexPolyhedron* shape;
  Mat3 rotation;
  Vec3 translation;
  Vec3 centre_world;
};

// Support point in world coordinates: the direction goes to the body frame, the exhaustive vertex search
// runs there, the vertex comes back to the world frame.
void ccd_support(const void* obj, const ccd_vec3_t* dir, ccd_vec3_t* out) {
  const auto* body = static_cast<const CcdBody*>(obj);
  const Vec3 d_world(dir->v[0], dir->v[1], dir->v[2]);
  const Vec3 x = body->rotation * body->shape->support(body->rotation.transpose() * d_world) + body->translation;
  ccdVec3Set(out, x.x(), x.y(), x.z());
}

// MPR's interior point: the mean of the vertices (as FCL does), in world coordinates.
void ccd_center(const void* obj, ccd_vec3_t* out) {
  const auto* body = static_cast<const CcdBody*>(obj);
  ccdVec3Set(out, body->centre_world.x(), body->centre_world.y(), body->centre_world.z());
}

CcdBody make_body(const ConvexPolyhedron& s, const Pose& p) {
  CcdBody b{&s, p.rotation.normalized().toRotationMatrix(), p.translation, Vec3::Zero()};
  Vec3 mean = Vec3::Zero();
  for (const Vec3& v : s.vertices()) mean += v;
  mean /= static_cast<double>(s.vertex_count());
  b.centre_world = b.rotation * mean + b.translation;
  return b;
}

class LibccdMethod final : public ContactMethod {
 public:
  explicit LibccdMethod(bool mpr) : mpr_(mpr) {}
  std::string name() const override { return mpr_ ? "libccd_mpr" : "libccd_gjk_epa"; }
  std::unique_ptr<PreparedShape> prepare(const ConvexPolyhedron& body_shape) const override {
    return std::make_unique<LibccdShape>(body_shape);
  }
  ContactResult query(const PreparedShape& a, const Pose& pose_a, const PreparedShape& b, const Pose& pose_b,
                      PairCache* /*cache*/) const override {
    ContactResult r;
    if (!dynamic_cast<const LibccdShape*>(&a) || !dynamic_cast<const LibccdShape*>(&b) ||
        !detail::pose_is_finite(pose_a) || !detail::pose_is_finite(pose_b) || a.shape().vertex_count() < 1 ||
        b.shape().vertex_count() < 1) {
      r.status = ContactStatus::kInvalidInput;
      return r;
    }
    const CcdBody body_a = make_body(a.shape(), pose_a), body_b = make_body(b.shape(), pose_b);
    ccd_t ccd;
    CCD_INIT(&ccd);
    ccd.support1 = ccd_support;
    ccd.support2 = ccd_support;
    ccd.center1 = ccd_center;
    ccd.center2 = ccd_center;
    ccd.max_iterations = kLibccdMaxIterations;

    ccd_real_t depth = 0.0;
    ccd_vec3_t dir, pos;
    ccdVec3Set(&dir, 0.0, 0.0, 0.0);
    ccdVec3Set(&pos, 0.0, 0.0, 0.0);
    const int rc = mpr_ ? ccdMPRPenetration(&body_a, &body_b, &ccd, &depth, &dir, &pos)
                        : ccdGJKPenetration(&body_a, &body_b, &ccd, &depth, &dir, &pos);
    if (rc == -1) {  // apart (libccd measures no distance)
      r.status = ContactStatus::kOk;
      r.type = ContactType::kNone;
      r.gap = std::numeric_limits<double>::infinity();
      return detail::checked(r, true);
    }
    if (rc != 0) {
      r.status = ContactStatus::kMethodFailed;
      return r;
    }
    r.status = ContactStatus::kOk;
    r.type = ContactType::kPoint;
    r.normal = Vec3(dir.v[0], dir.v[1], dir.v[2]);
    r.gap = -depth;
    r.add_point(Vec3(pos.v[0], pos.v[1], pos.v[2]), -depth);
    return detail::checked(r, false);
  }

 private:
  bool mpr_;
};

}  // namespace

std::unique_ptr<ContactMethod> detail::make_libccd_method(bool mpr) { return std::make_unique<LibccdMethod>(mpr); }

}  // namespace crush::ref
