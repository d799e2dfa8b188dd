// Basic numeric types shared by all of solver/. Everything is double precision: the contact and
// mass-property tolerances (1e-12 relative) leave no room for float.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace crush {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

// A rigid placement x_world = rotation * x_body + translation.
struct Pose {
  Quat rotation = Quat::Identity();
  Vec3 translation = Vec3::Zero();

  Vec3 apply(const Vec3& x) const { return rotation * x + translation; }
  Vec3 apply_inverse(const Vec3& x) const { return rotation.conjugate() * (x - translation); }
};

}  // namespace crush
