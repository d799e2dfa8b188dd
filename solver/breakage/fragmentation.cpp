#include "solver/breakage/fragmentation.h"

#include <cmath>

#include "solver/breakage/breakage_tolerances.h"
#include "solver/common/tolerances.h"
#include "solver/geometry/polygon.h"

namespace crush {

double surface_area(const ConvexPolyhedron& p) {
  double a = 0.0;
  std::vector<Vec3> loop;
  for (int f = 0; f < p.face_count(); ++f) {
    loop.clear();
    for (int i : p.face(f)) loop.push_back(p.vertex(i));
    a += polygon_area(loop);
  }
  return a;
}

namespace {

GrainFragments refused(BreakageStatus s, SplitStatus split = SplitStatus::kOk) {
  GrainFragments out;
  out.status = s;
  out.split_status = split;
  return out;
}

// True when every vertex of p is at most tol::kSplitOnPlane * (its box diagonal) above the plane: the
// half-space holds all of p (split_by_plane said the plane misses it).
bool all_below(const ConvexPolyhedron& p, const Vec3& n, const Vec3& point) {
  Vec3 lo = p.vertex(0), hi = p.vertex(0);
  for (const Vec3& v : p.vertices()) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const double eps = tol::kSplitOnPlane * (hi - lo).norm();
  for (const Vec3& v : p.vertices())
    if (n.dot(v - point) > eps) return false;
  return true;
}

GrainFragments from_cells(const ConvexPolyhedron& shape, const Vec3& velocity, const Vec3& angular_velocity,
                          int generation, const std::vector<FragmentCell>& cells, const Mat3& frame,
                          double min_volume, VelocityInheritance inheritance, double density) {
  if (generation < 0) return refused(BreakageStatus::kInvalidGeneration);
  if (!velocity.allFinite() || !angular_velocity.allFinite() || !std::isfinite(density) || !(density > 0.0))
    return refused(BreakageStatus::kNonFiniteInput);
  if (shape.vertex_count() < 4) return refused(BreakageStatus::kInvalidShape);
  const MassProperties parent = compute_mass_properties(shape, density);
  if (!(parent.volume > 0.0)) return refused(BreakageStatus::kInvalidShape);
  if (cells.size() < 2) return refused(BreakageStatus::kCellsDoNotTile);
  if (!(min_volume >= 0.0)) return refused(BreakageStatus::kSplitRefused, SplitStatus::kInvalidPlane);

  GrainFragments out;
  out.plane_point = parent.centroid;
  double volume_sum = 0.0, area_sum = 0.0;
  for (const FragmentCell& cell : cells) {
    ConvexPolyhedron piece = shape;
    for (const CellBound& b : cell) {
      const Vec3 n = frame * b.normal;
      const double nn = n.norm();
      if (!n.allFinite() || !std::isfinite(b.offset) || !(nn > 0.0))
        return refused(BreakageStatus::kSplitRefused, SplitStatus::kInvalidPlane);
      const Vec3 point = parent.centroid + (b.offset / nn) * n;
      SplitResult cut = split_by_plane(piece, n, point, 0.0);
      if (cut.status == SplitStatus::kOk) {
        piece = std::move(cut.below);
      } else if (cut.status == SplitStatus::kPlaneMissesBody) {
        if (!all_below(piece, n / nn, point)) return refused(BreakageStatus::kEmptyFragmentCell);
      } else {
        return refused(BreakageStatus::kSplitRefused, cut.status);
      }
    }
    ChildGrain child;
    child.mass = compute_mass_properties(piece, density);
    if (!(child.mass.volume > min_volume))
      return refused(BreakageStatus::kSplitRefused, SplitStatus::kPartBelowMinVolume);
    if (!(child.mass.volume > tol::kSliverVolumeRel * parent.volume)) return refused(BreakageStatus::kSliverFragment);
    volume_sum += child.mass.volume;
    area_sum += surface_area(piece);
    child.shape = std::move(piece);
    child.generation = generation + 1;
    child.angular_velocity = angular_velocity;
    child.velocity = inheritance == VelocityInheritance::kRigidConsistent
                         ? Vec3(velocity + angular_velocity.cross(child.mass.centroid - parent.centroid))
                         : velocity;
    out.children.push_back(std::move(child));
  }
  if (!(std::abs(volume_sum - parent.volume) <= tol::kCellTilingRel * parent.volume))
    return refused(BreakageStatus::kCellsDoNotTile);
  out.cut_area = 0.5 * (area_sum - surface_area(shape));
  return out;
}

}  // namespace

GrainFragments fragment_grain(const ConvexPolyhedron& shape, const Vec3& velocity, const Vec3& angular_velocity,
                              int generation, const BreakDecision& d, const Mat3& to_shape_frame,
                              double min_volume, VelocityInheritance inheritance, double density) {
  if (!d.cells.empty())
    return from_cells(shape, velocity, angular_velocity, generation, d.cells, to_shape_frame, min_volume,
                      inheritance, density);
  GrainSplit split = split_grain(shape, velocity, angular_velocity, generation, to_shape_frame * d.plane_normal,
                                 min_volume, inheritance, density);
  GrainFragments out;
  out.status = split.status;
  out.split_status = split.split_status;
  out.plane_point = split.plane_point;
  if (split.status != BreakageStatus::kOk) return out;
  out.cut_area = split.cut_area;
  out.children.reserve(2);
  for (ChildGrain& c : split.children) out.children.push_back(std::move(c));
  return out;
}

}  // namespace crush
