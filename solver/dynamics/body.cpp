#include "solver/dynamics/body.h"

#include <cmath>

namespace crush {

Mat3 Body::inverse_inertia_world() const {
  const Mat3 r = rotation();
  return r * inertia.cwiseInverse().asDiagonal() * r.transpose();
}

Mat3 Body::inertia_world() const {
  const Mat3 r = rotation();
  return r * inertia.asDiagonal() * r.transpose();
}

double Body::kinetic_energy() const {
  return 0.5 * mass * velocity.squaredNorm() + 0.5 * angular_velocity.dot(inertia_world() * angular_velocity);
}

bool make_body(const ConvexPolyhedron& shape_in_world, double density, Body& body) {
  if (!(density > 0.0)) return false;
  const MassProperties mp = compute_mass_properties(shape_in_world, density);
  if (!(mp.volume > 0.0)) return false;
  // Body frame: x_body = R^T (x_world - c) with R = principal axes (columns), a proper rotation.
  Pose to_body;
  const Mat3 r = mp.principal_axes;
  to_body.rotation = Quat(r.transpose());
  to_body.rotation.normalize();
  to_body.translation = -(r.transpose() * mp.centroid);
  // Rebuilt from its body-frame vertices and faces (not by rotating the face planes), so that a shape
  // restored from a checkpoint's vertices and faces is the same, bit for bit.
  const ConvexPolyhedron moved = shape_in_world.transformed(to_body);
  auto shape = std::make_shared<ConvexPolyhedron>();
  if (ConvexPolyhedron::from_faces(moved.vertices(), moved.face_lists(), *shape) != GeometryStatus::kOk) *shape = moved;
  body.shape = shape;
  body.volume = mp.volume;
  body.mass = mp.mass;
  // Diagonal of the body-frame inertia (exact up to rounding: the frame is the principal one).
  const Mat3 ib = r.transpose() * mp.inertia * r;
  body.inertia = ib.diagonal();
  body.radius = std::sqrt(shape->origin_radius_squared());   // = max_distance_from(0), kept from construction
  body.diameter = 2.0 * body.radius;
  body.pose.rotation = Quat(r);
  body.pose.rotation.normalize();
  body.pose.translation = mp.centroid;
  return true;
}

}  // namespace crush
