// Cutting a convex polyhedron by a plane into two convex polyhedra (the split-cell step of breakage).
#pragma once

#include <cstdint>
#include <vector>

#include "solver/common/types.h"
#include "solver/geometry/polygon.h"
#include "solver/geometry/polyhedron.h"

namespace crush {

enum class SplitStatus : std::uint8_t {
  kOk = 0,
  kInvalidPlane,        // zero or non-finite normal, non-finite point
  kPlaneMissesBody,     // all vertices on one side (or on the plane): nothing to cut
  kPartBelowMinVolume,  // a part's volume below the caller's minimum (named parameter of the rule)
  kDegenerateHull,      // a part failed the polyhedron checks (e.g. a cut through a vertex that leaves a sliver)
};
const char* to_string(SplitStatus s);

struct SplitResult {
  SplitStatus status = SplitStatus::kInvalidPlane;
  ConvexPolyhedron below;          // the part where normal . (x - point) <= 0
  ConvexPolyhedron above;          // the part where normal . (x - point) >= 0
  std::vector<Vec3> cut_polygon;   // the cut, counter-clockwise seen along +normal
  double cut_area = 0.0;           // area of cut_polygon (the new fracture surface, counted once)
};

// Splits p by the plane through `point` with normal `normal` (need not be unit). Vertices within
// tol::kSplitOnPlane * d of the plane are taken as on it. min_volume >= 0 is absolute.
SplitResult split_by_plane(const ConvexPolyhedron& p, const Vec3& normal, const Vec3& point, double min_volume = 0.0);

}  // namespace crush
