// Splitting a grain in two along its degradation plane (Sec. II B): the two child polyhedra, their
// velocities, generation counts, and the new fracture surface (the cut area).
//
// Frames: the polyhedron, the plane normal and the velocities must be given in one frame (world, or the
// grain's body frame with body-frame velocities); the children come back in that same frame. The plane
// passes through the parent's centre of mass (computed here, exactly, from the polyhedron).
//
// Velocities. The paper: "The newly created particles are assigned the translational and angular
// velocities of the parent particle" (VelocityInheritance::kParent). That conserves linear momentum
// (m1 + m2 = m) but not angular momentum or kinetic energy when omega != 0: each child keeps the
// parent's centre velocity v instead of the rigid velocity at its own centre, dropping the orbital part
// m_i r_i x (omega x r_i). kRigidConsistent gives each child v + omega x (c_child - c_parent) and
// omega: the velocity field is the parent's rigid field, so linear AND angular momentum and kinetic
// energy are conserved exactly (to rounding).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "solver/breakage/breakage_status.h"
#include "solver/common/types.h"
#include "solver/geometry/mass_properties.h"
#include "solver/geometry/plane_split.h"
#include "solver/geometry/polyhedron.h"

namespace crush {

enum class VelocityInheritance : std::uint8_t {
  kParent = 0,       // both children keep v and omega (the paper's choice, default)
  kRigidConsistent,  // child centre velocity v + omega x (c_child - c_parent), angular velocity omega
};
const char* to_string(VelocityInheritance v);

struct ChildGrain {
  ConvexPolyhedron shape;                  // in the input frame
  MassProperties mass;                     // exact, with the density passed to split_grain
  Vec3 velocity = Vec3::Zero();            // velocity of the child's centre of mass
  Vec3 angular_velocity = Vec3::Zero();
  int generation = 0;                      // parent's + 1
};

struct GrainSplit {
  BreakageStatus status = BreakageStatus::kOk;  // kSplitRefused: see split_status
  SplitStatus split_status = SplitStatus::kOk;  // passed on from split_by_plane, never hidden
  std::array<ChildGrain, 2> children;           // [0]: side n . (x - c) <= 0, [1]: side >= 0
  double cut_area = 0.0;                        // add to the fracture surface A (counted once per cut)
  std::vector<Vec3> cut_polygon;
  Vec3 plane_point = Vec3::Zero();              // the parent's centre of mass
  Vec3 plane_normal = Vec3::UnitZ();            // unit
};

// Splits `shape` through its centre of mass by the plane of normal `plane_normal` (need not be unit).
// min_volume >= 0 (absolute, in length^3 of the input frame): a split leaving a part of volume
// <= min_volume is refused (kSplitRefused / kPartBelowMinVolume). density > 0 scales the children's
// masses (needed for momentum bookkeeping only). kInvalidShape for an empty or zero-volume polyhedron,
// kInvalidGeneration for generation < 0, kNonFiniteInput for NaN/inf velocities.
GrainSplit split_grain(const ConvexPolyhedron& shape, const Vec3& velocity, const Vec3& angular_velocity,
                       int generation, const Vec3& plane_normal, double min_volume,
                       VelocityInheritance inheritance = VelocityInheritance::kParent, double density = 1.0);

// Packed bed (Sec. II C): "fragments that have fractured more than 10 times are discarded".
inline constexpr int kPackedBedMaxFractures = 10;

// True when a grain with `generation` splits since its original grain must be removed under a limit of
// max_fractures (removed when generation > max_fractures). A negative max_fractures means no limit.
bool exceeds_generation_limit(int generation, int max_fractures);

}  // namespace crush
