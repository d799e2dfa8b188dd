// "common_plane": the in-house Common Plane narrow phase (solver/contact/common_plane.h) behind the
// reference interface. The pair cache holds the previous plane, so a query with a cache is warm from the
// second call on; a null cache gives a cold query.
#include "reference/contact_method.h"

namespace crush::ref {
namespace {

class CommonPlaneShape final : public PreparedShape {
 public:
  explicit CommonPlaneShape(const ConvexPolyhedron& s) : PreparedShape(s) {}
};

class CommonPlaneMethod final : public ContactMethod {
 public:
  std::string name() const override { return "common_plane"; }
  bool has_manifold() const override { return true; }
  std::unique_ptr<PreparedShape> prepare(const ConvexPolyhedron& body_shape) const override {
    return std::make_unique<CommonPlaneShape>(body_shape);
  }
  std::unique_ptr<PairCache> make_cache() const override { return std::make_unique<CommonPlanePairCache>(); }
  ContactResult query(const PreparedShape& a, const Pose& pose_a, const PreparedShape& b, const Pose& pose_b,
                      PairCache* cache) const override {
    if (!detail::pose_is_finite(pose_a) || !detail::pose_is_finite(pose_b)) {
      ContactResult r;
      r.status = ContactStatus::kInvalidInput;
      return r;
    }
    // A cache of another method's type is treated as none (cold query) rather than misread.
    auto* cp = dynamic_cast<CommonPlanePairCache*>(cache);
    CommonPlaneOptions options;
    options.warm_start = cp != nullptr;
    return detail::checked(
        common_plane_contact(a.shape(), pose_a, b.shape(), pose_b, options, cp ? &cp->cache : nullptr), false);
  }
};

}  // namespace

std::unique_ptr<ContactMethod> detail::make_common_plane_method() { return std::make_unique<CommonPlaneMethod>(); }

}  // namespace crush::ref
