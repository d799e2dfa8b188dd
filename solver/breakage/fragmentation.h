// One breaking event of a rule's decision, from the parent grain to any number of fragments: the binary
// split along the decision's plane (split_grain, every rule that leaves BreakDecision::cells empty), or one
// fragment per cell of a multi-fragment decision. The simulation and the rule contract test both go through
// fragment_grain, so what the contract checks is what a run does.
//
// Cells: each fragment is the parent clipped by its cell's half-spaces n . (x - c) <= offset (c the parent's
// centre of mass), one split_by_plane per bound keeping the lower side. The event is refused, by name and
// with no fragment made, when a cut fails (kSplitRefused with its SplitStatus, e.g. a part at or below
// min_volume), a cell holds nothing of the grain (kEmptyFragmentCell), a fragment is a sliver (volume <=
// tol::kSliverVolumeRel of the parent's, kSliverFragment) or the fragments' volumes do not add up to the
// parent's within tol::kCellTilingRel (kCellsDoNotTile: the rule's cells overlap or leave gaps).
//
// Momentum: the children's velocities follow `inheritance` as in split_grain (grain_split.h): kParent gives
// every fragment v and omega (linear momentum conserved; the paper's choice), kRigidConsistent gives
// v + omega x (c_i - c) and omega (linear and angular momentum and kinetic energy conserved).
// New surface: cut_area = (sum of the fragments' surface areas - the parent's) / 2 for cells; the cut
// polygon's area for the binary split (as split_grain).
#pragma once

#include <vector>

#include "solver/breakage/breakage_rule.h"
#include "solver/breakage/grain_split.h"

namespace crush {

struct GrainFragments {
  BreakageStatus status = BreakageStatus::kOk;  // kOk, or why the event was refused (no children then)
  SplitStatus split_status = SplitStatus::kOk;  // the failing cut's status when status == kSplitRefused
  std::vector<ChildGrain> children;             // >= 2 when kOk; binary: [0] below the plane, [1] above
  double cut_area = 0.0;                        // new fracture surface of the event
  Vec3 plane_point = Vec3::Zero();              // the parent's centre of mass
};

// The fragments of `shape` (in any frame) for decision `d`, whose normals are mapped into the shape's frame
// by `to_shape_frame` (the grain's rotation when the rule decided in the body frame). Arguments otherwise
// as split_grain.
GrainFragments fragment_grain(const ConvexPolyhedron& shape, const Vec3& velocity, const Vec3& angular_velocity,
                              int generation, const BreakDecision& d, const Mat3& to_shape_frame,
                              double min_volume, VelocityInheritance inheritance = VelocityInheritance::kParent,
                              double density = 1.0);

// Total area of the faces of p.
double surface_area(const ConvexPolyhedron& p);

}  // namespace crush
