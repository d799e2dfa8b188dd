// A rigid grain: its shape in the body frame (centroid at the origin, axes along the principal axes of
// inertia, so the inertia tensor is diagonal there), mass properties, pose and velocities.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>

#include "solver/common/types.h"
#include "solver/geometry/mass_properties.h"
#include "solver/geometry/polyhedron.h"

namespace crush {

struct Body {
  std::int64_t id = -1;   // stable, never reused (children of a split get new ids)
  std::shared_ptr<const ConvexPolyhedron> shape;  // body frame
  double volume = 0.0;
  double mass = 0.0;
  Vec3 inertia = Vec3::Ones();      // principal moments, the body frame's diagonal (density included)
  // 2 x largest vertex distance from the centroid: the bounding sphere about the body origin, which
  // contact margins and the broad phase use. The paper's d (smallest enclosing sphere) is
  // measure_grain(...).circumscribed_diameter, <= this.
  double diameter = 0.0;
  double radius = 0.0;              // diameter / 2
  Pose pose;                        // translation = centroid in the world frame
  Vec3 velocity = Vec3::Zero();
  Vec3 angular_velocity = Vec3::Zero();  // world frame
  int generation = 0;               // splits since the original grain
  std::optional<double> pf_sample;  // per-grain failure probability (random_pf rule), drawn once

  Mat3 rotation() const { return pose.rotation.toRotationMatrix(); }
  // Inverse inertia tensor in the world frame: R diag(1/I) R^T.
  Mat3 inverse_inertia_world() const;
  // Inertia tensor in the world frame: R diag(I) R^T.
  Mat3 inertia_world() const;
  double kinetic_energy() const;
};

// Builds a body from a shape given in any frame: recentres it on its centroid, rotates it to its
// principal axes (the body frame), and places the pose so that the world shape is unchanged.
// Returns false (body untouched) for a shape of non-positive volume or density <= 0.
bool make_body(const ConvexPolyhedron& shape_in_world, double density, Body& body);

}  // namespace crush
