#include "solver/geometry/plane_split.h"

#include <cmath>
#include <map>

#include "solver/common/tolerances.h"
#include "solver/geometry/mass_properties.h"

namespace crush {

const char* to_string(SplitStatus s) {
  switch (s) {
    case SplitStatus::kOk: return "ok";
    case SplitStatus::kInvalidPlane: return "invalid_plane";
    case SplitStatus::kPlaneMissesBody: return "plane_misses_body";
    case SplitStatus::kPartBelowMinVolume: return "part_below_min_volume";
    case SplitStatus::kDegenerateHull: return "degenerate_hull";
  }
  return "unknown";
}

// The cut is made by clipping every face loop against the plane (Sutherland-Hodgman) and closing each
// part with the section polygon. Both parts use the very same crossing points, so they tile the parent
// exactly and their volumes and moments add up to the parent's to rounding.
SplitResult split_by_plane(const ConvexPolyhedron& p, const Vec3& normal_in, const Vec3& point, double min_volume) {
  SplitResult out;
  const double nn = normal_in.norm();
  if (!normal_in.allFinite() || !point.allFinite() || !(nn > 0.0) || !(min_volume >= 0.0)) {
    out.status = SplitStatus::kInvalidPlane;
    return out;
  }
  const Vec3 n = normal_in / nn;
  const int nv = p.vertex_count();
  Vec3 lo = p.vertex(0), hi = p.vertex(0);
  for (const Vec3& v : p.vertices()) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const double eps = tol::kSplitOnPlane * (hi - lo).norm();

  std::vector<double> dist(static_cast<std::size_t>(nv));
  std::vector<int> side(static_cast<std::size_t>(nv));
  int n_below = 0, n_above = 0;
  for (int i = 0; i < nv; ++i) {
    const double d = n.dot(p.vertex(i) - point);
    dist[static_cast<std::size_t>(i)] = d;
    const int s = d > eps ? 1 : (d < -eps ? -1 : 0);
    side[static_cast<std::size_t>(i)] = s;
    n_below += s < 0;
    n_above += s > 0;
  }
  if (n_below == 0 || n_above == 0) {
    out.status = SplitStatus::kPlaneMissesBody;
    return out;
  }

  // Shared point table: original vertices first, then one crossing point per crossing edge.
  std::vector<Vec3> pts(p.vertices());
  std::map<std::pair<int, int>, int> crossing;  // edge (lo, hi) -> point index
  auto crossing_point = [&](int a, int b) {
    const int i = std::min(a, b), j = std::max(a, b);
    auto it = crossing.find({i, j});
    if (it != crossing.end()) return it->second;
    const double di = dist[static_cast<std::size_t>(i)], dj = dist[static_cast<std::size_t>(j)];
    const double t = di / (di - dj);
    pts.push_back(p.vertex(i) + t * (p.vertex(j) - p.vertex(i)));
    const int idx = static_cast<int>(pts.size()) - 1;
    crossing.emplace(std::make_pair(i, j), idx);
    return idx;
  };

  std::vector<std::vector<int>> faces_below, faces_above;
  std::vector<int> section;  // indices into pts on the plane
  for (int i = 0; i < nv; ++i)
    if (side[static_cast<std::size_t>(i)] == 0) section.push_back(i);
  for (int f = 0; f < p.face_count(); ++f) {
    const IndexRange loop = p.face(f);
    std::vector<int> below, above;
    for (int k = 0; k < loop.size(); ++k) {
      const int a = loop[k], b = loop[(k + 1) % loop.size()];
      const int sa = side[static_cast<std::size_t>(a)], sb = side[static_cast<std::size_t>(b)];
      if (sa <= 0) below.push_back(a);
      if (sa >= 0) above.push_back(a);
      if (sa * sb < 0) {
        const int c = crossing_point(a, b);
        below.push_back(c);
        above.push_back(c);
      }
    }
    if (below.size() >= 3) faces_below.push_back(std::move(below));
    if (above.size() >= 3) faces_above.push_back(std::move(above));
  }
  for (const auto& [edge, idx] : crossing) section.push_back(idx);
  if (section.size() < 3) {
    out.status = SplitStatus::kDegenerateHull;
    return out;
  }
  // The section closes the lower part with outward normal +n and the upper part with -n.
  order_polygon_ccw(section, pts, n);
  faces_below.push_back(section);
  faces_above.emplace_back(section.rbegin(), section.rend());

  // Compact each part's point set to the points its faces use.
  auto build = [&](std::vector<std::vector<int>>& faces, ConvexPolyhedron& part) {
    std::vector<int> remap(pts.size(), -1);
    std::vector<Vec3> verts;
    for (auto& f : faces)
      for (int& i : f) {
        int& r = remap[static_cast<std::size_t>(i)];
        if (r < 0) {
          r = static_cast<int>(verts.size());
          verts.push_back(pts[static_cast<std::size_t>(i)]);
        }
        i = r;
      }
    return ConvexPolyhedron::from_faces(std::move(verts), faces, part);
  };
  if (build(faces_below, out.below) != GeometryStatus::kOk || build(faces_above, out.above) != GeometryStatus::kOk) {
    out.status = SplitStatus::kDegenerateHull;
    out.below = ConvexPolyhedron();
    out.above = ConvexPolyhedron();
    return out;
  }
  out.cut_polygon.reserve(section.size());
  for (int i : section) out.cut_polygon.push_back(pts[static_cast<std::size_t>(i)]);
  out.cut_area = polygon_area(out.cut_polygon);

  const double v_below = compute_mass_properties(out.below).volume;
  const double v_above = compute_mass_properties(out.above).volume;
  if (!(v_below > min_volume) || !(v_above > min_volume)) {
    out.status = SplitStatus::kPartBelowMinVolume;
    return out;
  }
  out.status = SplitStatus::kOk;
  return out;
}

}  // namespace crush
