// Internal: Expanding Polytope Algorithm (van den Bergen 2001) on M = B - A for the minimum
// translation of overlapping (or touching) pairs. The polytope P = conv(support points) lies inside
// M; while the origin is inside P, the plane distance d_f of P's closest face is a lower bound on the
// penetration depth and the support value h = h_M(n_f) an upper bound. It stops when h - d_f is below
// the tolerance: a certificate, not a heuristic. Faces are oriented by P itself (not by the origin),
// so an origin a rounding error outside P (touching pairs) is handled by the same loop.
#pragma once

#include <array>
#include <cstdint>

#include "solver/contact/cp_gjk.h"
#include "solver/contact/cp_pair.h"

namespace crush::cp {

enum class EpaOutcome : std::uint8_t {
  kConverged,
  kNotConverged,    // iteration cap
  kDegenerate,      // a face of zero area / a broken horizon / capacity: the caller falls back
  kOriginOutside,   // the certified closest face has the origin clearly outside: not overlapping
};

inline constexpr int kEpaMaxVertices = 128;
inline constexpr int kEpaMaxFaces = 256;

// Plain storage without default member initialisers: the polytope lives on the stack of every query,
// and zero-filling its ~25 kB each time would cost more than the search.
struct EpaFace {
  Vec3 n;                              // outward unit normal
  double d;                            // plane offset n . x
  std::array<int, 3> v;
  std::array<int, 3> adj;              // neighbour across edge k = (v[k], v[k+1])
  std::array<std::uint8_t, 3> adj_edge;   // that edge's index in the neighbour
  int pass;
  bool alive;
};


// An MPoint without default member initialisers (trivial construction, see EpaFace).
struct EpaVertex {
  Vec3 p;
  int ia;
  int ib;
  EpaVertex& operator=(const MPoint& m) {
    p = m.p;
    ia = m.ia;
    ib = m.ib;
    return *this;
  }
};

struct EpaPolytope {
  std::array<EpaVertex, kEpaMaxVertices> vert;
  std::array<EpaFace, kEpaMaxFaces> face;
  std::array<int, kEpaMaxFaces> free_faces;   // dead slots to reuse
  int vertex_count = 0;
  int face_count = 0;   // face slots in use (alive or not)
  int free_count = 0;
};

struct EpaResult {
  EpaOutcome outcome = EpaOutcome::kNotConverged;
  Vec3 u = Vec3::Zero();   // outward normal of M at the minimum (the contact normal is -u)
  double depth = 0.0;      // h_M(u): the upper bound, the depth reported
  double lower = 0.0;      // closest face's plane offset (lower bound)
  int face = -1;           // closest face
  int iterations = 0;
  bool expanded = false;   // the polytope changed (a vertex was added)
};

// Builds a tetrahedron from GJK's simplex (completed to full dimension with extra supports when GJK
// ended touching on a lower-dimensional simplex). Returns false if M is flat (no 4 independent points).
bool epa_init_from_simplex(Pair& pair, const Simplex& s, EpaPolytope& poly);

// Recomputes the faces of a polytope whose vertices (index pairs) and topology were kept from an
// earlier query, after the bodies moved. Returns false (the caller goes cold) if a face degenerated
// or the polytope is no longer convex to within the tolerance.
bool epa_refresh(Pair& pair, EpaPolytope& poly);

EpaResult epa_run(Pair& pair, EpaPolytope& poly, int max_iterations);

// Plane of the triangle (a, b, c), outward by the vertex order (counter-clockwise seen from outside): unit normal
// n and offset d = n . x, as EPA computes every face (same bits). false if the triangle has (relatively) zero area.
bool triangle_plane(const Vec3& a, const Vec3& b, const Vec3& c, Vec3& n, double& d);

// The warm start's cheap certificate, from four points of M = B - A given by their vertex index pairs (ia[k],
// ib[k]), re-evaluated at the new poses: the face (0, 1, 2), outward, and an apex 3 below it. The tetrahedron T of
// the four points lies inside M (its vertices are points of M). If the origin lies inside T with the face (0, 1,
// 2) its closest face (every side face farther from the origin than the face's offset d), then the depth of M is
// at least d (the EPA lower bound for the inner polytope T); one support query along the face's normal n gives
// the upper bound h = h_M(n). The result is kConverged when h - d is within the EPA stop tolerance (or the
// support is a vertex of the face), exactly as epa_run concludes on that face (same arithmetic, same bits);
// kDegenerate when the tetrahedron does not certify (a flat or inverted tetrahedron, a closer side face, the
// origin outside the face), kNotConverged when the bracket is too wide (the face moved off M's boundary). The
// caller then runs EPA on the whole cached polytope. (Adding the vertices across the face's edges to the
// tetrahedron certified a quarter more shallow pairs but cost as much as it saved: after a shallow contact the
// whole cached polytope has only about 7 vertices and 10 faces.)
EpaResult epa_warm_face(Pair& pair, const int (&ia)[4], const int (&ib)[4]);

}  // namespace crush::cp
