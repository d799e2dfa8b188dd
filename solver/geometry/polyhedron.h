// A closed convex polyhedron: vertices, faces (outward, counter-clockwise seen from outside), edges
// and the adjacency the contact code walks. Built only through from_faces() or the hull, both of which
// check the invariants; after that it is immutable plain data.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "solver/common/types.h"

namespace crush {

// Why a geometry operation refused. Every builder returns one; none returns a silent wrong shape.
enum class GeometryStatus : std::uint8_t {
  kOk = 0,
  kInvalidInput,     // NaN/inf coordinates, a face index out of range, fewer than 3 indices in a face
  kTooFewPoints,     // fewer than 4 distinct points: no solid can be made
  kCoplanar,         // all points (nearly) in one plane: zero volume
  kDegenerateHull,   // Qhull or the topology check failed (a face of zero area, an edge not shared by two faces)
  kNotClosed,        // V - E + F != 2, or an edge used by other than two faces
  kNotConvex,        // a vertex outside a face plane beyond tol::kConvexitySlack
  kNotOutward,       // faces wound clockwise / total signed volume not positive
};
const char* to_string(GeometryStatus s);

// A half-open range of vertex indices (one face's loop), to iterate with range-for.
struct IndexRange {
  const int* first;
  const int* last;
  const int* begin() const { return first; }
  const int* end() const { return last; }
  int size() const { return static_cast<int>(last - first); }
  int operator[](int i) const { return first[i]; }
};

class ConvexPolyhedron {
 public:
  ConvexPolyhedron() = default;

  // Builds from vertices and faces; each face lists its vertex indices counter-clockwise seen from
  // outside. Checks closure (every edge in exactly two faces, V - E + F = 2), outward orientation and
  // convexity. On failure `out` is left unchanged.
  static GeometryStatus from_faces(std::vector<Vec3> vertices, const std::vector<std::vector<int>>& faces,
                                   ConvexPolyhedron& out);

  // Takes these face planes (normal, offset per face, in face order) instead of the recomputed ones, so
  // that a shape rebuilt from a checkpoint has the stored planes bit for bit (shapes made by rotation
  // carry planes rotated in floating point, which from_faces does not reproduce exactly). Refused with
  // kInvalidInput, leaving the shape unchanged, when the sizes differ, a value is not finite, or a plane
  // differs from the recomputed one beyond tol::kStoredPlaneMatch.
  GeometryStatus adopt_face_planes(const std::vector<Vec3>& normals, const std::vector<double>& offsets);

  int vertex_count() const { return static_cast<int>(vertices_.size()); }
  int face_count() const { return static_cast<int>(face_start_.size()) - 1; }
  int edge_count() const { return static_cast<int>(edges_.size()); }

  const std::vector<Vec3>& vertices() const { return vertices_; }
  const Vec3& vertex(int i) const { return vertices_[static_cast<std::size_t>(i)]; }
  IndexRange face(int f) const {
    return {face_index_.data() + face_start_[static_cast<std::size_t>(f)],
            face_index_.data() + face_start_[static_cast<std::size_t>(f) + 1]};
  }
  // Outward unit normal n and offset o of face f: the face plane is n . x = o.
  const Vec3& face_normal(int f) const { return face_normal_[static_cast<std::size_t>(f)]; }
  double face_offset(int f) const { return face_offset_[static_cast<std::size_t>(f)]; }
  // Edge e joins vertices edge(e)[0] < edge(e)[1]; it separates faces edge_faces(e)[0] and [1].
  const std::array<int, 2>& edge(int e) const { return edges_[static_cast<std::size_t>(e)]; }
  const std::array<int, 2>& edge_faces(int e) const { return edge_faces_[static_cast<std::size_t>(e)]; }
  const std::vector<std::array<int, 2>>& edges() const { return edges_; }
  // Vertices joined to vertex v by an edge (for hill-climbing support queries).
  IndexRange neighbors(int v) const {
    return {adjacency_.data() + adjacency_start_[static_cast<std::size_t>(v)],
            adjacency_.data() + adjacency_start_[static_cast<std::size_t>(v) + 1]};
  }

  // Face loops as nested vectors (for writers and tests).
  std::vector<std::vector<int>> face_lists() const;

  // The vertex maximising d . x (ties: lowest index). Exhaustive over all vertices.
  int support_index(const Vec3& d) const;
  Vec3 support(const Vec3& d) const { return vertex(support_index(d)); }

  // A copy with every vertex mapped by x -> pose.apply(x); faces and adjacency are unchanged.
  ConvexPolyhedron transformed(const Pose& pose) const;

  // Largest distance of a vertex from point c.
  double max_distance_from(const Vec3& c) const;
  // The largest squared distance of a vertex from the origin of the shape's frame (its circumscribed radius
  // about the origin, squared), kept from construction: the common plane's size scale, read on every query.
  double origin_radius_squared() const { return origin_radius2_; }

 private:
  double max_squared_norm() const;

  std::vector<Vec3> vertices_;
  double origin_radius2_ = 0.0;   // max |v|^2 over vertices_ (set wherever vertices_ is)
  std::vector<int> face_start_{0};
  std::vector<int> face_index_;
  std::vector<Vec3> face_normal_;
  std::vector<double> face_offset_;
  std::vector<std::array<int, 2>> edges_;
  std::vector<std::array<int, 2>> edge_faces_;
  std::vector<int> adjacency_start_;
  std::vector<int> adjacency_;
};

// The axis-aligned box with these half-extents, centred on the origin: 8 vertices and 6 quadrilateral faces
// (counter-clockwise seen from outside). The one box builder of the project (cube and box grains, tests).
// An empty polyhedron (no vertices) when a half-extent is not > 0.
ConvexPolyhedron make_box(const Vec3& half_extents);

}  // namespace crush
