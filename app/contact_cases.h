// The pairs of `crushbench contact-check`: random grain pairs in three overlap regimes and the hard cases
// (parallel faces, touching, crossing edges, edge on face, slivers, size ratio, far from the origin, warm start),
// each with the exact oracle's answer (reference::oracle_contact) for the same pair.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "solver/common/types.h"
#include "solver/contact/contact_types.h"
#include "solver/geometry/polyhedron.h"

namespace crush::app {

namespace contact_case_tol {
// Target signed gaps of the random regimes, as fractions of d (circumscribed diameter of A). Unit: fraction of d.
inline constexpr double kSeparatedGap = 0.05;
inline constexpr double kShallowGap = -0.01;
inline constexpr double kDeepGap = -0.20;
// The offset search stops when the oracle's gap is this close to the target. Unit: fraction of the case's
// length scale (d, or B's d for size_ratio).
inline constexpr double kTargetSlack = 1e-12;
// Iteration cap of the offset search (Illinois regula falsi on a bracket; typically 6-15 oracle calls).
inline constexpr int kMaxSearchSteps = 80;
// Hard cubes: overlap of face_face, edge_edge and edge_face as a fraction of the edge length. Unit: ratio.
inline constexpr double kCubeOverlap = 0.01;
// sliver: box thickness and overlap, fractions of d of the cube underneath. Unit: fraction of d.
inline constexpr double kSliverThickness = 1e-3;
inline constexpr double kSliverOverlap = 1e-4;
// size_ratio: B is this many times smaller than A; overlap is kSizeRatioOverlap of B's d.
inline constexpr double kSizeRatio = 100.0;
inline constexpr double kSizeRatioOverlap = 0.01;
// far: both bodies translated by this many d from the origin.
inline constexpr double kFarDistance = 1e4;
// warm: one step of motion of B: rotation (degrees) about a random axis and translation (fraction of d).
inline constexpr double kWarmRotationDeg = 0.5;
inline constexpr double kWarmTranslation = 1e-3;
// An oracle gap below -kOverlapFloor * d counts as overlapping (for "missed_overlap"); touching pairs (|gap| at
// rounding level) therefore never count as missed. Unit: fraction of d.
inline constexpr double kOverlapFloor = 1e-9;
// Gap error floor: relative gap error is |gap - gap_oracle| / max(|gap_oracle|, kGapErrorFloor * d). Unit: fraction of d.
inline constexpr double kGapErrorFloor = 1e-3;
}  // namespace contact_case_tol

enum class CaseStatus : std::uint8_t {
  kOk = 0,
  kGrainFailed,    // random_grain or the cube/box hull did not build (after retries)
  kSearchFailed,   // the offset search found no bracket or did not reach the target gap
  kOracleFailed,   // the oracle returned a status other than kOk
};
const char* to_string(CaseStatus s);

struct ContactPairCase {
  ConvexPolyhedron a, b;   // body frames
  Pose pose_a, pose_b;     // where the pair is evaluated
  // warm only: the poses one time step earlier (the method's cache is filled there first).
  bool has_previous = false;
  Pose prev_pose_a, prev_pose_b;
  ContactResult oracle;    // reference::oracle_contact at (pose_a, pose_b)
  double d = 1.0;          // circumscribed diameter of A (length scale of the gap error floor)
};

struct ContactCaseSet {
  std::string name;
  // Gap error: true = |gap - gap_oracle| / d (touching, where gap_oracle is 0); false = relative (see tolerances).
  bool absolute_gap_error = false;
  std::vector<ContactPairCase> pairs;
};

struct ContactCaseOptions {
  int pairs = 50;
  std::uint64_t seed = 1;
  int vertices = 30;
  Vec3 half_axes{1.0, 0.9, 0.85};
};

// The case names in output order.
std::vector<std::string> contact_case_names();

// Builds every case with opt.pairs pairs each (same seed -> same pairs, bit for bit). On failure `message` says
// which case and pair.
CaseStatus make_contact_cases(const ContactCaseOptions& opt, std::vector<ContactCaseSet>& out, std::string& message);

// FNV-1a hash of every pair's vertices, poses and oracle gap bits (determinism checks).
std::uint64_t pair_geometry_hash(const std::vector<ContactCaseSet>& cases);

}  // namespace crush::app
