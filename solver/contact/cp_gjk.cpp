#include "solver/contact/cp_gjk.h"

#include <algorithm>
#include <cmath>

#include "solver/contact/contact_tolerances.h"

namespace crush::cp {
namespace {

// Closest point to the origin on segment (a, b); reduces s to the points that support it.
Vec3 closest_segment(Simplex& s) {
  const Vec3& a = s.pts[0].p;
  const Vec3& b = s.pts[1].p;
  const Vec3 ab = b - a;
  const double t = -a.dot(ab);
  if (t <= 0.0) {
    s.count = 1;
    return a;
  }
  const double l2 = ab.squaredNorm();
  if (t >= l2) {
    s.pts[0] = s.pts[1];
    s.count = 1;
    return s.pts[0].p;
  }
  // Interior: project along the segment's normal plane (more accurate than a + t ab for small |v|).
  return a + ab * (t / l2);
}

// Closest point to the origin on triangle (a, b, c), Ericson 5.1.5 with p = origin; reduces s.
Vec3 closest_triangle(Simplex& s) {
  const MPoint A = s.pts[0], B = s.pts[1], C = s.pts[2];
  const Vec3& a = A.p;
  const Vec3& b = B.p;
  const Vec3& c = C.p;
  const Vec3 ab = b - a, ac = c - a;
  const double d1 = -ab.dot(a), d2 = -ac.dot(a);
  if (d1 <= 0.0 && d2 <= 0.0) {
    s.pts[0] = A;
    s.count = 1;
    return a;
  }
  const double d3 = -ab.dot(b), d4 = -ac.dot(b);
  if (d3 >= 0.0 && d4 <= d3) {
    s.pts[0] = B;
    s.count = 1;
    return b;
  }
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    s.pts[0] = A;
    s.pts[1] = B;
    s.count = 2;
    return closest_segment(s);
  }
  const double d5 = -ab.dot(c), d6 = -ac.dot(c);
  if (d6 >= 0.0 && d5 <= d6) {
    s.pts[0] = C;
    s.count = 1;
    return c;
  }
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    s.pts[0] = A;
    s.pts[1] = C;
    s.count = 2;
    return closest_segment(s);
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    s.pts[0] = B;
    s.pts[1] = C;
    s.count = 2;
    return closest_segment(s);
  }
  // Face region: the foot of the perpendicular along the triangle's normal (exact direction).
  const Vec3 n = ab.cross(ac);
  const double n2 = n.squaredNorm();
  if (!(n2 > 0.0)) {
    // Degenerate (collinear) triangle inside the tests: fall back to the best edge.
    const MPoint pairs[3][2] = {{A, B}, {A, C}, {B, C}};
    double best = INFINITY;
    Vec3 best_v = a;
    Simplex best_s;
    best_s.pts[0] = A;
    best_s.pts[1] = B;
    best_s.count = 2;
    for (const auto& e : pairs) {
      Simplex t;
      t.pts[0] = e[0];
      t.pts[1] = e[1];
      t.count = 2;
      const Vec3 q = closest_segment(t);
      if (q.squaredNorm() < best) {
        best = q.squaredNorm();
        best_v = q;
        best_s.count = t.count;
        best_s.pts[0] = t.pts[0];
        best_s.pts[1] = t.pts[1];
      }
    }
    s.count = best_s.count;
    s.pts[0] = best_s.pts[0];
    s.pts[1] = best_s.pts[1];
    return best_v;
  }
  s.count = 3;
  return n * (n.dot(a) / n2);
}

// Closest point on tetrahedron; returns true (and count 4) when the origin is inside.
bool closest_tetrahedron(Simplex& s, Vec3& v) {
  const MPoint P[4] = {s.pts[0], s.pts[1], s.pts[2], s.pts[3]};
  static constexpr int kFace[4][4] = {{0, 1, 2, 3}, {0, 1, 3, 2}, {0, 2, 3, 1}, {1, 2, 3, 0}};
  bool outside_any = false;
  double best = 0.0;
  Simplex best_s;
  Vec3 best_v = Vec3::Zero();
  const double vol = (P[1].p - P[0].p).cross(P[2].p - P[0].p).dot(P[3].p - P[0].p);
  const bool flat = !(vol != 0.0);
  for (const auto& f : kFace) {
    const Vec3& a = P[f[0]].p;
    const Vec3 n = (P[f[1]].p - a).cross(P[f[2]].p - a);
    const double side_origin = -n.dot(a);
    const double side_other = n.dot(P[f[3]].p - a);
    if (!flat && !(side_origin * side_other < 0.0)) continue;   // origin on the inner side of this face
    outside_any = true;
    Simplex t{{P[f[0]], P[f[1]], P[f[2]]}, 3};
    const Vec3 q = closest_triangle(t);
    const double q2 = q.squaredNorm();
    if (best_s.count == 0 || q2 < best) {
      best = q2;
      best_s = t;
      best_v = q;
    }
  }
  if (!outside_any) {
    v = Vec3::Zero();
    return true;
  }
  s = best_s;
  v = best_v;
  return false;
}

bool same_point(const MPoint& x, const MPoint& y) { return x.ia == y.ia && x.ib == y.ib; }

}  // namespace

GjkResult gjk_distance(Pair& pair, const Simplex& start, int max_iterations) {
  GjkResult res;
  Simplex s = start;
  for (int k = 0; k < s.count; ++k) s.pts[k].p = pair.point(s.pts[k].ia, s.pts[k].ib);
  Vec3 v;
  if (s.count == 0) {
    // Cold start: the support along the offset of the two origins (a point of M near the closest one).
    s.pts[0] = pair.support(-pair.t);
    s.count = 1;
  }
  // Reduce the start simplex.
  switch (s.count) {
    case 1: v = s.pts[0].p; break;
    case 2: v = closest_segment(s); break;
    case 3: v = closest_triangle(s); break;
    default:
      if (closest_tetrahedron(s, v)) {
        res.outcome = GjkOutcome::kOverlap;
        res.simplex = s;
        return res;
      }
  }
  const double touch2 = (contact_tol::kTouching * pair.scale) * (contact_tol::kTouching * pair.scale);
  double vv = v.squaredNorm();
  for (int it = 0; it < max_iterations; ++it) {
    res.iterations = it + 1;
    if (vv <= touch2) {
      res.outcome = GjkOutcome::kTouching;
      res.v = v;
      res.simplex = s;
      return res;
    }
    const MPoint w = pair.support(-v);
    bool known = false;
    for (int k = 0; k < s.count; ++k) known = known || same_point(w, s.pts[k]);
    // Duality gap: |v| - (v . w)/|v| bounds the distance error from above (v . w / |v| is a lower bound).
    const double vn = std::sqrt(vv);
    if (known || vv - v.dot(w.p) <= vn * std::max(pair.gjk_relative * vn, contact_tol::kGjkAbsolute * pair.scale)) {
      res.outcome = GjkOutcome::kSeparated;
      res.v = v;
      res.simplex = s;
      return res;
    }
    Simplex next = s;
    next.pts[next.count++] = w;
    Vec3 nv;
    switch (next.count) {
      case 2: nv = closest_segment(next); break;
      case 3: nv = closest_triangle(next); break;
      default:
        if (closest_tetrahedron(next, nv)) {
          res.outcome = GjkOutcome::kOverlap;
          res.simplex = next;
          res.v = Vec3::Zero();
          return res;
        }
    }
    const double nvv = nv.squaredNorm();
    if (!(nvv < vv)) {
      // No progress: the previous simplex already gave the closest point (to rounding).
      res.outcome = GjkOutcome::kSeparated;
      res.v = v;
      res.simplex = s;
      return res;
    }
    s = next;
    v = nv;
    vv = nvv;
  }
  res.outcome = GjkOutcome::kNotConverged;
  res.v = v;
  res.simplex = s;
  return res;
}

}  // namespace crush::cp
