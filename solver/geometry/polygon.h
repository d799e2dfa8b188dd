// Small planar-polygon helpers shared by the hull, the plane split and the contact clipping.
#pragma once

#include <vector>

#include "solver/common/types.h"

namespace crush {

// Sorts the indices of the vertices of a convex planar polygon counter-clockwise around `normal`.
// Uses only dot and cross products (no atan2), so the order is the same on every platform.
void order_polygon_ccw(std::vector<int>& indices, const std::vector<Vec3>& points, const Vec3& normal);

// Area of a planar polygon given in order (either winding): half the norm of the vector area.
double polygon_area(const std::vector<Vec3>& polygon);

// Vector area (Newell): sum of x_k x x_{k+1} / 2; its direction is the polygon's normal.
Vec3 polygon_vector_area(const std::vector<Vec3>& polygon);

}  // namespace crush
