#include "solver/geometry/polygon.h"

#include <algorithm>

namespace crush {

void order_polygon_ccw(std::vector<int>& indices, const std::vector<Vec3>& points, const Vec3& normal) {
  if (indices.size() < 3) return;
  Vec3 centre = Vec3::Zero();
  for (int i : indices) centre += points[static_cast<std::size_t>(i)];
  centre /= static_cast<double>(indices.size());
  // In-plane basis (u, w), u towards the first vertex; angles split into two half-turns so that the
  // cross-product comparison is a strict weak order.
  Vec3 u = points[static_cast<std::size_t>(indices[0])] - centre;
  u -= normal * normal.dot(u);
  const double un = u.norm();
  if (!(un > 0.0)) return;
  u /= un;
  const Vec3 w = normal.cross(u);
  auto half = [&](int i) {
    const Vec3 r = points[static_cast<std::size_t>(i)] - centre;
    const double y = w.dot(r), x = u.dot(r);
    return (y > 0.0 || (y == 0.0 && x > 0.0)) ? 0 : 1;
  };
  std::sort(indices.begin(), indices.end(), [&](int a, int b) {
    const int ha = half(a), hb = half(b);
    if (ha != hb) return ha < hb;
    const Vec3 ra = points[static_cast<std::size_t>(a)] - centre;
    const Vec3 rb = points[static_cast<std::size_t>(b)] - centre;
    const double c = normal.dot(ra.cross(rb));
    if (c != 0.0) return c > 0.0;
    return a < b;
  });
}

Vec3 polygon_vector_area(const std::vector<Vec3>& polygon) {
  Vec3 a = Vec3::Zero();
  const std::size_t n = polygon.size();
  if (n < 3) return a;
  // Relative to the first vertex: exact for planar polygons and free of far-origin cancellation.
  const Vec3& o = polygon[0];
  for (std::size_t k = 1; k + 1 < n; ++k) a += (polygon[k] - o).cross(polygon[k + 1] - o);
  return 0.5 * a;
}

double polygon_area(const std::vector<Vec3>& polygon) { return polygon_vector_area(polygon).norm(); }

}  // namespace crush
