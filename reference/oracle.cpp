#include "reference/oracle.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <vector>

#include "reference/contact_method.h"

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace crush::ref {
namespace {

// Closest point of triangle (p0, p1, p2) to point x, as barycentric weights (Ericson, Real-Time Collision
// Detection, Sec. 5.1.5): exact region tests, no iteration.
std::array<double, 3> closest_on_triangle(const Vec3& x, const Vec3& p0, const Vec3& p1, const Vec3& p2) {
  const Vec3 ab = p1 - p0, ac = p2 - p0, ap = x - p0;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return {1.0, 0.0, 0.0};
  const Vec3 bp = x - p1;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return {0.0, 1.0, 0.0};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    const double v = d1 / (d1 - d3);
    return {1.0 - v, v, 0.0};
  }
  const Vec3 cp = x - p2;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return {0.0, 0.0, 1.0};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    const double w = d2 / (d2 - d6);
    return {1.0 - w, 0.0, w};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {0.0, 1.0 - w, w};
  }
  if (!(va + vb + vc > 0.0)) {  // collinear corners: the neighbouring triangles cover its edges
    const double e0 = ap.squaredNorm(), e1 = bp.squaredNorm(), e2 = cp.squaredNorm();
    if (e0 <= e1 && e0 <= e2) return {1.0, 0.0, 0.0};
    return e1 <= e2 ? std::array<double, 3>{0.0, 1.0, 0.0} : std::array<double, 3>{0.0, 0.0, 1.0};
  }
  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  return {1.0 - v - w, v, w};
}

// One triangle of the hull of A - B: the input indices of its corners (each one pair (i, j)), its outward
// unit normal n and offset o (n . x = o on its plane; o > 0 when the origin is inside).
struct HullTriangle {
  std::array<std::size_t, 3> corner;
  Vec3 normal;
  double offset;
};

// The triangulated hull of `points` through Qhull ("Qt": merged coplanar facets are triangulated and keep
// the merged facet's normal). Qhull's messages go to an in-memory sink: nothing is printed. Empty on failure.
// Qhull is called directly (not through crush::convex_hull) because the oracle needs the point ids of the
// corners and must not reject the many coincident or coplanar differences of aligned shapes.
std::vector<HullTriangle> triangulated_hull(const std::vector<Vec3>& points) {
  std::vector<HullTriangle> out;
  std::vector<coordT> coords;
  coords.reserve(points.size() * 3);
  for (const Vec3& p : points) coords.insert(coords.end(), {p.x(), p.y(), p.z()});
  char* sink_buf = nullptr;
  std::size_t sink_len = 0;
  FILE* sink = open_memstream(&sink_buf, &sink_len);
  qhT qh_storage;
  qhT* qh = &qh_storage;
  qh_zero(qh, sink);
  char options[] = "qhull Qt";
  const int exitcode =
      qh_new_qhull(qh, 3, static_cast<int>(points.size()), coords.data(), False, options, nullptr, sink);
  bool ok = exitcode == qh_ERRnone;
  if (ok) {
    facetT* facet;
    FORALLfacets {
      vertexT* vertex;
      vertexT** vertexp;
      HullTriangle t{};
      int k = 0;
      FOREACHvertex_(facet->vertices) {
        if (k < 3) t.corner[static_cast<std::size_t>(k)] = static_cast<std::size_t>(qh_pointid(qh, vertex->point));
        ++k;
      }
      if (k != 3) {  // "Qt" makes every facet a triangle; anything else is a Qhull failure
        ok = false;
        break;
      }
      t.normal = Vec3(facet->normal[0], facet->normal[1], facet->normal[2]);
      out.push_back(t);
    }
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong = 0, totlong = 0;
  qh_memfreeshort(qh, &curlong, &totlong);
  if (sink) std::fclose(sink);
  std::free(sink_buf);
  if (!ok) out.clear();
  // Offsets from our own coordinates (the mean of the three corners), so that they are consistent with
  // the closest-point computation below.
  for (HullTriangle& t : out) {
    const Vec3 mean = (points[t.corner[0]] + points[t.corner[1]] + points[t.corner[2]]) / 3.0;
    t.offset = t.normal.dot(mean);
  }
  return out;
}

// The oracle on vertex lists already in the pair-local frame; `origin` is added back to the witness point.
ContactResult oracle_local(const std::vector<Vec3>& va, const std::vector<Vec3>& vb, const Vec3& origin) {
  ContactResult r;
  const std::size_t na = va.size(), nb = vb.size();
  std::vector<Vec3> diff;
  diff.reserve(na * nb);
  double size = 0.0;
  for (std::size_t i = 0; i < na; ++i)
    for (std::size_t j = 0; j < nb; ++j) {
      diff.push_back(va[i] - vb[j]);
      size = std::max(size, diff.back().norm());
    }
  const std::vector<HullTriangle> hull = triangulated_hull(diff);
  if (hull.empty()) {
    r.status = ContactStatus::kDegenerate;
    return r;
  }
  std::size_t nearest = 0;
  for (std::size_t f = 1; f < hull.size(); ++f)
    if (hull[f].offset < hull[nearest].offset) nearest = f;
  const double min_offset = hull[nearest].offset;

  // Closest point of a triangle of the hull to x; keeps the best.
  struct Witness {
    double dist2 = std::numeric_limits<double>::infinity();
    std::size_t triangle = 0;
    std::array<double, 3> w{};
    Vec3 point = Vec3::Zero();
  };
  auto closest = [&](std::size_t f, const Vec3& x, Witness& best) {
    const HullTriangle& t = hull[f];
    const std::array<double, 3> w = closest_on_triangle(x, diff[t.corner[0]], diff[t.corner[1]], diff[t.corner[2]]);
    const Vec3 p = w[0] * diff[t.corner[0]] + w[1] * diff[t.corner[1]] + w[2] * diff[t.corner[2]];
    const double dist2 = (p - x).squaredNorm();
    if (dist2 < best.dist2) best = {dist2, f, w, p};
  };

  Witness best;
  if (min_offset > 0.0) {
    // Overlap: the nearest facet plane gives the minimum translation; its foot point lies on that facet
    // (on one of the triangles of that facet, which are found as the triangles nearest to the foot).
    const Vec3 foot = min_offset * hull[nearest].normal;
    for (std::size_t f = 0; f < hull.size(); ++f) closest(f, foot, best);
    r.normal = hull[nearest].normal;
    r.gap = -min_offset;
  } else {
    // Apart (or touching): exact distance to the hull's triangles. Only those facing the origin (offset <= 0)
    // can hold the closest point, but near touching the foot may lie on a triangle of the same merged facet
    // whose offset rounded to +1e-17; every boundary point is at least the true distance away, so testing
    // all triangles is exact and safe.
    for (std::size_t f = 0; f < hull.size(); ++f) closest(f, Vec3::Zero(), best);
    const double dist = best.point.norm();
    r.gap = dist;
    r.normal = dist > oracle_tol::kTouching * size ? Vec3(-best.point / dist) : hull[nearest].normal;
  }
  Vec3 on_a = Vec3::Zero(), on_b = Vec3::Zero();
  for (std::size_t k = 0; k < 3; ++k) {
    const std::size_t pair = hull[best.triangle].corner[k];
    on_a += best.w[k] * va[pair / nb];
    on_b += best.w[k] * vb[pair % nb];
  }
  r.status = ContactStatus::kOk;
  r.type = ContactType::kPoint;
  r.add_point(0.5 * (on_a + on_b) + origin, r.gap);
  r.iterations = static_cast<int>(hull.size());  // triangles of A - B examined
  return r;
}

bool valid_shape(const ConvexPolyhedron& s) {
  if (s.vertex_count() < 4) return false;
  for (const Vec3& v : s.vertices())
    if (!v.allFinite()) return false;
  return true;
}

bool valid_pose(const Pose& p) {
  return p.translation.allFinite() && p.rotation.coeffs().allFinite() && p.rotation.norm() > 0.0;
}

}  // namespace

ContactResult oracle_contact(const ConvexPolyhedron& a, const Pose& pose_a, const ConvexPolyhedron& b,
                             const Pose& pose_b) {
  if (!valid_shape(a) || !valid_shape(b) || !valid_pose(pose_a) || !valid_pose(pose_b)) {
    ContactResult r;
    r.status = ContactStatus::kInvalidInput;
    return r;
  }
  // Pair-local frame: origin at A's translation. B's offset is one subtraction of two world vectors, the
  // only place where the distance from the world origin costs digits.
  const Mat3 ra = pose_a.rotation.normalized().toRotationMatrix();
  const Mat3 rb = pose_b.rotation.normalized().toRotationMatrix();
  const Vec3 b_offset = pose_b.translation - pose_a.translation;
  std::vector<Vec3> va, vb;
  va.reserve(a.vertices().size());
  vb.reserve(b.vertices().size());
  for (const Vec3& x : a.vertices()) va.push_back(ra * x);
  for (const Vec3& x : b.vertices()) vb.push_back(rb * x + b_offset);
  return oracle_local(va, vb, pose_a.translation);
}

ContactResult oracle_contact(const ConvexPolyhedron& a_world, const ConvexPolyhedron& b_world) {
  if (!valid_shape(a_world) || !valid_shape(b_world)) {
    ContactResult r;
    r.status = ContactStatus::kInvalidInput;
    return r;
  }
  Vec3 centre = Vec3::Zero();
  for (const Vec3& x : a_world.vertices()) centre += x;
  centre /= static_cast<double>(a_world.vertex_count());
  std::vector<Vec3> va, vb;
  va.reserve(a_world.vertices().size());
  vb.reserve(b_world.vertices().size());
  for (const Vec3& x : a_world.vertices()) va.push_back(x - centre);
  for (const Vec3& x : b_world.vertices()) vb.push_back(x - centre);
  return oracle_local(va, vb, centre);
}

}  // namespace crush::ref

// ---------------------------------------------------------------- the oracle behind ContactMethod

namespace crush::ref {
namespace {

class OracleShape final : public PreparedShape {
 public:
  explicit OracleShape(const ConvexPolyhedron& s) : PreparedShape(s) {}
};

class OracleMethod final : public ContactMethod {
 public:
  std::string name() const override { return "oracle"; }
  std::unique_ptr<PreparedShape> prepare(const ConvexPolyhedron& body_shape) const override {
    return std::make_unique<OracleShape>(body_shape);
  }
  ContactResult query(const PreparedShape& a, const Pose& pose_a, const PreparedShape& b, const Pose& pose_b,
                      PairCache* /*cache*/) const override {
    return detail::checked(oracle_contact(a.shape(), pose_a, b.shape(), pose_b), false);
  }
};

}  // namespace

std::unique_ptr<ContactMethod> detail::make_oracle_method() { return std::make_unique<OracleMethod>(); }

}  // namespace crush::ref
