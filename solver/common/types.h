// Basic numeric types shared by all of solver/. Everything is double precision: the contact and
// mass-property tolerances (1e-12 relative) leave no room for float.
#pragma once

#include <limits>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace crush {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

// The value of a solver parameter that has no default of its own. The physical defaults live in one place,
// the scene (solver/scene/scene.h), and solver/scene/scene_mapping.h copies them into the solver's structs;
// a field left at kUnset is NaN, so a struct used without that mapping fails its validation or stops at a
// non-finite state instead of running with a value nobody chose.
inline constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();

// A rigid placement x_world = rotation * x_body + translation.
struct Pose {
  Quat rotation = Quat::Identity();
  Vec3 translation = Vec3::Zero();

  Vec3 apply(const Vec3& x) const { return rotation * x + translation; }
  Vec3 apply_inverse(const Vec3& x) const { return rotation.conjugate() * (x - translation); }
};

}  // namespace crush
