#include "solver/contact/cp_manifold.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "solver/contact/contact_tolerances.h"

namespace crush::cp {
namespace {

constexpr int kMaxSupport = 64;     // support-set vertices kept (more only on pathological faces)
constexpr int kMaxClip = 64;        // clipped polygon capacity

struct Poly {
  Vec3 p[kMaxClip];
  int n = 0;
};

// Vertices of p within tol of the maximum of d . x (p's body frame), found from a hill-climbed maximiser
// by a walk over the adjacency: every vertex in the set has a path of increasing d . x to the maximiser
// (convexity), all of whose vertices are in the set, so the walk finds exactly the set a full scan would.
int support_set(const ConvexPolyhedron& p, const Vec3& d, double tol, int hint, int* out, int& argmax) {
  argmax = climb_support(p, d, hint);
  const double floor = d.dot(p.vertex(argmax)) - tol;
  int count = 0;
  out[count++] = argmax;
  for (int q = 0; q < count; ++q) {
    for (int u : p.neighbors(out[q])) {
      if (d.dot(p.vertex(u)) < floor) continue;
      bool seen = false;
      for (int k = 0; k < count && !seen; ++k) seen = out[k] == u;
      if (!seen && count < kMaxSupport) out[count++] = u;
    }
  }
  std::sort(out, out + count);   // order-independent output (determinism does not depend on the walk)
  return count;
}

// Faces containing vertex v: the two faces of each edge (v, u) over v's neighbours u. The edge of a vertex
// pair is looked up by binary search (the edge list is sorted in practice); if the list were not sorted
// the lookup misses and a linear scan answers instead, so the result never depends on that.
// A polyhedron of few faces (kScanFacesMax) is scanned face by face instead (ascending, the same set): one
// sequential pass over the face lists instead of a binary search per edge (measured faster).
constexpr int kScanFacesMax = 2 * kScanSupportMaxVertices;

int faces_at_vertex(const ConvexPolyhedron& p, int v, int* out) {
  int count = 0;
  if (p.face_count() <= kScanFacesMax) {
    for (int f = 0; f < p.face_count() && count < kMaxSupport; ++f)
      for (int i : p.face(f))
        if (i == v) {
          out[count++] = f;
          break;
        }
    return count;
  }
  auto add = [&](int f) {
    for (int k = 0; k < count; ++k)
      if (out[k] == f) return;
    if (count < kMaxSupport) out[count++] = f;
  };
  const auto& edges = p.edges();
  for (int u : p.neighbors(v)) {
    const std::array<int, 2> key = {std::min(u, v), std::max(u, v)};
    auto it = std::lower_bound(edges.begin(), edges.end(), key, [](const std::array<int, 2>& e, const std::array<int, 2>& k) {
      return e[0] < k[0] || (e[0] == k[0] && e[1] < k[1]);
    });
    auto same = [&](const std::array<int, 2>& e) { return e[0] == key[0] && e[1] == key[1]; };
    if (it == edges.end() || !same(*it)) {
      it = std::find_if(edges.begin(), edges.end(), same);
      if (it == edges.end()) continue;
    }
    const auto& ef = p.edge_faces(static_cast<int>(it - edges.begin()));
    add(ef[0]);
    add(ef[1]);
  }
  std::sort(out, out + count);
  return count;
}

// faces_at_vertex through the per-pair hint (see FaceHint).
int faces_at_vertex_hinted(const ConvexPolyhedron& p, int v, FaceHint* hint, int* out) {
  if (hint != nullptr && hint->vertex == v && hint->count == p.neighbors(v).size() && hint->count > 0) {
    bool ok = true;
    for (int k = 0; k < hint->count && ok; ++k) {
      const int f = hint->face[k];
      ok = f >= 0 && f < p.face_count() && (k == 0 || f > hint->face[k - 1]);   // in range, distinct (ascending)
      if (!ok) break;
      bool has_v = false;
      for (int i : p.face(f)) has_v = has_v || i == v;
      ok = has_v;
    }
    if (ok) {
      for (int k = 0; k < hint->count; ++k) out[k] = hint->face[k];
      return hint->count;
    }
  }
  const int count = faces_at_vertex(p, v, out);
  if (hint != nullptr) {
    hint->vertex = count <= FaceHint::kMax ? v : -1;
    hint->count = count <= FaceHint::kMax ? count : 0;
    for (int k = 0; k < count && k < FaceHint::kMax; ++k) hint->face[k] = out[k];
  }
  return count;
}

// Of the faces listed, the one whose normal maximises normal . d; ties: the lowest index.
int best_face(const ConvexPolyhedron& p, const int* faces, int count, const Vec3& d) {
  int best = faces[0];
  double best_dot = p.face_normal(best).dot(d);
  for (int k = 1; k < count; ++k) {
    const double c = p.face_normal(faces[k]).dot(d);
    if (c > best_dot) {
      best_dot = c;
      best = faces[k];
    }
  }
  return best;
}

void clip(const Poly& in, const Vec3& side_normal, double side_offset, Poly& out) {
  out.n = 0;
  if (in.n == 0) return;
  for (int k = 0; k < in.n; ++k) {
    const Vec3& p = in.p[k];
    const Vec3& q = in.p[(k + 1) % in.n];
    const double dp = side_normal.dot(p) - side_offset;
    const double dq = side_normal.dot(q) - side_offset;
    if (dp <= 0.0 && out.n < kMaxClip) out.p[out.n++] = p;
    if ((dp < 0.0 && dq > 0.0) || (dp > 0.0 && dq < 0.0)) {
      const double t = dp / (dp - dq);
      if (out.n < kMaxClip) out.p[out.n++] = p + (q - p) * t;
    }
  }
}

// Removes polygon vertices within eps of the line through their neighbours (collinear or duplicate).
// Two faces that are parallel to rounding clip to polygons with extra vertices along the edges, where the
// incident edges cross the side planes at arbitrary points; they add no moment arm but make the
// Delassus matrix nearly singular (Gauss-Seidel then crawls).
void drop_collinear(Poly& poly, double eps) {
  bool changed = true;
  while (changed && poly.n > 3) {
    changed = false;
    for (int k = 0; k < poly.n; ++k) {
      const Vec3& a = poly.p[(k + poly.n - 1) % poly.n];
      const Vec3& b = poly.p[k];
      const Vec3& c = poly.p[(k + 1) % poly.n];
      const Vec3 ac = c - a;
      const double len = ac.norm();
      const double dist = len > 0.0 ? (b - a).cross(ac).norm() / len : (b - a).norm();
      if (dist <= eps) {
        for (int j = k; j + 1 < poly.n; ++j) poly.p[j] = poly.p[j + 1];
        --poly.n;
        changed = true;
        break;
      }
    }
  }
}

void add_point(Manifold& m, ManifoldPoint* buf, int& nbuf, int cap, const Vec3& x, double g, double same) {
  for (int k = 0; k < nbuf; ++k)
    if ((buf[k].x - x).squaredNorm() <= same * same) {
      if (g < buf[k].gap) buf[k] = {x, g};
      return;
    }
  if (nbuf < cap) buf[nbuf++] = {x, g};
  (void)m;
}

// Deterministic reduction to kMaxContactPoints: the deepest point, then repeatedly the point farthest
// from those already chosen (the extremes of the patch); ties by index.
void reduce(const ManifoldPoint* buf, int nbuf, Manifold& m) {
  if (nbuf <= kMaxContactPoints) {
    for (int k = 0; k < nbuf; ++k) m.pts[k] = buf[k];
    m.count = nbuf;
    return;
  }
  bool taken[kMaxClip] = {};
  double dmin[kMaxClip];
  int first = 0;
  for (int k = 1; k < nbuf; ++k)
    if (buf[k].gap < buf[first].gap) first = k;
  m.count = 0;
  int cur = first;
  for (int k = 0; k < nbuf; ++k) dmin[k] = INFINITY;
  while (m.count < kMaxContactPoints) {
    taken[cur] = true;
    m.pts[m.count++] = buf[cur];
    int next = -1;
    for (int k = 0; k < nbuf; ++k) {
      if (taken[k]) continue;
      dmin[k] = std::min(dmin[k], (buf[k].x - buf[cur].x).squaredNorm());
      if (next < 0 || dmin[k] > dmin[next]) next = k;
    }
    if (next < 0) break;
    cur = next;
  }
}

}  // namespace

Manifold build_manifold(const Pair& pair, const Vec3& n, double gap, double tolerance, FaceHint* hint_a,
                        FaceHint* hint_b) {
  const ConvexPolyhedron& A = *pair.a;
  const ConvexPolyhedron& B = *pair.b;
  Manifold m;
  const Vec3 nb = pair.r.transpose() * n;   // n in B's frame
  int sa[kMaxSupport], sb[kMaxSupport];
  int va = 0, vb = 0;
  const int ka = support_set(A, n, tolerance, pair.hint_a, sa, va);
  const int kb = support_set(B, -nb, tolerance, pair.hint_b, sb, vb);
  const double same = contact_tol::kSamePoint * pair.scale;

  if (ka == 2 && kb == 2) {
    // Edge-edge: closest points of the two lines, clamped to the segments.
    const Vec3 p1 = A.vertex(sa[0]), q1 = A.vertex(sa[1]);
    const Vec3 p2 = pair.b_vertex(sb[0]), q2 = pair.b_vertex(sb[1]);
    const Vec3 d1 = q1 - p1, d2 = q2 - p2;
    const Vec3 c = d1.cross(d2);
    if (c.norm() > contact_tol::kEdgeParallel * d1.norm() * d2.norm()) {
      // Lines x = p1 + s d1, y = p2 + t d2 with y - x parallel to n: solve in the plane normal to n.
      const Vec3 r = p2 - p1;
      const double cn = c.dot(c);
      const double s = std::clamp(r.cross(d2).dot(c) / cn, 0.0, 1.0);
      const double t = std::clamp(r.cross(d1).dot(c) / cn, 0.0, 1.0);
      const Vec3 x = p1 + d1 * s, y = p2 + d2 * t;
      m.type = ContactType::kPoint;
      m.count = 1;
      m.pts[0] = {0.5 * (x + y), n.dot(y - x)};
      return m;
    }
    // Parallel edges: the common stretch along d1 of the two segments (one point if they only meet).
    const Vec3 u = d1 / d1.norm();
    double b0 = u.dot(p2 - p1), b1 = u.dot(q2 - p1);
    if (b0 > b1) std::swap(b0, b1);
    const double lo = std::max(0.0, b0), hi = std::min(u.dot(d1), b1);
    const double g0 = n.dot(p2 - p1);   // the same gap along the whole stretch (parallel edges)
    const Vec3 x0 = p1 + u * std::min(lo, hi), x1 = p1 + u * hi;
    m.pts[0] = {x0 + 0.5 * g0 * n, g0};
    m.count = 1;
    if (hi - lo > same) m.pts[m.count++] = {x1 + 0.5 * g0 * n, g0};
    m.type = m.count == 2 ? ContactType::kLine : ContactType::kPoint;
    return m;
  }
  if (ka < 3 && kb < 3) {
    // Vertex against vertex or edge (separated or exactly touching): the vertex and its image.
    m.type = ContactType::kPoint;
    m.count = 1;
    if (ka == 1) {
      m.pts[0] = {A.vertex(va) + 0.5 * gap * n, gap};
    } else {
      m.pts[0] = {pair.b_vertex(vb) - 0.5 * gap * n, gap};
    }
    return m;
  }

  // A face is involved. Reference: the face at the support most aligned with the normal.
  int faces_a[kMaxSupport], faces_b[kMaxSupport];
  const int nfa = faces_at_vertex_hinted(A, va, hint_a, faces_a);
  const int nfb = faces_at_vertex_hinted(B, vb, hint_b, faces_b);
  const int fa = best_face(A, faces_a, nfa, n);
  const int fb = best_face(B, faces_b, nfb, -nb);
  const double ca = A.face_normal(fa).dot(n);
  const double cb = -B.face_normal(fb).dot(nb);
  const bool ref_a = (ka >= 3 && kb < 3) || (ka >= 3 && ca >= cb);
  Poly ref, inc;
  Vec3 ref_n;
  double ref_o;
  if (ref_a) {
    ref_n = A.face_normal(fa);
    ref_o = A.face_offset(fa);
    for (int i : A.face(fa)) ref.p[ref.n++] = A.vertex(i);
    const int gi = best_face(B, faces_b, nfb, -(pair.r.transpose() * ref_n));
    for (int j : B.face(gi))
      if (inc.n < kMaxClip) inc.p[inc.n++] = pair.b_vertex(j);
  } else {
    ref_n = pair.r * B.face_normal(fb);
    ref_o = B.face_offset(fb) + ref_n.dot(pair.t);
    for (int j : B.face(fb))
      if (ref.n < kMaxClip) ref.p[ref.n++] = pair.b_vertex(j);
    const int fi = best_face(A, faces_a, nfa, -ref_n);
    for (int i : A.face(fi))
      if (inc.n < kMaxClip) inc.p[inc.n++] = A.vertex(i);
  }
  // Side planes of the reference polygon (CCW about ref_n): outward normal (q - p) x ref_n.
  Poly tmp;
  Poly* cur = &inc;
  Poly* nxt = &tmp;
  for (int k = 0; k < ref.n && cur->n > 0; ++k) {
    const Vec3& p = ref.p[k];
    const Vec3& q = ref.p[(k + 1) % ref.n];
    const Vec3 sn = (q - p).cross(ref_n);
    clip(*cur, sn, sn.dot(p), *nxt);
    std::swap(cur, nxt);
  }
  drop_collinear(*cur, same);
  const double along = std::fabs(ref_n.dot(n));
  const double keep = std::max(gap, 0.0) + tolerance;
  ManifoldPoint buf[kMaxClip];
  int nbuf = 0;
  for (int k = 0; k < cur->n; ++k) {
    const Vec3& x = cur->p[k];
    const double g = (ref_n.dot(x) - ref_o) / along;
    if (g > keep) continue;
    const Vec3 mid = ref_a ? Vec3(x - 0.5 * g * n) : Vec3(x + 0.5 * g * n);
    add_point(m, buf, nbuf, kMaxClip, mid, g, same);
  }
  if (nbuf == 0) {
    // Rounding put every clipped point just beyond the threshold: keep the deepest support vertex.
    if (ka >= kb) {
      buf[nbuf++] = {pair.b_vertex(vb) - 0.5 * gap * n, gap};
    } else {
      buf[nbuf++] = {A.vertex(va) + 0.5 * gap * n, gap};
    }
  }
  reduce(buf, nbuf, m);
  m.type = m.count == 1 ? ContactType::kPoint : (m.count == 2 ? ContactType::kLine : ContactType::kArea);
  return m;
}

}  // namespace crush::cp
