#include "solver/contact/cp_sat.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "solver/contact/contact_tolerances.h"

namespace crush::cp {
namespace {

std::vector<Vec3> b_in_a(const Pair& pair) {
  std::vector<Vec3> out(static_cast<std::size_t>(pair.b->vertex_count()));
  for (int j = 0; j < pair.b->vertex_count(); ++j) out[static_cast<std::size_t>(j)] = pair.b_vertex(j);
  return out;
}

double separation(const std::vector<Vec3>& av, const std::vector<Vec3>& bv, const Vec3& n) {
  double ha = -INFINITY, lb = INFINITY;
  for (const Vec3& x : av) ha = std::max(ha, n.dot(x));
  for (const Vec3& x : bv) lb = std::min(lb, n.dot(x));
  return lb - ha;
}

// Gregorius (GDC 2013): arcs (a, b) and (c, d) on the Gauss map intersect.
bool arcs_intersect(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const Vec3 bxa = b.cross(a), dxc = d.cross(c);
  const double cba = c.dot(bxa), dba = d.dot(bxa), adc = a.dot(dxc), bdc = b.dot(dxc);
  return cba * dba < 0.0 && adc * bdc < 0.0 && cba * bdc > 0.0;
}

// Closest points of segments p1q1 and p2q2 (Ericson 5.1.9).
void closest_segments(const Vec3& p1, const Vec3& q1, const Vec3& p2, const Vec3& q2, Vec3& c1, Vec3& c2) {
  const Vec3 d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0.0, t = 0.0;
  const double c = d1.dot(r), b = d1.dot(d2);
  const double denom = a * e - b * b;
  if (denom > 0.0) s = std::clamp((b * f - c * e) / denom, 0.0, 1.0);
  t = (b * s + f) / e;
  if (t < 0.0) {
    t = 0.0;
    s = std::clamp(-c / a, 0.0, 1.0);
  } else if (t > 1.0) {
    t = 1.0;
    s = std::clamp((b - c) / a, 0.0, 1.0);
  }
  c1 = p1 + d1 * s;
  c2 = p2 + d2 * t;
}

// Foot of x on the plane of face f (vertices fv, unit normal n) if it falls inside the polygon.
bool project_inside(const std::vector<Vec3>& fv, const Vec3& n, const Vec3& x, Vec3& foot) {
  foot = x - n * n.dot(x - fv[0]);
  for (std::size_t k = 0; k < fv.size(); ++k) {
    const Vec3& p = fv[k];
    const Vec3& q = fv[(k + 1) % fv.size()];
    if ((q - p).cross(foot - p).dot(n) < 0.0) return false;
  }
  return true;
}

}  // namespace

double plane_separation(const Pair& pair, const Vec3& n) {
  double ha = -INFINITY, lb = INFINITY;
  for (int i = 0; i < pair.a->vertex_count(); ++i) ha = std::max(ha, n.dot(pair.a->vertex(i)));
  for (int j = 0; j < pair.b->vertex_count(); ++j) lb = std::min(lb, n.dot(pair.b_vertex(j)));
  return lb - ha;
}

PlaneResult sat_exhaustive(const Pair& pair) {
  const ConvexPolyhedron& A = *pair.a;
  const ConvexPolyhedron& B = *pair.b;
  const std::vector<Vec3> bv = b_in_a(pair);
  const std::vector<Vec3>& av = A.vertices();
  PlaneResult best;
  best.gap = -INFINITY;
  auto consider = [&](const Vec3& n) {
    const double s = separation(av, bv, n);
    if (s > best.gap) {
      best.gap = s;
      best.normal = n;
    }
  };
  for (int f = 0; f < A.face_count(); ++f) consider(A.face_normal(f));
  for (int g = 0; g < B.face_count(); ++g) consider(-(pair.r * B.face_normal(g)));
  for (int ea = 0; ea < A.edge_count(); ++ea) {
    const Vec3& na = A.face_normal(A.edge_faces(ea)[0]);
    const Vec3& nb = A.face_normal(A.edge_faces(ea)[1]);
    const Vec3 da = A.vertex(A.edge(ea)[1]) - A.vertex(A.edge(ea)[0]);
    for (int eb = 0; eb < B.edge_count(); ++eb) {
      const Vec3 nc = -(pair.r * B.face_normal(B.edge_faces(eb)[0]));
      const Vec3 nd = -(pair.r * B.face_normal(B.edge_faces(eb)[1]));
      if (!arcs_intersect(na, nb, nc, nd)) continue;
      const Vec3 db = pair.r * (B.vertex(B.edge(eb)[1]) - B.vertex(B.edge(eb)[0]));
      Vec3 n = da.cross(db);
      const double len = n.norm();
      if (!(len > contact_tol::kParallel * da.norm() * db.norm())) continue;
      n /= len;
      consider(n);
      consider(-n);
    }
  }
  return best;
}

PlaneResult distance_exhaustive(const Pair& pair) {
  const ConvexPolyhedron& A = *pair.a;
  const ConvexPolyhedron& B = *pair.b;
  const std::vector<Vec3> bv = b_in_a(pair);
  const std::vector<Vec3>& av = A.vertices();
  double best = INFINITY;
  Vec3 best_v = Vec3::UnitZ();
  auto consider = [&](const Vec3& pa, const Vec3& pb) {
    const Vec3 v = pb - pa;
    const double d = v.norm();
    if (d < best) {
      best = d;
      best_v = v;
    }
  };
  std::vector<Vec3> fv;
  for (int f = 0; f < A.face_count(); ++f) {
    fv.clear();
    for (int i : A.face(f)) fv.push_back(av[static_cast<std::size_t>(i)]);
    for (const Vec3& x : bv) {
      Vec3 foot;
      if (project_inside(fv, A.face_normal(f), x, foot)) consider(foot, x);
    }
  }
  for (int g = 0; g < B.face_count(); ++g) {
    fv.clear();
    for (int j : B.face(g)) fv.push_back(bv[static_cast<std::size_t>(j)]);
    const Vec3 m = pair.r * B.face_normal(g);
    for (const Vec3& x : av) {
      Vec3 foot;
      if (project_inside(fv, m, x, foot)) consider(x, foot);
    }
  }
  for (int ea = 0; ea < A.edge_count(); ++ea) {
    const Vec3& p1 = av[static_cast<std::size_t>(A.edge(ea)[0])];
    const Vec3& q1 = av[static_cast<std::size_t>(A.edge(ea)[1])];
    for (int eb = 0; eb < B.edge_count(); ++eb) {
      Vec3 c1, c2;
      closest_segments(p1, q1, bv[static_cast<std::size_t>(B.edge(eb)[0])], bv[static_cast<std::size_t>(B.edge(eb)[1])],
                       c1, c2);
      consider(c1, c2);
    }
  }
  PlaneResult r;
  r.gap = best;
  r.normal = best > 0.0 ? Vec3(best_v / best) : Vec3::UnitZ();
  return r;
}

}  // namespace crush::cp
