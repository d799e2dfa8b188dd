#include "reference/contact_method.h"

#include <cmath>

namespace crush::ref {

std::vector<std::string> contact_method_names() {
  return {"common_plane", "fcl_libccd", "fcl_indep", "libccd_gjk_epa", "libccd_mpr",
          "bullet_gjk_epa", "bullet_clipping", "oracle"};
}

std::unique_ptr<ContactMethod> make_contact_method(const std::string& name) {
  if (name == "common_plane") return detail::make_common_plane_method();
  if (name == "fcl_libccd") return detail::make_fcl_method(false);
  if (name == "fcl_indep") return detail::make_fcl_method(true);
  if (name == "libccd_gjk_epa") return detail::make_libccd_method(false);
  if (name == "libccd_mpr") return detail::make_libccd_method(true);
  if (name == "bullet_gjk_epa") return detail::make_bullet_gjk_epa_method();
  if (name == "bullet_clipping") return detail::make_bullet_clipping_method();
  if (name == "oracle") return detail::make_oracle_method();
  return nullptr;
}

namespace detail {

bool pose_is_finite(const Pose& p) {
  return p.translation.allFinite() && p.rotation.coeffs().allFinite() && p.rotation.squaredNorm() > 0.0;
}

ContactResult checked(ContactResult r, bool infinite_gap_allowed) {
  if (r.status != ContactStatus::kOk) return r;
  const double len = r.normal.norm();
  const bool normal_ok = r.normal.allFinite() && std::abs(len - 1.0) <= kNormalLengthSlack;
  const bool gap_ok = std::isfinite(r.gap) ||
                      (infinite_gap_allowed && r.gap > 0.0 && std::isinf(r.gap) && r.type == ContactType::kNone);
  bool points_ok = true;
  for (int k = 0; k < r.point_count; ++k) {
    const ContactPoint& p = r.points[static_cast<std::size_t>(k)];
    points_ok = points_ok && p.position.allFinite() && std::isfinite(p.gap);
  }
  if (!normal_ok || !gap_ok || !points_ok) {
    r.status = ContactStatus::kMethodFailed;
    return r;
  }
  r.normal /= len;
  return r;
}

ContactType type_for_point_count(int n) {
  if (n <= 0) return ContactType::kNone;
  if (n == 1) return ContactType::kPoint;
  if (n == 2) return ContactType::kLine;
  return ContactType::kArea;
}

}  // namespace detail
}  // namespace crush::ref
