// The exact contact oracle for two convex polyhedra, through their Minkowski difference.
//
// D = A - B = {a - b : a in A, b in B} is the convex hull of all vertex differences a_i - b_j, computed by
// Qhull with triangulated output ("Qt"). Qhull is called directly rather than through crush::convex_hull:
// the oracle needs each corner's pair (i, j), and convex_hull rejects some of these point sets as
// kDegenerateHull (e.g. two corner tetrahedra offset by 0.32 (1, 1, 1), and 5 of 50 random grain pairs).
// A and B overlap exactly when the origin lies inside D. B translated by t meets A exactly when t lies in D
// (A - (B + t) = D - t contains the origin), so:
//   - origin inside D: the penetration depth (minimum translation distance) is the distance from the origin
//     to the nearest facet plane of D, o_min (every facet plane n . x = o has o > 0). B pushed along that
//     facet's outward normal n by o_min just touches A, so n is the normal from A to B. The foot o_min n
//     satisfies every other facet's inequality, so it lies on that facet: a boundary point of D.
//   - origin outside D: the gap is the exact distance from the origin to D, the minimum over all triangles
//     of the hull of the distance to the triangle (not to its plane). With p the closest point of D,
//     B translated by +p just touches A, so B lies on the side of -p as seen from A: the normal from A to
//     B is -p / |p|.
// The witness: the closest point of D is a convex combination of three difference vertices a_i - b_j; the
// same weights on a_i and on b_j give a point a on A and b on B with a - b = p, and the contact point is
// their midpoint. The oracle therefore returns one point (type kPoint), never a manifold.
//
// Everything is computed in a pair-local frame (A's centre subtracted) so that bodies 1e4 diameters from
// the origin keep their precision. Cost: one hull of |A| x |B| points (about 3 ms for 30 x 30 vertices, measured
// here with the second core busy): a test and validation tool, not a narrow phase.
#pragma once

#include "solver/common/types.h"
#include "solver/contact/contact_types.h"
#include "solver/geometry/polyhedron.h"

namespace crush::ref {

namespace oracle_tol {
// Below this distance (fraction of the pair's size s = largest |a_i - b_j|) a separated pair counts as
// touching: the direction -p/|p| is meaningless there and the normal of the nearest facet is used
// instead. Unit: fraction of s.
inline constexpr double kTouching = 1e-13;
}  // namespace oracle_tol

// Shapes given in their body frames with poses (the pair-local frame is A's translation).
ContactResult oracle_contact(const ConvexPolyhedron& a, const Pose& pose_a, const ConvexPolyhedron& b,
                             const Pose& pose_b);

// Shapes given already in world coordinates; the pair-local frame is the mean of A's vertices.
ContactResult oracle_contact(const ConvexPolyhedron& a_world, const ConvexPolyhedron& b_world);

}  // namespace crush::ref
