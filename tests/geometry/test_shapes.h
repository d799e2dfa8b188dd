// Closed-form test shapes shared by the geometry tests.
#pragma once

#include <vector>

#include "solver/geometry/polyhedron.h"

namespace crush::test {

// Axis-aligned box with half-extents (hx, hy, hz) centred at the origin (crush::make_box).
inline ConvexPolyhedron make_box(double hx, double hy, double hz) { return crush::make_box(Vec3(hx, hy, hz)); }

// Tetrahedron with vertices o, o + a e_x, o + b e_y, o + c e_z.
inline ConvexPolyhedron make_corner_tetrahedron(double a, double b, double c) {
  std::vector<Vec3> v = {{0, 0, 0}, {a, 0, 0}, {0, b, 0}, {0, 0, c}};
  std::vector<std::vector<int>> f = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  ConvexPolyhedron p;
  ConvexPolyhedron::from_faces(v, f, p);
  return p;
}

// Regular octahedron with vertices at distance r on the axes.
inline ConvexPolyhedron make_octahedron(double r) {
  std::vector<Vec3> v = {{r, 0, 0}, {-r, 0, 0}, {0, r, 0}, {0, -r, 0}, {0, 0, r}, {0, 0, -r}};
  std::vector<std::vector<int>> f = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                                     {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  ConvexPolyhedron p;
  ConvexPolyhedron::from_faces(v, f, p);
  return p;
}

}  // namespace crush::test
