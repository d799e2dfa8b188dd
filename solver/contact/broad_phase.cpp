#include "solver/contact/broad_phase.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace crush {

const char* to_string(BroadPhaseStatus s) {
  switch (s) {
    case BroadPhaseStatus::kOk: return "ok";
    case BroadPhaseStatus::kNonFiniteBox: return "non_finite_box";
    case BroadPhaseStatus::kInvertedBox: return "inverted_box";
    case BroadPhaseStatus::kTooManyBoxes: return "too_many_boxes";
    case BroadPhaseStatus::kTooManyPairs: return "too_many_pairs";
  }
  return "unknown";
}

BroadPhaseStatus validate_boxes(const std::vector<Aabb>& boxes, int* first_bad_box) {
  if (first_bad_box) *first_bad_box = -1;
  if (boxes.size() > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    return BroadPhaseStatus::kTooManyBoxes;
  }
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    const Aabb& b = boxes[i];
    BroadPhaseStatus s = BroadPhaseStatus::kOk;
    for (int k = 0; k < 3; ++k) {
      if (!std::isfinite(b.lo[k]) || !std::isfinite(b.hi[k])) {
        s = BroadPhaseStatus::kNonFiniteBox;
        break;
      }
      if (b.lo[k] > b.hi[k]) s = BroadPhaseStatus::kInvertedBox;  // keep looking for a NaN in this box
    }
    if (s != BroadPhaseStatus::kOk) {
      if (first_bad_box) *first_bad_box = static_cast<int>(i);
      return s;
    }
  }
  return BroadPhaseStatus::kOk;
}

int choose_sweep_axis(const std::vector<Aabb>& boxes, Vec3* variances) {
  Vec3 var = Vec3::Zero();
  if (boxes.size() >= 2) {
    // Shifted sums (shift = first centre) keep the one-pass variance accurate far from the origin;
    // a fixed sequential order keeps it bit-identical run to run.
    const Vec3 shift = 0.5 * (boxes[0].lo + boxes[0].hi);
    Vec3 sum = Vec3::Zero();
    Vec3 sum_sq = Vec3::Zero();
    for (const Aabb& b : boxes) {
      const Vec3 d = 0.5 * (b.lo + b.hi) - shift;
      sum += d;
      sum_sq += d.cwiseProduct(d);
    }
    const double n = static_cast<double>(boxes.size());
    const Vec3 mean = sum / n;
    var = (sum_sq / n - mean.cwiseProduct(mean)).cwiseMax(0.0);
  }
  if (variances) *variances = var;
  int axis = 0;
  if (var[1] > var[axis]) axis = 1;
  if (var[2] > var[axis]) axis = 2;
  return axis;
}

BroadPhaseStatus find_overlapping_pairs_brute_force(const std::vector<Aabb>& boxes, std::vector<OverlapPair>& out) {
  out.clear();
  const BroadPhaseStatus status = validate_boxes(boxes);
  if (status != BroadPhaseStatus::kOk) return status;
  const int n = static_cast<int>(boxes.size());
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      if (boxes_overlap(boxes[static_cast<std::size_t>(i)], boxes[static_cast<std::size_t>(j)])) out.emplace_back(i, j);
    }
  }
  return status;
}

namespace {

// One box as listed in one column, with the sweep axis first. 64 bytes: one cache line.
struct Entry {
  double lo_s, hi_s;  // sweep axis
  double lo_b, hi_b;  // first column axis
  double lo_c, hi_c;  // second column axis
  int id;
  int col_b0;         // the box's first column on axis b (of its low corner)
  int col_c0;
  int unused;
};
static_assert(sizeof(Entry) == 64, "Entry is meant to fill one cache line");


// The grid of columns over the two axes across the sweep. col() must be monotone (non-decreasing) in
// its argument: then the column of max(lo_a, lo_b) is max(col(lo_a), col(lo_b)) and lies inside both
// boxes' column ranges whenever they overlap, which is what makes the "report in the column of the
// overlap's low corner" rule find every pair exactly once. (y - origin) * inv_width is monotone under
// IEEE rounding (both operations are), and so are clamping to [0, count - 1] and truncation. Boxes
// outside the grid's range (outliers) fall into the edge columns, which keeps this property.
struct ColumnGrid {
  int axis_b = 1, axis_c = 2;
  int nb = 1, nc = 1;
  double origin_b = 0.0, origin_c = 0.0;
  double inv_width_b = 0.0, inv_width_c = 0.0;

  static int col(double y, double origin, double inv_width, int count) {
    const double t = (y - origin) * inv_width;
    if (!(t > 0.0)) return 0;
    return t >= static_cast<double>(count - 1) ? count - 1 : static_cast<int>(t);
  }
  int col_b(double y) const { return col(y, origin_b, inv_width_b, nb); }
  int col_c(double y) const { return col(y, origin_c, inv_width_c, nc); }
};

ColumnGrid make_grid(const std::vector<Aabb>& boxes, int axis, const BroadPhaseOptions& options) {
  ColumnGrid g;
  g.axis_b = (axis + 1) % 3;
  g.axis_c = (axis + 2) % 3;
  const std::size_t n = boxes.size();
  const std::size_t max_columns = n / static_cast<std::size_t>(broad_phase::kMinBoxesPerColumn);
  if (!options.use_columns || max_columns < 2) return g;

  double lo_b = std::numeric_limits<double>::infinity(), hi_b = -lo_b, lo_c = lo_b, hi_c = -lo_b;
  double sum_extent = 0.0;
  for (const Aabb& box : boxes) {
    lo_b = std::min(lo_b, box.lo[g.axis_b]);
    hi_b = std::max(hi_b, box.hi[g.axis_b]);
    lo_c = std::min(lo_c, box.lo[g.axis_c]);
    hi_c = std::max(hi_c, box.hi[g.axis_c]);
    sum_extent += std::max(box.hi[g.axis_b] - box.lo[g.axis_b], box.hi[g.axis_c] - box.lo[g.axis_c]);
  }
  const double mean_extent = sum_extent / static_cast<double>(n);
  // The grid spans the bulk of the scene, not its bounding box: a few far outliers (a fragment flying
  // off) would otherwise stretch the columns until the bulk sits in one of them. Bulk = quantiles of
  // the box centres in a deterministic sample, widened by a mean box size, within the bounding box.
  {
    const std::size_t stride = std::max<std::size_t>(1, n / broad_phase::kGridBoundsSample);
    std::vector<double> cb, cc;
    for (std::size_t i = 0; i < n; i += stride) {
      cb.push_back(0.5 * (boxes[i].lo[g.axis_b] + boxes[i].hi[g.axis_b]));
      cc.push_back(0.5 * (boxes[i].lo[g.axis_c] + boxes[i].hi[g.axis_c]));
    }
    std::sort(cb.begin(), cb.end());
    std::sort(cc.begin(), cc.end());
    const double last = static_cast<double>(cb.size() - 1);
    const auto q_lo = static_cast<std::size_t>(std::floor(broad_phase::kGridBoundsQuantile * last));
    const auto q_hi = static_cast<std::size_t>(std::ceil((1.0 - broad_phase::kGridBoundsQuantile) * last));
    lo_b = std::max(lo_b, cb[q_lo] - mean_extent);
    hi_b = std::min(hi_b, cb[q_hi] + mean_extent);
    lo_c = std::max(lo_c, cc[q_lo] - mean_extent);
    hi_c = std::min(hi_c, cc[q_hi] + mean_extent);
  }
  const double span_b = std::max(0.0, hi_b - lo_b), span_c = std::max(0.0, hi_c - lo_c);
  const double width = options.column_width_per_mean_extent * mean_extent;
  const double cap = static_cast<double>(max_columns);
  // Wanted column counts per axis; all-degenerate boxes (width 0) get as many columns as allowed.
  double want_b = width > 0.0 ? span_b / width : cap;
  double want_c = width > 0.0 ? span_c / width : cap;
  want_b = std::clamp(want_b, 1.0, cap);
  want_c = std::clamp(want_c, 1.0, cap);
  if (want_b * want_c > cap) {
    const double shrink = std::sqrt(want_b * want_c / cap);
    want_b = std::max(1.0, want_b / shrink);
    want_c = std::max(1.0, want_c / shrink);
  }
  g.nb = std::max(1, static_cast<int>(want_b));
  g.nc = std::max(1, std::min(static_cast<int>(want_c), static_cast<int>(max_columns) / g.nb));
  g.origin_b = lo_b;
  g.origin_c = lo_c;
  g.inv_width_b = span_b > 0.0 ? static_cast<double>(g.nb) / span_b : 0.0;
  g.inv_width_c = span_c > 0.0 ? static_cast<double>(g.nc) / span_c : 0.0;
  return g;
}

// Sorting along the sweep axis. A double maps to an unsigned integer with the same order (flip all
// bits of negatives, set the sign bit of the rest; -0.0 is first made +0.0 so that it ties with
// +0.0 as the comparisons do), so a stable LSD radix sort of (key, index) in index order gives the
// (lo, index) order in O(N). Digits are 11 bits (6 passes at most); a pass whose digit is the same
// for all keys (sign and exponent bits of a compact scene) is skipped.
struct KeyId {
  std::uint64_t key;
  int id;
  int unused;
};

inline std::uint64_t order_bits(double v) {
  v += 0.0;  // -0.0 + 0.0 = +0.0 under round to nearest
  std::uint64_t u;
  std::memcpy(&u, &v, sizeof u);
  return (u >> 63) != 0 ? ~u : (u | (std::uint64_t{1} << 63));
}

constexpr int kRadixBits = 11;
constexpr int kRadixPasses = 6;  // 66 >= 64 bits
constexpr std::size_t kRadixBuckets = std::size_t{1} << kRadixBits;
// Below this many boxes a comparison sort beats clearing the radix histograms. Unit: boxes.
constexpr std::size_t kRadixMinBoxes = 1024;

struct SortKey {
  double key;  // lo on the sweep axis
  int id;
};
inline bool key_less(const SortKey& a, const SortKey& b) { return a.key < b.key || (a.key == b.key && a.id < b.id); }

// Scratch memory reused between calls (no effect on results; saves re-faulting ~10 MB at N = 10^5).
struct PairBuffer {
  std::vector<OverlapPair> data;  // size() is the capacity; [0, used) holds pairs
  std::size_t used = 0;
};

struct Workspace {
  std::vector<KeyId> sort_a, sort_b;
  std::vector<std::uint32_t> histogram;
  std::vector<int> ids;                       // sorted box indices
  std::vector<Entry> sorted;                  // the boxes in sweep order (with their columns)
  std::vector<SortKey> keyed;                 // SweepAndPrune: (lo, index) in the kept order
  std::vector<int> spans;                     // per sorted box: last column on axis b and on axis c
  std::vector<std::size_t> column_start;      // ncols + 1
  std::vector<std::size_t> cursor;
  std::vector<Entry> entries;
  std::vector<PairBuffer> thread_pairs;
  std::vector<std::size_t> first_count;       // counting sort of the pairs by first index
  std::vector<int> seconds;
};

// Box indices sorted by (lo[axis], index) into ids.
void sort_by_lo(const std::vector<Aabb>& boxes, int axis, Workspace& ws, std::vector<int>& ids) {
  const std::size_t n = boxes.size();
  ws.sort_a.resize(n);
  for (std::size_t i = 0; i < n; ++i) ws.sort_a[i] = KeyId{order_bits(boxes[i].lo[axis]), static_cast<int>(i), 0};
  if (n < kRadixMinBoxes) {
    std::sort(ws.sort_a.begin(), ws.sort_a.end(),
              [](const KeyId& a, const KeyId& b) { return a.key < b.key || (a.key == b.key && a.id < b.id); });
  } else {
    ws.histogram.assign(kRadixPasses * kRadixBuckets, 0);
    for (const KeyId& k : ws.sort_a) {
      for (int p = 0; p < kRadixPasses; ++p) {
        const std::size_t digit = (k.key >> (p * kRadixBits)) & (kRadixBuckets - 1);
        ++ws.histogram[static_cast<std::size_t>(p) * kRadixBuckets + digit];
      }
    }
    ws.sort_b.resize(n);
    for (int p = 0; p < kRadixPasses; ++p) {
      std::uint32_t* h = &ws.histogram[static_cast<std::size_t>(p) * kRadixBuckets];
      const std::size_t digit0 = (ws.sort_a[0].key >> (p * kRadixBits)) & (kRadixBuckets - 1);
      if (h[digit0] == n) continue;  // every key has this digit: the pass would not move anything
      std::uint32_t sum = 0;
      for (std::size_t d = 0; d < kRadixBuckets; ++d) {
        const std::uint32_t c = h[d];
        h[d] = sum;
        sum += c;
      }
      for (const KeyId& k : ws.sort_a) ws.sort_b[h[(k.key >> (p * kRadixBits)) & (kRadixBuckets - 1)]++] = k;
      ws.sort_a.swap(ws.sort_b);
    }
  }
  ids.resize(n);
  for (std::size_t k = 0; k < n; ++k) ids[k] = ws.sort_a[k].id;
}

// The boxes ids[0..m) into entries, in that order, sweep axis first. A plain gather without
// branches, so the random reads of a large box array overlap in the memory system; everything after
// it reads the entries sequentially.
void gather(const std::vector<Aabb>& boxes, int axis, const int* ids, std::size_t m, std::vector<Entry>& entries) {
  const int b = (axis + 1) % 3, c = (axis + 2) % 3;
  entries.resize(m);
  for (std::size_t k = 0; k < m; ++k) {
    const Aabb& box = boxes[static_cast<std::size_t>(ids[k])];
    entries[k] = Entry{box.lo[axis], box.hi[axis], box.lo[b], box.hi[b], box.lo[c], box.hi[c], ids[k], 0, 0, 0};
  }
}

// Sweep one column (entries sorted by (lo_s, id)); report a pair only in the column holding the low
// corner of the two boxes' overlap across the sweep. The outcome of a candidate test is close to a
// coin flip, so it is not branched on: the tests are combined with & and every candidate is written,
// the count advancing only on a hit (the sweep phase ran ~2x faster than with branches at N = 10^5).
// Blocks of four candidates without the run-end branch were tried and were slower.
void sweep_column(const Entry* e, std::size_t m, int cb, int cc, std::size_t max_pairs, PairBuffer& buf,
                  std::int64_t& candidates) {
  std::int64_t tested = 0;
  for (std::size_t k = 0; k + 1 < m && buf.used <= max_pairs; ++k) {
    const Entry& a = e[k];
    const double hi = a.hi_s;
    if (e[k + 1].lo_s > hi) continue;
    // At most m - k - 1 pairs come from this a.
    if (buf.used + (m - k) > buf.data.size()) buf.data.resize(std::max(2 * buf.data.size(), buf.used + (m - k) + 1024));
    OverlapPair* out = buf.data.data() + buf.used;
    std::size_t found = 0;
    const bool a_home_b = a.col_b0 == cb;
    const bool a_home_c = a.col_c0 == cc;
    std::size_t l = k + 1;
    for (; l < m && e[l].lo_s <= hi; ++l) {
      const Entry& b = e[l];
      const bool hit = (a.lo_b <= b.hi_b) & (b.lo_b <= a.hi_b) & (a.lo_c <= b.hi_c) & (b.lo_c <= a.hi_c) &
                       (a_home_b | (b.col_b0 == cb)) & (a_home_c | (b.col_c0 == cc));
      out[found] = a.id < b.id ? OverlapPair{a.id, b.id} : OverlapPair{b.id, a.id};
      found += hit ? 1u : 0u;
    }
    tested += static_cast<std::int64_t>(l - k - 1);
    buf.used += found;
  }
  candidates += tested;
}

// The common core: ws.sorted holds the boxes sorted by (lo_s, id).
BroadPhaseStatus sweep_columns(const std::vector<Aabb>& boxes, int axis, const BroadPhaseOptions& options,
                               Workspace& ws, std::vector<OverlapPair>& out, BroadPhaseStats& stats) {
  const std::size_t n = boxes.size();
  const ColumnGrid g = make_grid(boxes, axis, options);
  const std::size_t ncols = static_cast<std::size_t>(g.nb) * static_cast<std::size_t>(g.nc);
  stats.axis = axis;
  stats.columns = static_cast<int>(ncols);

  // Column ranges of every box, and the count of entries per column.
  ws.spans.resize(2 * n);
  ws.column_start.assign(ncols + 1, 0);
  for (std::size_t k = 0; k < n; ++k) {
    Entry& e = ws.sorted[k];
    e.col_b0 = g.col_b(e.lo_b);
    e.col_c0 = g.col_c(e.lo_c);
    const int b1 = ws.spans[2 * k] = g.col_b(e.hi_b);
    const int c1 = ws.spans[2 * k + 1] = g.col_c(e.hi_c);
    for (int cb = e.col_b0; cb <= b1; ++cb) {
      for (int cc = e.col_c0; cc <= c1; ++cc) ++ws.column_start[static_cast<std::size_t>(cb * g.nc + cc) + 1];
    }
  }
  for (std::size_t c = 0; c < ncols; ++c) ws.column_start[c + 1] += ws.column_start[c];
  const std::size_t total = ws.column_start[ncols];
  stats.column_entries = static_cast<std::int64_t>(total);

  // Stable scatter: walking the boxes in sweep order leaves every column sorted.
  ws.entries.resize(total);
  ws.cursor.assign(ws.column_start.begin(), ws.column_start.end() - 1);
  for (std::size_t k = 0; k < n; ++k) {
    const Entry& e = ws.sorted[k];
    const int b1 = ws.spans[2 * k], c1 = ws.spans[2 * k + 1];
    for (int cb = e.col_b0; cb <= b1; ++cb) {
      for (int cc = e.col_c0; cc <= c1; ++cc) ws.entries[ws.cursor[static_cast<std::size_t>(cb * g.nc + cc)]++] = e;
    }
  }

  // Sweep the columns; pairs go to per-thread lists whose union is sorted below, so the thread count
  // and schedule cannot change the output.
  int threads = 1;
#ifdef _OPENMP
  if (options.threads != 1 && ncols > 1) threads = options.threads > 0 ? options.threads : omp_get_max_threads();
#endif
  ws.thread_pairs.resize(static_cast<std::size_t>(std::max(threads, 1)));
  for (PairBuffer& p : ws.thread_pairs) p.used = 0;
  std::int64_t candidates = 0;
  const long long ncols_ll = static_cast<long long>(ncols);
  if (threads > 1) {
#ifdef _OPENMP
#pragma omp parallel num_threads(threads) reduction(+ : candidates)
    {
      PairBuffer& local = ws.thread_pairs[static_cast<std::size_t>(omp_get_thread_num())];
#pragma omp for schedule(dynamic, 16)
      for (long long c = 0; c < ncols_ll; ++c) {
        const std::size_t cu = static_cast<std::size_t>(c);
        sweep_column(ws.entries.data() + ws.column_start[cu], ws.column_start[cu + 1] - ws.column_start[cu],
                     static_cast<int>(c / g.nc), static_cast<int>(c % g.nc), options.max_pairs, local, candidates);
      }
    }
#endif
  } else {
    for (long long c = 0; c < ncols_ll; ++c) {
      const std::size_t cu = static_cast<std::size_t>(c);
      sweep_column(ws.entries.data() + ws.column_start[cu], ws.column_start[cu + 1] - ws.column_start[cu],
                   static_cast<int>(c / g.nc), static_cast<int>(c % g.nc), options.max_pairs, ws.thread_pairs[0],
                   candidates);
    }
  }
  stats.candidate_tests = candidates;

  std::size_t pair_total = 0;
  for (const PairBuffer& p : ws.thread_pairs) pair_total += p.used;
  if (pair_total > options.max_pairs) return BroadPhaseStatus::kTooManyPairs;

  // Counting sort by first index, then each (short) run of second indices sorted: O(N + P), and the
  // lexicographic order the API promises.
  ws.first_count.assign(n + 1, 0);
  for (const PairBuffer& list : ws.thread_pairs) {
    for (std::size_t q = 0; q < list.used; ++q) ++ws.first_count[static_cast<std::size_t>(list.data[q].first) + 1];
  }
  for (std::size_t i = 0; i < n; ++i) ws.first_count[i + 1] += ws.first_count[i];
  ws.seconds.resize(pair_total);
  {
    std::vector<std::size_t>& fill = ws.cursor;  // reuse: the column cursors are no longer needed
    fill.assign(ws.first_count.begin(), ws.first_count.end() - 1);
    for (const PairBuffer& list : ws.thread_pairs) {
      for (std::size_t q = 0; q < list.used; ++q) {
        const OverlapPair& p = list.data[q];
        ws.seconds[fill[static_cast<std::size_t>(p.first)]++] = p.second;
      }
    }
  }
  out.resize(pair_total);
  int* sec = ws.seconds.data();
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t begin = ws.first_count[i];
    const std::size_t end = ws.first_count[i + 1];
    if (end - begin > 16) {
      std::sort(sec + begin, sec + end);
    } else {
      for (std::size_t k = begin + 1; k < end; ++k) {  // insertion sort: runs are a few pairs long
        const int v = sec[k];
        std::size_t j = k;
        for (; j > begin && sec[j - 1] > v; --j) sec[j] = sec[j - 1];
        sec[j] = v;
      }
    }
    for (std::size_t k = begin; k < end; ++k) out[k] = {static_cast<int>(i), sec[k]};
  }
  return BroadPhaseStatus::kOk;
}

Workspace& thread_workspace() {
  thread_local Workspace ws;
  return ws;
}

}  // namespace

BroadPhaseStatus find_overlapping_pairs(const std::vector<Aabb>& boxes, std::vector<OverlapPair>& out,
                                        const BroadPhaseOptions& options, BroadPhaseStats* stats) {
  out.clear();
  BroadPhaseStats local;
  BroadPhaseStatus status = validate_boxes(boxes);
  if (status == BroadPhaseStatus::kOk) {
    Workspace& ws = thread_workspace();
    const int axis = choose_sweep_axis(boxes);
    sort_by_lo(boxes, axis, ws, ws.ids);
    gather(boxes, axis, ws.ids.data(), ws.ids.size(), ws.sorted);
    status = sweep_columns(boxes, axis, options, ws, out, local);
    if (status != BroadPhaseStatus::kOk) out.clear();
  }
  if (stats) *stats = local;
  return status;
}

namespace {

// Insertion sort by (key, id) on 16-byte records (4x cheaper to move than entries); false (still a
// valid permutation, not sorted) once more than budget element moves were needed.
bool insertion_sort(std::vector<SortKey>& e, std::int64_t budget, std::int64_t& shifts) {
  const std::size_t m = e.size();
  for (std::size_t k = 1; k < m; ++k) {
    if (!key_less(e[k], e[k - 1])) continue;
    const SortKey x = e[k];
    std::size_t j = k;
    do {
      e[j] = e[j - 1];
      --j;
      ++shifts;
    } while (j > 0 && key_less(x, e[j - 1]));
    e[j] = x;
    if (shifts > budget) return false;
  }
  return true;
}

}  // namespace

void SweepAndPrune::reset() {
  axis_ = -1;
  order_.clear();
}

BroadPhaseStatus SweepAndPrune::update(const std::vector<Aabb>& boxes, std::vector<OverlapPair>& out) {
  out.clear();
  stats_ = BroadPhaseStats{};
  const BroadPhaseStatus status = validate_boxes(boxes);
  if (status != BroadPhaseStatus::kOk) return status;  // the kept order stays valid for the next call
  const std::size_t n = boxes.size();
  Workspace& ws = thread_workspace();

  Vec3 variance;
  const int best = choose_sweep_axis(boxes, &variance);
  bool full = axis_ < 0;
  if (!full && best != axis_ && variance[best] > broad_phase::kAxisSwitchVarianceRatio * variance[axis_]) full = true;
  if (full) axis_ = best;

  std::int64_t shifts = 0;
  if (!full) {
    // order_ is a permutation of 0..old_n-1. Drop indices that no longer exist, take this step's
    // boxes in the kept order (nearly sorted after a small motion: insertion sort), then merge in
    // the indices appended since the last step.
    const std::size_t old_n = order_.size();
    std::size_t kept = 0;
    for (std::size_t k = 0; k < old_n; ++k) {
      if (static_cast<std::size_t>(order_[k]) < n) order_[kept++] = order_[k];
    }
    std::vector<SortKey>& keyed = ws.keyed;
    keyed.resize(kept);
    for (std::size_t k = 0; k < kept; ++k) {
      keyed[k] = SortKey{boxes[static_cast<std::size_t>(order_[k])].lo[axis_], order_[k]};
    }
    const auto budget = static_cast<std::int64_t>(broad_phase::kInsertionShiftBudgetPerBox * static_cast<double>(n));
    if (!insertion_sort(keyed, budget, shifts)) {
      full = true;
    } else {
      if (kept < n) {
        std::vector<SortKey> added(n - kept);
        for (std::size_t i = kept; i < n; ++i) added[i - kept] = SortKey{boxes[i].lo[axis_], static_cast<int>(i)};
        std::sort(added.begin(), added.end(), key_less);
        std::vector<SortKey> merged(n);
        std::merge(keyed.begin(), keyed.end(), added.begin(), added.end(), merged.begin(), key_less);
        keyed.swap(merged);
      }
      order_.resize(n);
      for (std::size_t k = 0; k < n; ++k) order_[k] = keyed[k].id;
    }
  }
  if (full) sort_by_lo(boxes, axis_, ws, order_);
  gather(boxes, axis_, order_.data(), n, ws.sorted);

  const BroadPhaseStatus swept = sweep_columns(boxes, axis_, options_, ws, out, stats_);
  if (swept != BroadPhaseStatus::kOk) out.clear();  // the order is kept: it is valid for the next call
  stats_.full_sort = full;
  stats_.insertion_shifts = shifts;
  return swept;
}

}  // namespace crush
