#include "solver/geometry/polyhedron.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "solver/common/tolerances.h"

namespace crush {

const char* to_string(GeometryStatus s) {
  switch (s) {
    case GeometryStatus::kOk: return "ok";
    case GeometryStatus::kInvalidInput: return "invalid_input";
    case GeometryStatus::kTooFewPoints: return "too_few_points";
    case GeometryStatus::kCoplanar: return "coplanar";
    case GeometryStatus::kDegenerateHull: return "degenerate_hull";
    case GeometryStatus::kNotClosed: return "not_closed";
    case GeometryStatus::kNotConvex: return "not_convex";
    case GeometryStatus::kNotOutward: return "not_outward";
  }
  return "unknown";
}

GeometryStatus ConvexPolyhedron::from_faces(std::vector<Vec3> vertices, const std::vector<std::vector<int>>& faces,
                                           ConvexPolyhedron& out) {
  const int nv = static_cast<int>(vertices.size());
  if (nv < 4 || faces.size() < 4) return GeometryStatus::kTooFewPoints;
  for (const Vec3& v : vertices)
    if (!v.allFinite()) return GeometryStatus::kInvalidInput;
  for (const auto& f : faces) {
    if (f.size() < 3) return GeometryStatus::kInvalidInput;
    for (int i : f)
      if (i < 0 || i >= nv) return GeometryStatus::kInvalidInput;
  }

  ConvexPolyhedron p;
  p.vertices_ = std::move(vertices);
  p.origin_radius2_ = p.max_squared_norm();
  // Size scale for the relative tolerances: the bounding-box diagonal.
  Vec3 lo = p.vertices_[0], hi = p.vertices_[0];
  for (const Vec3& v : p.vertices_) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const double scale = (hi - lo).norm();
  if (!(scale > 0.0)) return GeometryStatus::kCoplanar;

  // Faces: Newell normal (robust for any planar polygon), offset from the face's vertex mean.
  p.face_start_.assign(1, 0);
  p.face_index_.clear();
  for (const auto& f : faces) {
    Vec3 normal = Vec3::Zero();
    Vec3 mean = Vec3::Zero();
    const std::size_t n = f.size();
    for (std::size_t k = 0; k < n; ++k) {
      const Vec3& a = p.vertices_[static_cast<std::size_t>(f[k])];
      const Vec3& b = p.vertices_[static_cast<std::size_t>(f[(k + 1) % n])];
      normal += a.cross(b);
      mean += a;
    }
    mean /= static_cast<double>(n);
    const double twice_area = normal.norm();
    if (!(twice_area > 2.0 * tol::kDegenerateFaceArea * scale * scale)) return GeometryStatus::kDegenerateHull;
    normal /= twice_area;
    p.face_normal_.push_back(normal);
    p.face_offset_.push_back(normal.dot(mean));
    p.face_index_.insert(p.face_index_.end(), f.begin(), f.end());
    p.face_start_.push_back(static_cast<int>(p.face_index_.size()));
  }

  // Edges: each directed edge (a -> b) must appear once, and its reverse once (closed, consistently wound).
  std::map<std::pair<int, int>, int> directed;  // (a, b) -> face
  for (int fi = 0; fi < p.face_count(); ++fi) {
    const IndexRange f = p.face(fi);
    for (int k = 0; k < f.size(); ++k) {
      const int a = f[k], b = f[(k + 1) % f.size()];
      if (a == b) return GeometryStatus::kDegenerateHull;
      if (!directed.emplace(std::make_pair(a, b), fi).second) return GeometryStatus::kNotClosed;
    }
  }
  for (const auto& [ab, fi] : directed) {
    const auto rev = directed.find({ab.second, ab.first});
    if (rev == directed.end()) return GeometryStatus::kNotClosed;
    if (ab.first < ab.second) {
      p.edges_.push_back({ab.first, ab.second});
      p.edge_faces_.push_back({fi, rev->second});
    }
  }
  // Every vertex must be used; Euler characteristic of a sphere.
  std::vector<int> degree(static_cast<std::size_t>(nv), 0);
  for (const auto& e : p.edges_) {
    ++degree[static_cast<std::size_t>(e[0])];
    ++degree[static_cast<std::size_t>(e[1])];
  }
  for (int d : degree)
    if (d < 3) return GeometryStatus::kNotClosed;
  if (nv - p.edge_count() + p.face_count() != 2) return GeometryStatus::kNotClosed;

  // Orientation: the signed volume must be positive (outward faces).
  double six_volume = 0.0;
  const Vec3 ref = p.vertices_[0];
  for (int fi = 0; fi < p.face_count(); ++fi) {
    const IndexRange f = p.face(fi);
    const Vec3 a = p.vertex(f[0]) - ref;
    for (int k = 1; k + 1 < f.size(); ++k)
      six_volume += a.dot((p.vertex(f[k]) - ref).cross(p.vertex(f[k + 1]) - ref));
  }
  if (!(six_volume > 0.0)) return GeometryStatus::kNotOutward;

  // Convexity: every vertex on or inside every face plane (this also checks face planarity).
  const double slack = tol::kConvexitySlack * scale;
  for (int fi = 0; fi < p.face_count(); ++fi)
    for (const Vec3& v : p.vertices_)
      if (p.face_normal_[static_cast<std::size_t>(fi)].dot(v) - p.face_offset_[static_cast<std::size_t>(fi)] > slack)
        return GeometryStatus::kNotConvex;

  // Vertex adjacency in CSR form, neighbours sorted for determinism.
  std::vector<std::vector<int>> adj(static_cast<std::size_t>(nv));
  for (const auto& e : p.edges_) {
    adj[static_cast<std::size_t>(e[0])].push_back(e[1]);
    adj[static_cast<std::size_t>(e[1])].push_back(e[0]);
  }
  p.adjacency_start_.assign(1, 0);
  for (auto& a : adj) {
    std::sort(a.begin(), a.end());
    p.adjacency_.insert(p.adjacency_.end(), a.begin(), a.end());
    p.adjacency_start_.push_back(static_cast<int>(p.adjacency_.size()));
  }

  out = std::move(p);
  return GeometryStatus::kOk;
}

std::vector<std::vector<int>> ConvexPolyhedron::face_lists() const {
  std::vector<std::vector<int>> out;
  out.reserve(static_cast<std::size_t>(face_count()));
  for (int f = 0; f < face_count(); ++f) {
    const IndexRange r = face(f);
    out.emplace_back(r.begin(), r.end());
  }
  return out;
}

int ConvexPolyhedron::support_index(const Vec3& d) const {
  int best = 0;
  double best_dot = vertices_[0].dot(d);
  for (int i = 1; i < vertex_count(); ++i) {
    const double s = vertices_[static_cast<std::size_t>(i)].dot(d);
    if (s > best_dot) {
      best_dot = s;
      best = i;
    }
  }
  return best;
}

ConvexPolyhedron ConvexPolyhedron::transformed(const Pose& pose) const {
  ConvexPolyhedron out = *this;
  const Mat3 r = pose.rotation.toRotationMatrix();
  for (Vec3& v : out.vertices_) v = r * v + pose.translation;
  out.origin_radius2_ = out.max_squared_norm();
  for (std::size_t f = 0; f < out.face_normal_.size(); ++f) {
    out.face_normal_[f] = r * face_normal_[f];
    out.face_offset_[f] = face_offset_[f] + out.face_normal_[f].dot(pose.translation);
  }
  return out;
}

GeometryStatus ConvexPolyhedron::adopt_face_planes(const std::vector<Vec3>& normals, const std::vector<double>& offsets) {
  if (normals.size() != face_normal_.size() || offsets.size() != face_offset_.size()) return GeometryStatus::kInvalidInput;
  const double d = 2.0 * std::sqrt(origin_radius2_) + 1e-300;
  for (std::size_t f = 0; f < normals.size(); ++f) {
    if (!normals[f].allFinite() || !std::isfinite(offsets[f])) return GeometryStatus::kInvalidInput;
    if ((normals[f] - face_normal_[f]).norm() > tol::kStoredPlaneMatch) return GeometryStatus::kInvalidInput;
    if (std::abs(offsets[f] - face_offset_[f]) > tol::kStoredPlaneMatch * d) return GeometryStatus::kInvalidInput;
  }
  face_normal_ = normals;
  face_offset_ = offsets;
  return GeometryStatus::kOk;
}

// Two running maxima (even and odd vertices): a shorter dependency chain, the same value (a maximum does not
// depend on the order).
double ConvexPolyhedron::max_squared_norm() const {
  const Vec3* v = vertices_.data();
  const int n = vertex_count();
  double r0 = 0.0, r1 = 0.0;
  int i = 0;
  for (; i + 1 < n; i += 2) {
    r0 = std::max(r0, v[i].squaredNorm());
    r1 = std::max(r1, v[i + 1].squaredNorm());
  }
  if (i < n) r0 = std::max(r0, v[i].squaredNorm());
  return std::max(r0, r1);
}

double ConvexPolyhedron::max_distance_from(const Vec3& c) const {
  double best = 0.0;
  for (const Vec3& v : vertices_) best = std::max(best, (v - c).squaredNorm());
  return std::sqrt(best);
}

ConvexPolyhedron make_box(const Vec3& h) {
  std::vector<Vec3> v = {{-h.x(), -h.y(), -h.z()}, {h.x(), -h.y(), -h.z()}, {h.x(), h.y(), -h.z()},
                         {-h.x(), h.y(), -h.z()},  {-h.x(), -h.y(), h.z()}, {h.x(), -h.y(), h.z()},
                         {h.x(), h.y(), h.z()},    {-h.x(), h.y(), h.z()}};
  const std::vector<std::vector<int>> f = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                                           {2, 3, 7, 6}, {1, 2, 6, 5}, {0, 4, 7, 3}};
  ConvexPolyhedron p;
  if (!(h.x() > 0.0 && h.y() > 0.0 && h.z() > 0.0)) return p;
  ConvexPolyhedron::from_faces(std::move(v), f, p);
  return p;
}

}  // namespace crush
