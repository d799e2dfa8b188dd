// One small query interface over every narrow-phase method: the in-house common plane and the
// reference codes (FCL with libccd or its independent GJK, libccd GJK+EPA and MPR, Bullet GJK-EPA,
// Bullet's polyhedral clipping) and the exact oracle. Tests, `crushbench contact-check` and the
// benchmarks use only this interface.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "solver/common/types.h"
#include "solver/contact/common_plane.h"
#include "solver/contact/contact_types.h"
#include "solver/geometry/polyhedron.h"

namespace crush::ref {

// A shape converted once into a method's own representation (fcl::Convex, btConvexHullShape, ...),
// in its body frame. Preparation is not part of a query's timing: a simulation prepares each grain once.
class PreparedShape {
 public:
  virtual ~PreparedShape() = default;
  const ConvexPolyhedron& shape() const { return shape_; }

 protected:
  explicit PreparedShape(const ConvexPolyhedron& s) : shape_(s) {}

 private:
  ConvexPolyhedron shape_;
};

// What a method keeps for one pair between queries (the warm start). Methods without one return null.
class PairCache {
 public:
  virtual ~PairCache() = default;
};

class ContactMethod {
 public:
  virtual ~ContactMethod() = default;
  // Stable name used in JSON and charts: "common_plane", "fcl_libccd", "fcl_indep", "libccd_gjk_epa",
  // "libccd_mpr", "bullet_gjk_epa", "bullet_clipping", "oracle".
  virtual std::string name() const = 0;
  // True when the method returns a multi-point manifold (area/line contacts).
  virtual bool has_manifold() const { return false; }
  virtual std::unique_ptr<PreparedShape> prepare(const ConvexPolyhedron& body_shape) const = 0;
  // A fresh cache for one pair, or null when the method keeps none.
  virtual std::unique_ptr<PairCache> make_cache() const { return nullptr; }
  // The contact of A (at pose_a) and B (at pose_b): normal from A to B, signed gap (exact distance when
  // apart where the method computes one), points. `cache` may be null (cold query).
  // Methods that measure no distance (libccd_gjk_epa, libccd_mpr, bullet_clipping) report a pair they find
  // apart as kOk, type kNone, gap = +infinity ("separated, distance not measured"). A library failure (NaN,
  // exception, error return, two queries that disagree) is kMethodFailed; a shape prepared by another
  // method or a non-finite pose is kInvalidInput. Queries are const and keep no state outside `cache`.
  virtual ContactResult query(const PreparedShape& a, const Pose& pose_a, const PreparedShape& b, const Pose& pose_b,
                              PairCache* cache) const = 0;
};

// The common plane's per-pair cache (its last plane), held for the "common_plane" method.
// Exposed so that tests and benchmarks can reset or inspect the warm start.
struct CommonPlanePairCache : PairCache {
  CommonPlaneCache cache;
};

namespace detail {
// One factory per adapter file (reference/*_method.cpp); make_contact_method() dispatches on the name.
std::unique_ptr<ContactMethod> make_common_plane_method();
std::unique_ptr<ContactMethod> make_fcl_method(bool independent_gjk);
std::unique_ptr<ContactMethod> make_libccd_method(bool mpr);
std::unique_ptr<ContactMethod> make_bullet_gjk_epa_method();
std::unique_ptr<ContactMethod> make_bullet_clipping_method();
std::unique_ptr<ContactMethod> make_oracle_method();

// Shared checks of the adapters. A pose with NaN/inf or a zero quaternion is invalid input.
bool pose_is_finite(const Pose& p);
// The last word on a library's answer: a NaN/inf normal or gap, or a normal that is not unit length
// (beyond kNormalLengthSlack), turns the result into kMethodFailed; a valid normal is renormalised.
// `infinite_gap_allowed`: methods that do not measure separation (libccd, Bullet clipping) report a
// separated pair with gap = +inf and type kNone; that alone is not a failure.
ContactResult checked(ContactResult r, bool infinite_gap_allowed);
// |n| may differ from 1 by this much before a normal counts as broken. Unit: ratio.
inline constexpr double kNormalLengthSlack = 1e-6;
// The contact type that goes with n points of a manifold.
ContactType type_for_point_count(int n);
}  // namespace detail

// All method names, in a fixed order (common_plane first, oracle last).
std::vector<std::string> contact_method_names();
// The method of that name, or null for an unknown name.
std::unique_ptr<ContactMethod> make_contact_method(const std::string& name);

}  // namespace crush::ref
