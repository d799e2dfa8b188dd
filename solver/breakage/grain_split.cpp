#include "solver/breakage/grain_split.h"

#include <cmath>

namespace crush {

const char* to_string(VelocityInheritance v) {
  switch (v) {
    case VelocityInheritance::kParent: return "parent";
    case VelocityInheritance::kRigidConsistent: return "rigid_consistent";
  }
  return "unknown";
}

bool exceeds_generation_limit(int generation, int max_fractures) {
  return max_fractures >= 0 && generation > max_fractures;
}

GrainSplit split_grain(const ConvexPolyhedron& shape, const Vec3& velocity, const Vec3& angular_velocity,
                       int generation, const Vec3& plane_normal, double min_volume,
                       VelocityInheritance inheritance, double density) {
  GrainSplit out;
  if (generation < 0) {
    out.status = BreakageStatus::kInvalidGeneration;
    return out;
  }
  if (!velocity.allFinite() || !angular_velocity.allFinite() || !std::isfinite(density) || !(density > 0.0)) {
    out.status = BreakageStatus::kNonFiniteInput;
    return out;
  }
  if (shape.vertex_count() < 4) {
    out.status = BreakageStatus::kInvalidShape;
    return out;
  }
  const MassProperties parent = compute_mass_properties(shape, density);
  if (!(parent.volume > 0.0)) {
    out.status = BreakageStatus::kInvalidShape;
    return out;
  }
  out.plane_point = parent.centroid;  // "passing through the center of mass of the original particle"
  SplitResult cut = split_by_plane(shape, plane_normal, parent.centroid, min_volume);
  out.split_status = cut.status;
  if (cut.status != SplitStatus::kOk) {
    out.status = BreakageStatus::kSplitRefused;
    return out;
  }
  out.plane_normal = plane_normal.normalized();
  out.cut_area = cut.cut_area;
  out.cut_polygon = std::move(cut.cut_polygon);
  out.children[0].shape = std::move(cut.below);
  out.children[1].shape = std::move(cut.above);
  for (ChildGrain& child : out.children) {
    child.mass = compute_mass_properties(child.shape, density);
    child.generation = generation + 1;
    child.angular_velocity = angular_velocity;
    child.velocity = inheritance == VelocityInheritance::kRigidConsistent
                         ? Vec3(velocity + angular_velocity.cross(child.mass.centroid - parent.centroid))
                         : velocity;
  }
  return out;
}

}  // namespace crush
