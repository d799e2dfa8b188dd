#include "solver/contact/cp_epa.h"

#include <cmath>

#include "solver/contact/contact_tolerances.h"

namespace crush::cp {
namespace {

constexpr int kNext[3] = {1, 2, 0};
constexpr int kPrev[3] = {2, 0, 1};

// Normal and offset of face f from its vertices. false if the face has (relatively) zero area.
bool face_plane(EpaPolytope& poly, EpaFace& f) {
  return triangle_plane(poly.vert[static_cast<std::size_t>(f.v[0])].p, poly.vert[static_cast<std::size_t>(f.v[1])].p,
                        poly.vert[static_cast<std::size_t>(f.v[2])].p, f.n, f.d);
}

int new_face(EpaPolytope& poly, int a, int b, int c) {
  int id;
  if (poly.free_count > 0) {
    id = poly.free_faces[static_cast<std::size_t>(--poly.free_count)];
  } else {
    if (poly.face_count >= kEpaMaxFaces) return -1;
    id = poly.face_count++;
  }
  EpaFace& f = poly.face[static_cast<std::size_t>(id)];
  f.v = {a, b, c};
  f.adj = {-1, -1, -1};
  f.adj_edge = {0, 0, 0};
  f.pass = 0;
  f.alive = face_plane(poly, f);
  if (!f.alive) return -2;
  return id;
}

void bind(EpaPolytope& poly, int f, int e, int g, int h) {
  poly.face[static_cast<std::size_t>(f)].adj[static_cast<std::size_t>(e)] = g;
  poly.face[static_cast<std::size_t>(f)].adj_edge[static_cast<std::size_t>(e)] = static_cast<std::uint8_t>(h);
  poly.face[static_cast<std::size_t>(g)].adj[static_cast<std::size_t>(h)] = f;
  poly.face[static_cast<std::size_t>(g)].adj_edge[static_cast<std::size_t>(h)] = static_cast<std::uint8_t>(e);
}

// Replaces the faces visible from vertex w (a connected set grown from face `seed`) by a fan of new faces
// from w to the horizon. Faces within eps_visible below w count as visible (coplanar faces are
// re-triangulated rather than left as slivers). The horizon must be one simple loop; anything else
// (only possible through rounding on near-coplanar faces) is reported as failure.
bool expand(EpaPolytope& poly, int pass, int w, int seed, double eps_visible) {
  const Vec3& wp = poly.vert[static_cast<std::size_t>(w)].p;
  int stack[kEpaMaxFaces];
  int visible[kEpaMaxFaces];
  int nstack = 0, nvisible = 0;
  poly.face[static_cast<std::size_t>(seed)].pass = pass;
  stack[nstack++] = seed;
  while (nstack > 0) {
    const int fi = stack[--nstack];
    visible[nvisible++] = fi;
    const EpaFace& f = poly.face[static_cast<std::size_t>(fi)];
    for (int e = 0; e < 3; ++e) {
      const int g = f.adj[static_cast<std::size_t>(e)];
      EpaFace& gf = poly.face[static_cast<std::size_t>(g)];
      if (gf.pass == pass || gf.pass == -pass) continue;
      if (gf.n.dot(wp) - gf.d >= -eps_visible) {
        gf.pass = pass;
        stack[nstack++] = g;
      } else {
        gf.pass = -pass;   // seen, not visible
      }
    }
  }
  // Horizon edges (a, b) in the orientation of the visible face; new face (a, b, w).
  struct HorizonEdge {
    int a, b, outer, outer_edge, made;
  };
  HorizonEdge hz[kEpaMaxFaces];
  int nh = 0;
  for (int k = 0; k < nvisible; ++k) {
    const EpaFace& f = poly.face[static_cast<std::size_t>(visible[k])];
    for (int e = 0; e < 3; ++e) {
      const int g = f.adj[static_cast<std::size_t>(e)];
      if (poly.face[static_cast<std::size_t>(g)].pass == pass) continue;
      if (nh >= kEpaMaxFaces) return false;
      hz[nh++] = {f.v[static_cast<std::size_t>(e)], f.v[static_cast<std::size_t>(kNext[e])], g,
                  f.adj_edge[static_cast<std::size_t>(e)], -1};
    }
  }
  if (nh < 3) return false;
  for (int k = 0; k < nvisible; ++k) {
    poly.face[static_cast<std::size_t>(visible[k])].alive = false;
    poly.free_faces[static_cast<std::size_t>(poly.free_count++)] = visible[k];
  }
  // The seen-not-visible marks must not leak into the next expansion.
  for (int k = 0; k < nh; ++k) poly.face[static_cast<std::size_t>(hz[k].outer)].pass = 0;
  // Order the loop: each horizon vertex must start exactly one edge.
  int start_of[kEpaMaxVertices];
  for (int k = 0; k < nh; ++k) start_of[hz[k].a] = -1;
  for (int k = 0; k < nh; ++k) {
    if (start_of[hz[k].a] != -1) return false;
    start_of[hz[k].a] = k;
  }
  for (int k = 0; k < nh; ++k) {
    const int nf = new_face(poly, hz[k].a, hz[k].b, w);
    if (nf < 0) return false;
    hz[k].made = nf;
    bind(poly, nf, 0, hz[k].outer, hz[k].outer_edge);
  }
  // Walk the loop once: it must visit every horizon edge.
  int k = 0, steps = 0;
  do {
    bool found = false;
    for (int j = 0; j < nh; ++j) found = found || hz[j].a == hz[k].b;
    if (!found) return false;
    const int next = start_of[hz[k].b];
    bind(poly, hz[k].made, 1, hz[next].made, 2);
    k = next;
    ++steps;
  } while (k != 0 && steps <= nh);
  return k == 0 && steps == nh;
}

bool full_dimension_candidate(const MPoint* pts, int count, const MPoint& w, double tol) {
  for (int k = 0; k < count; ++k)
    if (pts[k].ia == w.ia && pts[k].ib == w.ib) return false;
  if (count == 1) return (w.p - pts[0].p).norm() > tol;
  if (count == 2) {
    const Vec3 e = pts[1].p - pts[0].p;
    return e.cross(w.p - pts[0].p).norm() > tol * e.norm();
  }
  const Vec3 n = (pts[1].p - pts[0].p).cross(pts[2].p - pts[0].p);
  return std::fabs(n.dot(w.p - pts[0].p)) > tol * n.norm();
}

}  // namespace

bool triangle_plane(const Vec3& a, const Vec3& b, const Vec3& c, Vec3& n, double& d) {
  const Vec3 ab = b - a, ac = c - a, bc = c - b;
  const Vec3 m = ab.cross(ac);
  const double len = m.norm();
  // The longest edge (squared): plain comparisons, not fmax (a library call here; the values are finite or the
  // test below fails on the NaN of len either way).
  const double ab2 = ab.squaredNorm(), ac2 = ac.squaredNorm(), bc2 = bc.squaredNorm();
  const double longest2 = ab2 > ac2 ? (ab2 > bc2 ? ab2 : bc2) : (ac2 > bc2 ? ac2 : bc2);
  if (!(len > contact_tol::kParallel * longest2)) return false;
  n = m / len;
  // Offset from the vertex nearest the origin's foot is not needed: all three agree to rounding;
  // the mean is symmetric in the vertices (same bits for any rotation of the vertex order).
  d = (n.dot(a) + n.dot(b) + n.dot(c)) / 3.0;
  return true;
}

EpaResult epa_warm_face(Pair& pair, const int (&ia)[4], const int (&ib)[4]) {
  EpaResult res;
  res.outcome = EpaOutcome::kDegenerate;
  Vec3 p[4];
  for (int k = 0; k < 4; ++k) p[k] = pair.point(ia[k], ib[k]);
  Vec3 n;
  double d = 0.0;
  if (!triangle_plane(p[0], p[1], p[2], n, d)) return res;
  const double touch = contact_tol::kTouching * pair.scale;
  // The origin inside (or within rounding of) the face, the apex clearly below it.
  if (d < -touch || !(n.dot(p[3]) - d < -contact_tol::kConvexSlack * pair.scale)) return res;
  // The three side faces of the tetrahedron (outward for an apex below (0, 1, 2), as in epa_init_from_simplex)
  // must all lie farther from the origin than the face: then the face is the tetrahedron's closest.
  static constexpr int kSide[3][3] = {{0, 3, 1}, {1, 3, 2}, {2, 3, 0}};
  for (const auto& sd : kSide) {
    Vec3 m;
    double e = 0.0;
    if (!triangle_plane(p[sd[0]], p[sd[1]], p[sd[2]], m, e) || !(e > d)) return res;
  }
  res.iterations = 1;
  const MPoint w = pair.support(n);
  const double h = n.dot(w.p);
  bool known = false;
  for (int k = 0; k < 3; ++k) known = known || (ia[k] == w.ia && ib[k] == w.ib);
  if (!known && !(h - d <= pair.epa_stop * pair.scale)) {
    res.outcome = EpaOutcome::kNotConverged;
    return res;
  }
  res.u = n;
  res.depth = h;
  res.lower = d;
  res.face = 0;
  res.outcome = EpaOutcome::kConverged;
  return res;
}

bool epa_init_from_simplex(Pair& pair, const Simplex& s, EpaPolytope& poly) {
  MPoint pts[4];
  int count = 0;
  const double tol = contact_tol::kParallel * 1e3 * pair.scale;   // 1e-9 s: clearly independent
  for (int k = 0; k < s.count; ++k) {
    if (count == 0 || full_dimension_candidate(pts, count, s.pts[k], tol)) pts[count++] = s.pts[k];
  }
  if (count == 0) pts[count++] = pair.support(Vec3::UnitX());
  // Complete to a tetrahedron with supports in directions that must add a dimension.
  while (count < 4) {
    Vec3 dirs[8];
    int nd = 0;
    if (count == 3) {
      const Vec3 n = (pts[1].p - pts[0].p).cross(pts[2].p - pts[0].p);
      dirs[nd++] = n;
      dirs[nd++] = -n;
    } else if (count == 2) {
      const Vec3 e = pts[1].p - pts[0].p;
      for (int ax = 0; ax < 3; ++ax) {
        const Vec3 c = e.cross(Vec3::Unit(ax));
        if (c.squaredNorm() > 0.25 * e.squaredNorm()) {
          dirs[nd++] = c;
          dirs[nd++] = -c;
          dirs[nd++] = e.cross(c);
          dirs[nd++] = -e.cross(c);
          break;
        }
      }
    } else {
      for (int ax = 0; ax < 3; ++ax) {
        dirs[nd++] = Vec3::Unit(ax);
        dirs[nd++] = -Vec3::Unit(ax);
      }
    }
    // Take the candidate farthest from the current affine hull (deterministic: first maximum).
    double best = -1.0;
    MPoint best_w;
    for (int k = 0; k < nd; ++k) {
      const MPoint w = pair.support(dirs[k]);
      if (!full_dimension_candidate(pts, count, w, tol)) continue;
      double dist;
      if (count == 1) {
        dist = (w.p - pts[0].p).norm();
      } else if (count == 2) {
        const Vec3 e = pts[1].p - pts[0].p;
        dist = e.cross(w.p - pts[0].p).norm() / e.norm();
      } else {
        const Vec3 n = (pts[1].p - pts[0].p).cross(pts[2].p - pts[0].p);
        dist = std::fabs(n.dot(w.p - pts[0].p)) / n.norm();
      }
      if (dist > best) {
        best = dist;
        best_w = w;
      }
    }
    if (best < 0.0) return false;
    pts[count++] = best_w;
  }
  // Orient: vertex 3 must lie below face (0, 1, 2) (outward normals).
  const double vol = (pts[1].p - pts[0].p).cross(pts[2].p - pts[0].p).dot(pts[3].p - pts[0].p);
  if (vol > 0.0) std::swap(pts[1], pts[2]);
  poly.vertex_count = 4;
  poly.face_count = 0;
  poly.free_count = 0;
  for (int k = 0; k < 4; ++k) poly.vert[static_cast<std::size_t>(k)] = pts[k];
  // Faces (0,1,2), (0,3,1), (1,3,2), (2,3,0) are outward for vertex 3 below (0,1,2).
  const int f0 = new_face(poly, 0, 1, 2);
  const int f1 = new_face(poly, 0, 3, 1);
  const int f2 = new_face(poly, 1, 3, 2);
  const int f3 = new_face(poly, 2, 3, 0);
  if (f0 < 0 || f1 < 0 || f2 < 0 || f3 < 0) return false;
  // Edges: f0 (0,1)(1,2)(2,0); f1 (0,3)(3,1)(1,0); f2 (1,3)(3,2)(2,1); f3 (2,3)(3,0)(0,2).
  bind(poly, f0, 0, f1, 2);
  bind(poly, f0, 1, f2, 2);
  bind(poly, f0, 2, f3, 2);
  bind(poly, f1, 0, f3, 1);
  bind(poly, f1, 1, f2, 0);
  bind(poly, f2, 1, f3, 0);
  return true;
}

bool epa_refresh(Pair& pair, EpaPolytope& poly) {
  for (int k = 0; k < poly.vertex_count; ++k) {
    EpaVertex& m = poly.vert[static_cast<std::size_t>(k)];
    m.p = pair.point(m.ia, m.ib);
  }
  for (int fi = 0; fi < poly.face_count; ++fi) {
    EpaFace& f = poly.face[static_cast<std::size_t>(fi)];
    f.pass = 0;
    if (!face_plane(poly, f)) return false;
    f.alive = true;
  }
  // Convexity: every neighbour's far vertex lies on or below the face plane.
  const double eps = contact_tol::kConvexSlack * pair.scale;
  for (int fi = 0; fi < poly.face_count; ++fi) {
    const EpaFace& f = poly.face[static_cast<std::size_t>(fi)];
    for (int e = 0; e < 3; ++e) {
      const EpaFace& g = poly.face[static_cast<std::size_t>(f.adj[static_cast<std::size_t>(e)])];
      const int far = g.v[static_cast<std::size_t>(kPrev[f.adj_edge[static_cast<std::size_t>(e)]])];
      if (f.n.dot(poly.vert[static_cast<std::size_t>(far)].p) - f.d > eps) return false;
    }
  }
  return true;
}

EpaResult epa_run(Pair& pair, EpaPolytope& poly, int max_iterations) {
  EpaResult res;
  const double eps_stop = pair.epa_stop * pair.scale;
  const double eps_visible = contact_tol::kTie * pair.scale;
  int pass = 0;
  for (int it = 0; it < max_iterations; ++it) {
    res.iterations = it + 1;
    int best = -1;
    double best_d = 0.0;
    for (int fi = 0; fi < poly.face_count; ++fi) {
      const EpaFace& f = poly.face[static_cast<std::size_t>(fi)];
      if (f.alive && (best < 0 || f.d < best_d)) {
        best = fi;
        best_d = f.d;
      }
    }
    if (best < 0) {
      res.outcome = EpaOutcome::kDegenerate;
      return res;
    }
    EpaFace& f = poly.face[static_cast<std::size_t>(best)];
    const MPoint w = pair.support(f.n);
    const double h = f.n.dot(w.p);
    bool known = false;
    for (int k = 0; k < 3; ++k) {
      const EpaVertex& q = poly.vert[static_cast<std::size_t>(f.v[static_cast<std::size_t>(k)])];
      known = known || (q.ia == w.ia && q.ib == w.ib);
    }
    if (known || h - f.d <= eps_stop) {
      res.u = f.n;
      res.depth = h;
      res.lower = f.d;
      res.face = best;
      res.outcome = (f.d < -contact_tol::kTouching * pair.scale) ? EpaOutcome::kOriginOutside
                                                                 : EpaOutcome::kConverged;
      return res;
    }
    if (poly.vertex_count >= kEpaMaxVertices) {
      res.outcome = EpaOutcome::kDegenerate;
      return res;
    }
    const int wi = poly.vertex_count++;
    res.expanded = true;
    poly.vert[static_cast<std::size_t>(wi)] = w;
    ++pass;
    if (!expand(poly, pass, wi, best, eps_visible)) {
      res.outcome = EpaOutcome::kDegenerate;
      return res;
    }
  }
  res.outcome = EpaOutcome::kNotConverged;
  return res;
}

}  // namespace crush::cp
