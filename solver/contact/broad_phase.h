// Broad phase of contact detection: which pairs of axis-aligned boxes overlap.
//
// Runs every time step of the NSCD loop on up to ~10^5 grains whose sizes differ by up to 100x
// (fragments next to whole grains). The caller builds one box per body, already inflated by its
// contact margin; the output is every pair (i, j), i < j, whose boxes overlap or touch (lo == hi on
// an axis counts as overlap), sorted lexicographically. The pair set is exact (same as brute force:
// only comparisons of the given doubles, no arithmetic on them decides a pair), so it does not
// depend on the method, the sweep axis, the column layout or the thread count.
//
// Method: sweep and prune (SAP) on one axis inside the columns of a 2-D grid over the two other
// axes. A plain one-axis sweep is not tight in a dense 3-D packing: a box of length d meets every box
// of the slab d thick across the whole cross-section, ~N^(2/3) candidates each, which at N = 10^5 is
// thousands per box. Columns of width ~ a few mean box sizes cut that slab to the box's
// neighbourhood. A box spanning several columns (a whole grain among fragments) is listed in each of
// them; a pair listed together in several columns is reported only in the column holding the low
// corner of the two boxes' overlap, so each pair is found once without a hash set.
//
// The sort along the sweep axis is a radix sort (O(N)); SweepAndPrune instead keeps the previous
// step's order and repairs it by insertion sort (temporal coherence). Measured on the benchmark scene
// (benchmarks/contact/bench_broad_phase.cpp) the sort is only ~10% of a call (the column sweep and
// the final pair sort dominate), so the coherent path is about as fast as a cold call, not faster;
// it is kept because it is what the stepping loop calls and costs nothing in exactness.
//
// Scratch memory (~300 bytes per box and ~12 per pair at N = 10^5) is kept per calling thread
// between calls (thread_local), so repeated calls do not fault fresh pages in.
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "solver/common/types.h"

namespace crush {

// An axis-aligned box; lo <= hi on every axis (lo == hi is a valid, degenerate box).
struct Aabb {
  Vec3 lo = Vec3::Zero();
  Vec3 hi = Vec3::Zero();
};

// (i, j) with i < j: indices into the box array.
using OverlapPair = std::pair<int, int>;

enum class BroadPhaseStatus : std::uint8_t {
  kOk = 0,
  kNonFiniteBox,   // NaN or infinity in a box corner
  kInvertedBox,    // lo > hi on some axis
  kTooManyBoxes,   // more boxes than an int index can name
  kTooManyPairs,   // more overlapping pairs than BroadPhaseOptions::max_pairs (e.g. thousands of coincident boxes)
};
const char* to_string(BroadPhaseStatus s);

// Tuning constants of the broad phase. None of them changes the pair set, only the speed.
namespace broad_phase {

// Column width across the sweep, as a multiple of the mean box size across the sweep (mean over boxes
// of the larger extent on the two column axes). Unit: ratio. Measured on the 1:100 mix benchmark
// scene (benchmarks/contact/bench_broad_phase.cpp, BM_BroadPhaseColumnWidth).
inline constexpr double kColumnWidthPerMeanExtent = 2.0;

// Fewest boxes per column on average: caps the column count at N / this, so that small or very
// spread-out scenes (one far-away box) do not allocate mostly empty columns. Unit: boxes.
inline constexpr int kMinBoxesPerColumn = 4;

// The column grid covers the bulk of the scene: the kGridBoundsQuantile and 1 - kGridBoundsQuantile
// quantiles of the box centres, taken from a deterministic sample of about kGridBoundsSample boxes
// (every (N / sample)-th), widened by one mean box size. Boxes outside sit in the edge columns.
// Units: boxes; fraction of boxes.
inline constexpr std::size_t kGridBoundsSample = 1024;
inline constexpr double kGridBoundsQuantile = 0.005;

// Temporal coherence gives up when the insertion sort would move elements more than this many
// places per box in total (a big re-indexing or a jump of many boxes); a full sort is then cheaper.
// Unit: element moves per box.
inline constexpr double kInsertionShiftBudgetPerBox = 64.0;

// SweepAndPrune changes its sweep axis only when another axis' spread of box centres (variance)
// exceeds the current one's by this factor, so that a near tie does not re-sort from scratch every
// step. Unit: ratio of variances.
inline constexpr double kAxisSwitchVarianceRatio = 1.5;

}  // namespace broad_phase

struct BroadPhaseOptions {
  // false: plain sweep and prune on one axis (a single column), kept for comparison.
  bool use_columns = true;
  double column_width_per_mean_extent = broad_phase::kColumnWidthPerMeanExtent;
  // OpenMP threads for the column sweeps; 1 = serial, 0 = OpenMP's default. Output is identical.
  int threads = 1;
  // Guard against a degenerate scene whose pair list would exhaust memory: more pairs than this is
  // reported as kTooManyPairs (out empty). Default 2^28 pairs = 2 GiB of output.
  std::size_t max_pairs = std::size_t{1} << 28;
};

// What one call did (for tests of the coherent path and for benchmark counters).
struct BroadPhaseStats {
  int axis = 0;                          // sweep axis (0 = x, 1 = y, 2 = z)
  int columns = 1;                       // columns of the grid across the sweep
  std::int64_t column_entries = 0;       // boxes listed in columns (>= N: big boxes span several)
  std::int64_t candidate_tests = 0;      // pairs overlapping on the sweep axis, tested on the others
  bool full_sort = true;                 // SweepAndPrune: sorted from scratch (first call, axis switch, budget)
  std::int64_t insertion_shifts = 0;     // SweepAndPrune: element moves of the insertion sort
};

// Inclusive overlap: boxes that touch on a face, edge or corner overlap.
inline bool boxes_overlap(const Aabb& a, const Aabb& b) {
  return a.lo.x() <= b.hi.x() && b.lo.x() <= a.hi.x() && a.lo.y() <= b.hi.y() && b.lo.y() <= a.hi.y() &&
         a.lo.z() <= b.hi.z() && b.lo.z() <= a.hi.z();
}

// kOk, or the first failure in box order; *first_bad_box (if given) gets its index, -1 when kOk.
BroadPhaseStatus validate_boxes(const std::vector<Aabb>& boxes, int* first_bad_box = nullptr);

// The axis with the largest variance of box centres (ties: the lower axis). 0 for fewer than 2 boxes.
// variances (if given) receives the three variances.
int choose_sweep_axis(const std::vector<Aabb>& boxes, Vec3* variances = nullptr);

// Stateless: all overlapping pairs, i < j, sorted. On a failure status, out is empty.
BroadPhaseStatus find_overlapping_pairs(const std::vector<Aabb>& boxes, std::vector<OverlapPair>& out,
                                        const BroadPhaseOptions& options = {}, BroadPhaseStats* stats = nullptr);

// O(N^2) reference: every pair tested with boxes_overlap. Same contract as find_overlapping_pairs.
BroadPhaseStatus find_overlapping_pairs_brute_force(const std::vector<Aabb>& boxes, std::vector<OverlapPair>& out);

// Stateful broad phase for a time-stepping loop. Each step the caller passes the whole box array of
// that step; the class re-sorts incrementally from the previous step's order. Between steps bodies
// may be added and removed in any way that keeps the array dense: a split grain overwrites the
// parent's box at its index and appends the new piece at the end; a removed grain is dropped by
// shrinking the array (e.g. swap with the last and pop). Indices beyond the new size leave the order,
// indices beyond the old size are merged in, moved indices are handled by the insertion sort (or a
// full sort if too much changed). The output is always exactly find_overlapping_pairs' output.
class SweepAndPrune {
 public:
  explicit SweepAndPrune(const BroadPhaseOptions& options = {}) : options_(options) {}

  BroadPhaseStatus update(const std::vector<Aabb>& boxes, std::vector<OverlapPair>& out);

  // Forget the kept order (next update sorts from scratch).
  void reset();

  const BroadPhaseStats& last_stats() const { return stats_; }
  int axis() const { return axis_; }

 private:
  BroadPhaseOptions options_;
  BroadPhaseStats stats_;
  int axis_ = -1;                 // -1: no kept order
  std::vector<int> order_;        // box indices sorted by (lo[axis_], index) at the last step
};

}  // namespace crush
