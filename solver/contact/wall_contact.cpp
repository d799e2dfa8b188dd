#include "solver/contact/wall_contact.h"

#include <cmath>
#include <vector>

namespace crush {
namespace {

struct WallPoint {
  Vec3 x;       // midway point
  double gap;
  Vec3 normal;  // per-point normal (cylinder: radial inward)
};

bool finite_pose(const Pose& p) {
  return p.rotation.coeffs().allFinite() && p.translation.allFinite() && p.rotation.squaredNorm() > 0.0;
}

double body_radius(const ConvexPolyhedron& p) {
  double r2 = 0.0;
  for (const Vec3& v : p.vertices()) r2 = std::fmax(r2, v.squaredNorm());
  return std::sqrt(r2);
}

// Fills res from candidate points: type from the count within `tol` of the deepest, points reduced
// deterministically (deepest first, then repeatedly the farthest from the chosen) to kMaxContactPoints.
void finish(std::vector<WallPoint>& pts, double min_gap, double tol, ContactResult& res) {
  res.status = ContactStatus::kOk;
  res.gap = min_gap;
  if (pts.empty()) {
    res.type = ContactType::kNone;
    return;
  }
  int near = 0;
  std::size_t deepest = 0;
  for (std::size_t k = 0; k < pts.size(); ++k) {
    if (pts[k].gap <= min_gap + tol) ++near;
    if (pts[k].gap < pts[deepest].gap) deepest = k;
  }
  res.type = near == 1 ? ContactType::kPoint : (near == 2 ? ContactType::kLine : ContactType::kArea);
  res.normal = pts[deepest].normal;
  if (static_cast<int>(pts.size()) <= kMaxContactPoints) {
    for (const WallPoint& p : pts) res.add_point(p.x, p.gap);
    return;
  }
  std::vector<double> dmin(pts.size(), INFINITY);
  std::vector<char> taken(pts.size(), 0);
  std::size_t cur = deepest;
  while (res.point_count < kMaxContactPoints) {
    taken[cur] = 1;
    res.add_point(pts[cur].x, pts[cur].gap);
    std::size_t next = pts.size();
    for (std::size_t k = 0; k < pts.size(); ++k) {
      if (taken[k]) continue;
      dmin[k] = std::fmin(dmin[k], (pts[k].x - pts[cur].x).squaredNorm());
      if (next == pts.size() || dmin[k] > dmin[next]) next = k;
    }
    if (next == pts.size()) break;
    cur = next;
  }
}

}  // namespace

ContactResult plane_wall_contact(const ConvexPolyhedron& grain, const Pose& pose, const PlaneWall& wall,
                                 const WallContactOptions& options) {
  ContactResult res;
  const double nn = wall.normal.norm();
  if (!finite_pose(pose) || !wall.point.allFinite() || !wall.normal.allFinite() || !(nn > 0.0) ||
      !std::isfinite(options.margin) || options.margin < 0.0 || !std::isfinite(options.manifold_tolerance) ||
      options.manifold_tolerance < 0.0) {
    res.status = ContactStatus::kInvalidInput;
    return res;
  }
  if (grain.vertex_count() < 4) {
    res.status = ContactStatus::kDegenerate;
    return res;
  }
  const Vec3 n = wall.normal / nn;
  const Mat3 r = pose.rotation.normalized().toRotationMatrix();
  const Vec3 nb = r.transpose() * n;                     // the normal in the body frame
  const double offset = n.dot(pose.translation - wall.point);   // one subtraction of the large coordinates
  std::vector<WallPoint> pts;
  double min_gap = INFINITY;
  for (const Vec3& v : grain.vertices()) {
    const double g = nb.dot(v) + offset;
    min_gap = std::fmin(min_gap, g);
    if (g <= options.margin) {
      const Vec3 x = r * v + pose.translation;
      pts.push_back({x - 0.5 * g * n, g, n});
    }
  }
  res.normal = n;
  finish(pts, min_gap, options.manifold_tolerance * body_radius(grain), res);
  return res;
}

ContactResult cylinder_wall_contact(const ConvexPolyhedron& grain, const Pose& pose, const CylinderWall& wall,
                                    const WallContactOptions& options) {
  ContactResult res;
  if (!finite_pose(pose) || !wall.axis_point.allFinite() || !std::isfinite(wall.radius) || !(wall.radius > 0.0) ||
      !std::isfinite(options.margin) || options.margin < 0.0 || !std::isfinite(options.manifold_tolerance) ||
      options.manifold_tolerance < 0.0) {
    res.status = ContactStatus::kInvalidInput;
    return res;
  }
  if (grain.vertex_count() < 4) {
    res.status = ContactStatus::kDegenerate;
    return res;
  }
  const Mat3 r = pose.rotation.normalized().toRotationMatrix();
  const Vec3 c = pose.translation - wall.axis_point;   // grain origin relative to the axis
  std::vector<WallPoint> pts;
  double min_gap = INFINITY;
  Vec3 deepest_normal = Vec3::Zero();
  for (const Vec3& v : grain.vertices()) {
    const Vec3 rel = r * v + c;
    const double rho = std::hypot(rel.x(), rel.y());
    const double g = wall.radius - rho;
    const Vec3 inward = rho > 0.0 ? Vec3(-rel.x() / rho, -rel.y() / rho, 0.0) : Vec3::Zero();
    if (g < min_gap) {
      min_gap = g;
      deepest_normal = inward;
    }
    if (g <= options.margin) pts.push_back({rel + wall.axis_point - 0.5 * g * inward, g, inward});
  }
  if (!pts.empty() && !(deepest_normal.squaredNorm() > 0.0)) {
    res.status = ContactStatus::kDegenerate;   // the deepest vertex on the axis: no radial direction
    return res;
  }
  res.normal = deepest_normal.squaredNorm() > 0.0 ? deepest_normal : Vec3::UnitX();
  finish(pts, min_gap, options.manifold_tolerance * body_radius(grain), res);
  return res;
}

}  // namespace crush
