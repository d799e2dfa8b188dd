// Convex hull of a point set through Qhull (reentrant libqhull_r), with coplanar facets merged into
// polygonal faces. Degenerate input gets a named status, never a crash or a Qhull exit.
#pragma once

#include <vector>

#include "solver/common/types.h"
#include "solver/geometry/polyhedron.h"

namespace crush {

struct HullResult {
  GeometryStatus status = GeometryStatus::kDegenerateHull;
  ConvexPolyhedron polyhedron;   // valid only when status == kOk
};

HullResult convex_hull(const std::vector<Vec3>& points);

}  // namespace crush
