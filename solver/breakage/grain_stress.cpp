#include "solver/breakage/grain_stress.h"

#include <cmath>

#include "solver/geometry/mass_properties.h"

namespace crush {

StressState stress_state_from_tensor(const Mat3& tensor) {
  StressState s;
  if (!tensor.allFinite()) {
    s.status = BreakageStatus::kNonFiniteInput;
    return s;
  }
  s.raw = tensor;
  // "To ensure the moment equilibrium ... averaging opposite nondiagonal components" (Sec. II B).
  s.tensor = 0.5 * (tensor + tensor.transpose());
  // principal_frame (solver/geometry) sorts descending, i.e. sigma1 >= sigma2 >= sigma3, and fixes the
  // sign of each axis deterministically. Its axes are only defined up to rotation within a repeated
  // eigenvalue; split_plane.h treats the fully isotropic case by name.
  principal_frame(s.tensor, s.principal, s.axes);
  return s;
}

StressState grain_stress(const std::vector<ContactLoad>& contacts, const Vec3& centroid, double volume) {
  StressState s;
  s.contact_count = static_cast<int>(contacts.size());
  if (!std::isfinite(volume) || !(volume > 0.0)) {
    s.status = BreakageStatus::kInvalidVolume;
    return s;
  }
  if (!centroid.allFinite()) {
    s.status = BreakageStatus::kNonFiniteInput;
    return s;
  }
  Mat3 sum = Mat3::Zero();
  for (const ContactLoad& c : contacts) {
    if (!c.point.allFinite() || !c.force.allFinite()) {
      s.status = BreakageStatus::kNonFiniteInput;
      return s;
    }
    const Vec3 l = c.point - centroid;   // the contact vector (docs/model.md, "Lever arm")
    sum += l * c.force.transpose();      // Eq. (2): (l (x) F)_ij = l_i F_j
  }
  StressState out = stress_state_from_tensor(sum / volume);
  out.contact_count = s.contact_count;
  return out;
}

StressState grain_stress_from_impulses(const std::vector<ContactImpulse>& contacts, double dt, const Vec3& centroid,
                                       double volume) {
  if (!std::isfinite(dt) || !(dt > 0.0)) {
    StressState s;
    s.status = BreakageStatus::kInvalidTimeStep;
    s.contact_count = static_cast<int>(contacts.size());
    return s;
  }
  std::vector<ContactLoad> loads;
  loads.reserve(contacts.size());
  for (const ContactImpulse& c : contacts) loads.push_back({c.point, c.impulse / dt});
  return grain_stress(loads, centroid, volume);
}

}  // namespace crush
