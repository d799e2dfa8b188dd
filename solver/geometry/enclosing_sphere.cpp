#include "solver/geometry/enclosing_sphere.h"

#include <algorithm>
#include <cmath>

#include "solver/common/tolerances.h"

namespace crush {

const char* to_string(EnclosingSphereStatus s) {
  switch (s) {
    case EnclosingSphereStatus::kOk: return "ok";
    case EnclosingSphereStatus::kEmpty: return "empty";
    case EnclosingSphereStatus::kNonFiniteInput: return "non_finite_input";
  }
  return "unknown";
}

namespace {

struct Ball {
  Vec3 c = Vec3::Zero();
  double r2 = -1.0;  // squared radius; < 0 is the empty ball
};

Ball ball_of(const Vec3& a) { return {a, 0.0}; }

Ball ball_of(const Vec3& a, const Vec3& b) {
  const Vec3 c = 0.5 * (a + b);
  return {c, (a - c).squaredNorm()};
}

// Smallest ball with a, b, c on its boundary: the circumcircle's ball (centre in the triangle's plane).
// A degenerate (collinear) triangle falls back to the ball of its two farthest points.
Ball ball_of(const Vec3& a, const Vec3& b, const Vec3& c, double area_floor) {
  const Vec3 ab = b - a, ac = c - a;
  const Vec3 n = ab.cross(ac);
  const double n2 = n.squaredNorm();
  if (n2 <= area_floor * area_floor) {
    Ball best = ball_of(a, b);
    for (const Ball& t : {ball_of(a, c), ball_of(b, c)})
      if (t.r2 > best.r2) best = t;
    return best;
  }
  const Vec3 off = (ac.squaredNorm() * n.cross(ab) + ab.squaredNorm() * ac.cross(n)) / (2.0 * n2);
  return {a + off, off.squaredNorm()};
}

// Ball with a, b, c, d on its boundary: the circumsphere. Coplanar points (no circumsphere) fall back to
// the smallest of the four triangle balls that contains the fourth point.
Ball ball_of(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, double area_floor, double volume_floor,
             double slack) {
  const Vec3 u = b - a, v = c - a, w = d - a;
  const double det = u.dot(v.cross(w));
  if (std::abs(det) <= volume_floor) {
    const Vec3 pts[4] = {a, b, c, d};
    Ball best;
    for (int skip = 0; skip < 4; ++skip) {
      const Vec3& p = pts[skip];
      const Vec3& q0 = pts[(skip + 1) % 4];
      const Vec3& q1 = pts[(skip + 2) % 4];
      const Vec3& q2 = pts[(skip + 3) % 4];
      const Ball t = ball_of(q0, q1, q2, area_floor);
      const double rr = std::sqrt(t.r2) + slack;
      if ((p - t.c).squaredNorm() <= rr * rr && (best.r2 < 0.0 || t.r2 < best.r2)) best = t;
    }
    if (best.r2 >= 0.0) return best;
    return ball_of(a, b, c, area_floor);
  }
  // Solve [u v w]^T x = 0.5 (|u|^2, |v|^2, |w|^2) by Cramer's rule (x = centre - a).
  const Vec3 rhs(0.5 * u.squaredNorm(), 0.5 * v.squaredNorm(), 0.5 * w.squaredNorm());
  const Vec3 x = (rhs[0] * v.cross(w) + rhs[1] * w.cross(u) + rhs[2] * u.cross(v)) / det;
  return {a + x, x.squaredNorm()};
}

bool outside(const Ball& b, const Vec3& p, double slack) {
  if (b.r2 < 0.0) return true;
  const double rr = std::sqrt(b.r2) + slack;
  return (p - b.c).squaredNorm() > rr * rr;
}

}  // namespace

EnclosingSphere smallest_enclosing_sphere(const std::vector<Vec3>& pts) {
  EnclosingSphere out;
  if (pts.empty()) {
    out.status = EnclosingSphereStatus::kEmpty;
    return out;
  }
  Vec3 lo = pts[0], hi = pts[0];
  for (const Vec3& p : pts) {
    if (!p.allFinite()) {
      out.status = EnclosingSphereStatus::kNonFiniteInput;
      return out;
    }
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double extent = (hi - lo).norm();
  const double slack = tol::kEnclosingSphereSlack * extent;
  const double area_floor = tol::kEnclosingSphereSlack * extent * extent;
  const double volume_floor = tol::kEnclosingSphereSlack * extent * extent * extent;
  // Work about the box centre, so that points far from the origin keep their relative precision.
  const Vec3 origin = 0.5 * (lo + hi);
  std::vector<Vec3> local;
  local.reserve(pts.size());
  for (const Vec3& p : pts) local.push_back(p - origin);
  const std::size_t n = local.size();
  // Welzl with the support set grown one point at a time: a point outside the ball of the points
  // before it must lie on the boundary of their ball together with it.
  Ball b = ball_of(local[0]);
  for (std::size_t i = 1; i < n; ++i) {
    if (!outside(b, local[i], slack)) continue;
    b = ball_of(local[i]);
    for (std::size_t j = 0; j < i; ++j) {
      if (!outside(b, local[j], slack)) continue;
      b = ball_of(local[i], local[j]);
      for (std::size_t k = 0; k < j; ++k) {
        if (!outside(b, local[k], slack)) continue;
        b = ball_of(local[i], local[j], local[k], area_floor);
        for (std::size_t l = 0; l < k; ++l) {
          if (!outside(b, local[l], slack)) continue;
          b = ball_of(local[i], local[j], local[k], local[l], area_floor, volume_floor, slack);
        }
      }
    }
  }
  out.centre = origin + b.c;
  out.radius = std::sqrt(std::max(0.0, b.r2));
  return out;
}

double circumscribed_diameter(const std::vector<Vec3>& points, double fallback) {
  const EnclosingSphere ball = smallest_enclosing_sphere(points);
  return ball.status == EnclosingSphereStatus::kOk ? 2.0 * ball.radius : fallback;
}

}  // namespace crush
