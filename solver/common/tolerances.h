// The tolerances shared by several modules of solver/ (geometry, checkpoints), each with its meaning and
// unit. A module's own tolerances live beside it: solver/contact/contact_tolerances.h,
// solver/dynamics/friction_tolerances.h, solver/breakage/breakage_tolerances.h (and crush::stats' in
// validation/stats/stats_tolerances.h).
// Lengths are relative to a body's size (its circumscribed diameter d) unless the name says otherwise.
#pragma once

namespace crush::tol {

// Plane split: a vertex whose signed distance to the cut plane is below this fraction of d counts as
// lying on the plane (it is shared by both parts instead of producing a sliver edge). Unit: fraction of d.
inline constexpr double kSplitOnPlane = 1e-10;

// Hull and polygon bookkeeping: two points closer than this fraction of d are the same point.
inline constexpr double kSamePoint = 1e-12;

// A face whose area is below this fraction of d^2 is dropped as degenerate. Unit: fraction of d^2.
inline constexpr double kDegenerateFaceArea = 1e-14;

// Convexity check: a vertex may lie at most this fraction of d outside a face plane. Unit: fraction of d.
inline constexpr double kConvexitySlack = 1e-9;

// Hull input: a point set whose smallest principal extent is below this fraction of its largest is
// reported as (near-)coplanar rather than handed to Qhull. Unit: ratio.
inline constexpr double kHullCoplanarRatio = 1e-9;

// Restoring a shape's stored face planes (checkpoints): a stored unit normal may differ from the one
// recomputed from the vertices by at most this (rotated planes differ in the last bits), and an offset by
// this fraction of d. Beyond it the planes belong to another shape. Unit: ratio / fraction of d.
inline constexpr double kStoredPlaneMatch = 1e-9;

// Smallest enclosing sphere: a point counts as inside a trial sphere when it lies at most this fraction
// of the point set's extent outside it (the support points are on the sphere only up to rounding), and
// four support points whose tetrahedron has a volume below this fraction of extent^3 are treated as
// coplanar. Unit: fraction of the extent / of extent^3.
inline constexpr double kEnclosingSphereSlack = 1e-12;

}  // namespace crush::tol
