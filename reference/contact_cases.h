// The test pairs of `crushbench contact-check` and `crushbench contact-stability`: random grain pairs in three
// overlap regimes and the hard cases (parallel faces, touching, crossing edges, edge on face, slivers, size ratio,
// far from the origin, warm start), and the stability map's sweeps, each pair with the exact oracle's answer
// (ref::oracle_contact); and their evaluation against the oracle. One table of {name, pair maker} per kind
// (contact_cases.cpp): a new case or sweep is one function and one line there.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "reference/contact_method.h"

#include "solver/common/types.h"
#include "solver/contact/contact_types.h"
#include "solver/geometry/polyhedron.h"

namespace crush::ref {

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
// A random pair whose grains cannot overlap as deeply as its case asks (flat grains: half-axes 1,1,0.08 are
// 0.16 thick, the deep case asks for 0.2 d ~ 0.4), even with coincident centroids, is placed at this fraction of
// the gap at coincident centroids instead (the deepest overlap along its direction), and counted
// (ContactCaseSet::reduced_depth_pairs). Unit: ratio.
inline constexpr double kReachableDepthFraction = 0.5;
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
// contact-check failure thresholds: a normal off by more than this angle (rad), a relative gap error above
// this ratio (gross errors: a wrong face, a reversed normal, a depth measured to the wrong plane).
inline constexpr double kNormalOff = 0.1;
inline constexpr double kGapOff = 0.1;
}  // namespace contact_case_tol

// The stability map (`crushbench contact-stability`): its sweeps and its failure tolerance.
namespace stability_tol {
// A pair fails when its normal angle error exceeds kNormalErr (rad) or its relative gap error (the measure of
// contact-check: |gap - gap_o| / max(|gap_o|, kGapErrorFloor d)) exceeds kGapErr, or its status is not kOk, or it
// misses an overlap the oracle sees. The accuracy target: both <= 1e-6 at overlaps of 1% of d and more.
inline constexpr double kNormalErr = 1e-6;
inline constexpr double kGapErr = 1e-6;
// The targets cover overlaps of at least this fraction of d (the length scale of the cell). Unit: fraction of d.
inline constexpr double kTargetOverlap = 0.01;
// A nominal overlap (a product of two decimal constants) compares with kTargetOverlap with this relative slack.
inline constexpr double kNominalSlack = 1e-12;
// Overlap of the face_angle, size_ratio and origin_distance sweeps (fraction of d; for size_ratio of the
// smaller grain's d), so that their cells fall under the targets.
inline constexpr double kSweepOverlap = 0.01;
// sliver_thickness: overlap as a fraction of the sliver's thickness (contact-check's sliver: 1e-4 of 1e-3).
inline constexpr double kSliverOverlapRatio = 0.1;
// Lateral offset of B on A (cubes of edge 1): uniform in [-kLateral, kLateral) in x and y.
inline constexpr double kCubeLateral = 0.4;
inline constexpr double kSliverLateral = 0.2;
// Random pairs whose offset search finds no bracket (a flat grain that cannot overlap that deeply) are drawn
// again, at most this many times in all.
inline constexpr int kPairAttempts = 8;
}  // namespace stability_tol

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
  // Length scale of the gap error floor and of the overlap floor: the circumscribed diameter of A (in the
  // stability map's size_ratio sweep that of the smaller grain B, whose overlap sets the scale there).
  double d = 1.0;
  // Placed shallower than its case's target: the grains cannot overlap that deeply (kReachableDepthFraction).
  bool depth_reduced = false;
};

struct ContactCaseSet {
  std::string name;
  // Gap error: true = |gap - gap_oracle| / d (touching, where gap_oracle is 0); false = relative (see tolerances).
  bool absolute_gap_error = false;
  std::vector<ContactPairCase> pairs;
  // Pairs placed shallower than the case's target (ContactPairCase::depth_reduced).
  int reduced_depth_pairs = 0;
};

struct ContactCaseOptions {
  int pairs = 50;
  std::uint64_t seed = 1;
  int vertices = 30;
  Vec3 half_axes{1.0, 0.9, 0.85};
};

// The case names in output order.
std::vector<std::string> contact_case_names();

// Builds every case with opt.pairs pairs each (same seed -> same pairs, bit for bit). Random pairs of the shallow,
// deep and size_ratio cases that cannot overlap as deeply as asked are placed shallower and counted
// (kReachableDepthFraction), so every grain shape can be checked. On failure `message` says which case and pair.
CaseStatus make_contact_cases(const ContactCaseOptions& opt, std::vector<ContactCaseSet>& out, std::string& message);

// FNV-1a (solver/common/fnv1a.h) of every pair's vertices, poses and oracle gap and normal bits (determinism
// checks).
std::uint64_t pair_geometry_hash(const std::vector<ContactCaseSet>& cases);

// ---------------------------------------------------------------- stability sweeps
// One sweep of the stability map: one case set (cell) per value, each with opt.pairs pairs.
struct StabilitySweep {
  std::string name;                 // overlap_depth, face_angle, sliver_thickness, size_ratio, origin_distance
  std::string unit;                 // what `values` measure
  std::string setup;                // one line: how the pairs are made
  std::vector<double> values;
  std::vector<double> overlap;      // nominal overlap of each cell, fraction of the cell's d
  std::vector<bool> target;         // the accuracy target covers the cell (overlap >= 1% of d)
  std::vector<ContactCaseSet> cells;
};

// The sweep names in output order.
std::vector<std::string> stability_sweep_names();

// Builds every sweep (same seed -> same pairs, bit for bit):
//   overlap_depth     random grains (opt.vertices), overlap 1e-8 .. 0.3 of d (a pair that cannot overlap that
//                     deeply is redrawn, stability_tol::kPairAttempts);
//   face_angle        two unit cubes, B's bottom face tilted 1e-2 .. 1e-9 rad against A's top face about a
//                     random in-face axis, random lateral offset, overlap 1% of d, the pair randomly rotated;
//   sliver_thickness  a 0.5 x 0.5 x t box face-down on a unit cube, t = 1e-1 .. 1e-6 of the cube's d, overlap
//                     10% of t, random lateral offset, the pair randomly rotated;
//   size_ratio        random grains, B smaller by 1 .. 1e4 (half-decades), overlap 1% of B's d (d := B's d);
//   origin_distance   the overlap-1% random pairs translated 1 .. 1e6 d from the origin (random direction).
CaseStatus make_stability_sweeps(const ContactCaseOptions& opt, std::vector<StabilitySweep>& out,
                                 std::string& message);

// The warm variant of a case set (contact-stability --warm): every pair gets a previous step, B one step of motion
// earlier (rotated back by kWarmRotationDeg about a random axis and moved by kWarmTranslation d in a random
// direction, from the stream `seed`), so that a method with a cache is queried warm there (run_method). The pair
// itself, its oracle and its target are unchanged.
void add_previous_steps(std::vector<StabilitySweep>& sweeps, std::uint64_t seed);

// ---------------------------------------------------------------- evaluation against the oracle (shared)
// Percentile by nearest rank: the value at rank ceil(q n) of the n sorted values; nullopt when n = 0.
std::optional<double> percentile(std::vector<double> v, double q);

// One method's answer for one pair, compared with the pair's oracle.
struct PairComparison {
  bool status_ok = false;              // r.status == kOk
  std::optional<double> normal_err;    // angle to the oracle's normal (rad), when the method gives a normal
  std::optional<double> gap_err;       // relative gap error (absolute / d for touching), when gap is finite
  bool missed_overlap = false;         // the oracle overlaps (gap_o < -kOverlapFloor d), the method says apart
  int points = 0;
  // contact-check's failure (first matching): the status name, "missed_overlap", "normal_off" (> kNormalOff),
  // "gap_off" (> kGapOff); empty when none.
  std::string failure;
};
PairComparison compare_with_oracle(const ContactPairCase& p, bool absolute_gap_error, const ContactResult& r);

// A method run over a case set: per pair its result and its median query time (ns) over `repeats` passes of
// the whole set (std::chrono::steady_clock around query() alone; prepare() and make_cache() untimed). Queries
// are cold (cache = null) except for pairs with has_previous, where each pass makes a fresh cache, queries
// the previous poses untimed, then times the new poses with that cache.
struct MethodRun {
  std::vector<ContactResult> results;
  std::vector<double> ns;
};
MethodRun run_method(const ref::ContactMethod& method, const ContactCaseSet& set, int repeats);

// ---------------------------------------------------------------- methods, with the common plane's knobs
// Pseudo-methods: the common plane with one knob changed (CommonPlaneOptions), for the speed-accuracy chart:
//   common_plane[tol=X]     tolerance = gjk_tolerance = X (EPA depth bracket X s, GJK relative duality gap X);
//                           the list has X = 1e-1, 1e-2, 1e-3, 1e-4, 1e-6, 1e-8 (the default is 1e-13 / 1e-14),
//                           make_method accepts any X > 0;
//   common_plane[cold]      warm_start = false (a cache is passed, but not used);
//   common_plane[no_manifold]  manifold = false (normal and gap only).
std::vector<std::string> common_plane_knob_names();
// A reference method (ref::make_contact_method) or a knob pseudo-method by name; null for an unknown name.
std::unique_ptr<ref::ContactMethod> make_method(const std::string& name);

}  // namespace crush::ref
