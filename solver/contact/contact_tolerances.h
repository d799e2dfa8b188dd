// Tolerances of the narrow phase (common plane, walls), each with its meaning and unit.
// Lengths are fractions of a length scale named in the comment (usually the pair's size
// s = max(circumscribed radius of A, of B)), unless the name says otherwise.
#pragma once

namespace crush::contact_tol {

// Two support values (or face separations) closer than this fraction of s are treated as ties by the
// optimality certificates (a tie is resolved by a further, exact test, never by a guess). Unit: fraction of s.
inline constexpr double kTie = 1e-13;

// A direction or cross product shorter than this (relative, unit: ratio of |a x b| to |a||b|) is treated as
// parallel: an edge pair whose cross product is that short does not define an axis of its own (it is covered by
// the face normals adjacent to those edges).
inline constexpr double kParallel = 1e-12;

// Manifold, edge-edge: two support edges whose directions make a sine below this are parallel (line contact,
// two points at the ends of their common stretch) rather than crossing (one point). Unit: sine of the angle.
inline constexpr double kEdgeParallel = 1e-6;

// Manifold: two contact points closer than this fraction of s are merged. Unit: fraction of s.
// 1e-6, not a rounding-level value: two identical cube faces rotated by 1e-10 rad clip to an octagon
// whose vertices pair up 1e-10 s apart; such near-duplicates carry no independent moment arm but make
// the Delassus matrix nearly singular, and Gauss-Seidel then needed 10^5 sweeps on a two-cube stack.
inline constexpr double kSamePoint = 1e-6;

// GJK distance: stop when the duality gap |v|^2 - v . w is below this fraction of |v|^2 (the
// distance is then known to a relative 1e-14/2; on polytopes GJK usually stops earlier, exactly, when the
// support point is already in the simplex). Unit: ratio. The default of CommonPlaneOptions::gjk_tolerance.
inline constexpr double kGjkRelative = 1e-14;

// GJK distance, absolute part of the stop test: the lower bound v . w / |v| within this fraction of s of
// the upper bound |v| also stops. This is the rounding level of v . w (|w| ~ s): without it, at gaps of
// ~1e-9 s the relative test can never pass, GJK adds a point coplanar with its triangle, and the flat
// tetrahedron's sign tests may then claim the origin inside. Unit: fraction of s.
inline constexpr double kGjkAbsolute = 1e-15;

// Below this separation (fraction of s) GJK's closest points are considered touching and the pair is
// handed to the penetration search, which is exact at zero depth. Unit: fraction of s.
inline constexpr double kTouching = 1e-12;

// EPA stops when the support value along the closest face's normal exceeds that face's plane offset by
// at most this fraction of s: the depth is then bracketed to within it (certificate). Unit: fraction of s.
// The default of CommonPlaneOptions::tolerance.
inline constexpr double kEpaStop = 1e-13;

// Warm start: a cached EPA polytope, re-evaluated after the bodies moved, is reused only if it is still
// convex to within this fraction of s (every neighbour's far vertex at most this far above a face plane).
// Unit: fraction of s.
inline constexpr double kConvexSlack = 1e-12;

// Manifold: clipped incident points whose own gap lies within manifold_tolerance * s of the pair's gap
// join the manifold (CommonPlaneOptions::manifold_tolerance is the fraction; this is its default).
inline constexpr double kManifoldDefault = 1e-6;

// Wall contact: vertices within this fraction of the grain's size of the deepest vertex form the
// manifold (point / line / area). Unit: fraction of the grain's circumscribed radius.
inline constexpr double kWallManifold = 1e-6;

}  // namespace crush::contact_tol
