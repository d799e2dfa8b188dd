// Internal to the common plane: a pair of convex polyhedra expressed in A's body frame, and the
// support function of their Minkowski difference M = B - A (points b - a). Working in A's frame keeps
// the arithmetic local to the pair: the large world translations cancel once, in t = R_a^T (t_b - t_a),
// instead of in every vertex (bodies 1e4 d from the origin lose nothing more than that one subtraction).
#pragma once

#include <cstdint>

#include "solver/common/types.h"
#include "solver/contact/contact_tolerances.h"
#include "solver/geometry/polyhedron.h"

namespace crush::cp {

// Vertex of a convex polyhedron maximising d . x by hill climbing over the vertex adjacency, started
// at `start`. Exact for convex polyhedra: a vertex that is not a maximiser always has a neighbour
// with a strictly larger value, so the climb stops only at a maximiser (up to rounding of the dot
// products, i.e. within ~1e-16 of the maximum).
inline int climb_support(const ConvexPolyhedron& p, const Vec3& d, int start) {
  int v = start;
  double best = d.dot(p.vertex(v));
  for (;;) {
    const int from = v;
    for (int u : p.neighbors(from)) {
      const double x = d.dot(p.vertex(u));
      if (x > best) {
        best = x;
        v = u;
      }
    }
    if (v == from) return v;
  }
}

// Vertex maximising d . x by a full scan (ties: the lowest index). For small vertex counts this beats
// the climb: no data-dependent walk over the adjacency, a linear stream the compiler keeps in registers.
// (Tried, with the same bits, and slower on the whole query, measured interleaved in one process: two SSE2
// versions, two vertices per step, by 9-18% cold; two running maxima, faster per scan in isolation, by 26% on
// deep cold queries.)
inline int scan_support(const ConvexPolyhedron& p, const Vec3& d) {
  const Vec3* v = p.vertices().data();
  const int n = p.vertex_count();
  int best = 0;
  double bd = d.dot(v[0]);
  for (int i = 1; i < n; ++i) {
    const double x = d.dot(v[i]);
    if (x > bd) {
      bd = x;
      best = i;
    }
  }
  return best;
}

// Below this many vertices the support is a full scan, above it a hill climb (measured crossover).
inline constexpr int kScanSupportMaxVertices = 48;

inline int support_vertex(const ConvexPolyhedron& p, const Vec3& d, int hint) {
  return p.vertex_count() <= kScanSupportMaxVertices ? scan_support(p, d) : climb_support(p, d, hint);
}

// A vertex of M = B - A: its position (A frame) and the two vertex indices that made it.
struct MPoint {
  Vec3 p = Vec3::Zero();
  int ia = 0;
  int ib = 0;
};

struct Pair {
  const ConvexPolyhedron* a = nullptr;
  const ConvexPolyhedron* b = nullptr;
  Mat3 r = Mat3::Identity();   // B body frame -> A body frame
  Vec3 t = Vec3::Zero();       // B's origin in A's frame
  double scale = 1.0;          // s: the larger circumscribed radius (about the body origins)
  int hint_a = 0;              // hill-climbing starts: the last support vertices
  int hint_b = 0;
  int support_calls = 0;
  // Stop tolerances of the searches (CommonPlaneOptions::tolerance and gjk_tolerance; defaults are the
  // certificate constants of contact_tolerances.h).
  double epa_stop = contact_tol::kEpaStop;        // fraction of scale
  double gjk_relative = contact_tol::kGjkRelative;   // ratio of the distance

  Vec3 b_vertex(int ib) const { return r * b->vertex(ib) + t; }
  Vec3 point(int ia, int ib) const { return b_vertex(ib) - a->vertex(ia); }

  // Support of M in direction u (A frame): argmax over M of u . x = support_B(u) - support_A(-u).
  MPoint support(const Vec3& u) {
    ++support_calls;
    const Vec3 ub = r.transpose() * u;
    hint_a = support_vertex(*a, -u, hint_a);
    hint_b = support_vertex(*b, ub, hint_b);
    return {point(hint_a, hint_b), hint_a, hint_b};
  }
};

}  // namespace crush::cp
