// Exact mass properties of a convex polyhedron by the divergence theorem (sum over the faces of
// tetrahedra against a reference point), and the shape measures the paper uses.
#pragma once

#include "solver/common/types.h"
#include "solver/geometry/polyhedron.h"

namespace crush {

struct MassProperties {
  double volume = 0.0;            // V
  double mass = 0.0;              // density * V
  Vec3 centroid = Vec3::Zero();   // centre of mass (uniform density)
  Mat3 inertia = Mat3::Zero();    // inertia tensor about the centroid, in the vertices' frame, density included
  // Principal moments I1 >= I2 >= I3 (the paper's order) and their unit axes as the columns of
  // principal_axes (a right-handed rotation: body principal frame -> vertices' frame).
  Vec3 principal_moments = Vec3::Zero();
  Mat3 principal_axes = Mat3::Identity();
};

// Exact volume, centroid and inertia. density > 0 scales mass and inertia only.
MassProperties compute_mass_properties(const ConvexPolyhedron& p, double density = 1.0);

// The grain measures of docs/model.md ("Grains and their measures").
struct GrainMeasures {
  MassProperties mass;
  // Extents of the vertices along the principal axes, sorted a <= b <= c (the paper's aspect
  // lengths; lambda = a / c). extent_axes column k is the principal axis of extents[k].
  Vec3 extents = Vec3::Zero();
  Mat3 extent_axes = Mat3::Identity();
  // d, the paper's "diameter of the circumscribed sphere": the diameter of the smallest sphere that
  // encloses the vertices (enclosing_sphere.h). For a hull of points on a generating sphere it is the
  // generating diameter.
  double circumscribed_diameter = 0.0;
  double centroid_diameter = 0.0;             // 2 max |v - centroid| (>= d; the project's reading before)
  double volume_equivalent_diameter = 0.0;    // (6 V / pi)^(1/3)
};

GrainMeasures measure_grain(const ConvexPolyhedron& p, double density = 1.0);

// Principal axes of a symmetric 3x3 tensor, moments sorted descending, axes a right-handed frame
// with a deterministic sign convention (largest component of each axis positive, third = first x second).
void principal_frame(const Mat3& tensor, Vec3& moments_desc, Mat3& axes);

}  // namespace crush
