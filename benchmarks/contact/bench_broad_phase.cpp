// Broad phase throughput (grains per second) on a dense packing-like scene with a 1:100 size mix.
//
// Scene: N grains in a cylinder of height = diameter, packing fraction 0.5 counted with spheres of
// the grains' diameters. Half are whole grains (diameter 0.8..1.2), half fragments (0.01..1, skewed
// to the small end: 0.01 + 0.99 u^3). Centres are uniform in the cylinder (not a relaxed packing, so
// grains overlap; ~2.8 pairs per grain are found, as many as a loose packing has contacts). Each box is the grain's
// bounding cube inflated by a contact margin of 0.005.
//
// Cold: the stateless call. Warm: SweepAndPrune, each iteration fed the scene moved by a small
// motion (every box shifted by up to 0.01 per axis, alternating between two precomputed copies).
// The tracked BM_BroadPhaseCold and BM_BroadPhaseWarm report `ratio`, their CPU time over the uniform grid
// baseline's (UniformGridBaseline, below) on the same boxes in the same iterations (bench_baseline.h).
//
//   build-*/bench_contact --benchmark_filter=BM_BroadPhase
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <tuple>
#include <vector>

#include "benchmarks/contact/bench_baseline.h"
#include "solver/common/rng.h"
#include "solver/contact/broad_phase.h"

namespace crush {
namespace {

constexpr double kPackingFraction = 0.5;
constexpr double kContactMargin = 0.005;
constexpr double kPi = 3.14159265358979323846;
// Per-axis shift between the two warm copies, in grain diameters: a fast step and a typical one.
constexpr double kWarmMotion = 0.01;
constexpr double kWarmSmallMotion = 0.001;

std::vector<Aabb> packing_scene(int n, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<double> diameters(static_cast<std::size_t>(n));
  double solid = 0.0;
  for (double& d : diameters) {
    if (rng.uniform() < 0.5) {
      d = rng.uniform(0.8, 1.2);
    } else {
      const double u = rng.uniform();
      d = 0.01 + 0.99 * u * u * u;
    }
    solid += kPi / 6.0 * d * d * d;
  }
  // Cylinder of height 2R: volume 2 pi R^3 = solid / packing fraction.
  const double radius = std::cbrt(solid / kPackingFraction / (2.0 * kPi));
  std::vector<Aabb> boxes;
  boxes.reserve(diameters.size());
  for (double d : diameters) {
    double x, y;
    do {
      x = rng.uniform(-radius, radius);
      y = rng.uniform(-radius, radius);
    } while (x * x + y * y > radius * radius);
    const Vec3 c(x, y, rng.uniform(0.0, 2.0 * radius));
    const Vec3 half = Vec3::Constant(0.5 * d + kContactMargin);
    boxes.push_back(Aabb{c - half, c + half});
  }
  return boxes;
}

std::vector<Aabb> moved(const std::vector<Aabb>& boxes, std::uint64_t seed, double motion) {
  Rng rng(seed);
  std::vector<Aabb> out = boxes;
  for (Aabb& b : out) {
    const Vec3 m = motion * Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    b.lo += m;
    b.hi += m;
  }
  return out;
}

void set_counters(benchmark::State& state, std::size_t pairs, const BroadPhaseStats& stats) {
  const double n = static_cast<double>(state.range(0));
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.counters["pairs"] = static_cast<double>(pairs);
  state.counters["pairs_per_grain"] = static_cast<double>(pairs) / n;
  state.counters["candidates_per_grain"] = static_cast<double>(stats.candidate_tests) / n;
  state.counters["columns"] = stats.columns;
  state.counters["entries_per_grain"] = static_cast<double>(stats.column_entries) / n;
  state.counters["s_per_grain"] =
      benchmark::Counter(n, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// Baseline for the choice of method: a uniform 3-D grid with cells as large as the largest box.
// Each box is filed under the cell of its low corner; a box's partners then have their low corner
// in the 3 x 3 x 3 block of cells around it, so every box scans that block (each pair is seen from
// both sides and kept from the lower index, whose list is sorted; no global pair sort is needed).
// With a 1:100 size mix the cells must fit the whole grains, so a fragment scans ~27 cells' worth.
class UniformGridBaseline {
 public:
  void find(const std::vector<Aabb>& boxes, std::vector<OverlapPair>& out) {
    out.clear();
    const std::size_t n = boxes.size();
    if (n < 2) return;
    Vec3 lo = boxes[0].lo, hi = boxes[0].hi;
    double cell = 0.0;
    for (const Aabb& b : boxes) {
      lo = lo.cwiseMin(b.lo);
      hi = hi.cwiseMax(b.hi);
      cell = std::max(cell, (b.hi - b.lo).maxCoeff());
    }
    for (int k = 0; k < 3; ++k) dims_[k] = std::max(1, static_cast<int>((hi[k] - lo[k]) / cell) + 1);
    lo_ = lo;
    inv_cell_ = 1.0 / cell;
    const std::size_t cells = static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2];
    start_.assign(cells + 1, 0);
    cell_of_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      cell_of_[i] = linear(cell_coords(boxes[i].lo));
      ++start_[cell_of_[i] + 1];
    }
    for (std::size_t c = 0; c < cells; ++c) start_[c + 1] += start_[c];
    members_.resize(n);
    std::vector<std::size_t> fill(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i) members_[fill[cell_of_[i]]++] = static_cast<int>(i);
    std::vector<int> partners;
    for (std::size_t i = 0; i < n; ++i) {
      const Aabb& a = boxes[i];
      const Eigen::Array3i c0 = cell_coords(a.lo - Vec3::Constant(cell)).cwiseMax(0);
      const Eigen::Array3i c1 = cell_coords(a.hi);
      partners.clear();
      for (int x = c0[0]; x <= c1[0]; ++x)
        for (int y = c0[1]; y <= c1[1]; ++y)
          for (int z = c0[2]; z <= c1[2]; ++z) {
            const std::size_t c = linear(Eigen::Array3i(x, y, z));
            for (std::size_t m = start_[c]; m < start_[c + 1]; ++m) {
              const int j = members_[m];
              if (static_cast<std::size_t>(j) > i && boxes_overlap(a, boxes[static_cast<std::size_t>(j)])) {
                partners.push_back(j);
              }
            }
          }
      std::sort(partners.begin(), partners.end());
      for (int j : partners) out.emplace_back(static_cast<int>(i), j);
    }
  }

 private:
  Eigen::Array3i cell_coords(const Vec3& p) const {
    Eigen::Array3i c;
    for (int k = 0; k < 3; ++k) {
      const double t = (p[k] - lo_[k]) * inv_cell_;
      c[k] = t < 0.0 ? -1 : std::min(dims_[k] - 1, static_cast<int>(t));
    }
    return c;
  }
  std::size_t linear(const Eigen::Array3i& c) const {
    return (static_cast<std::size_t>(c[0]) * static_cast<std::size_t>(dims_[1]) + static_cast<std::size_t>(c[1])) *
               static_cast<std::size_t>(dims_[2]) +
           static_cast<std::size_t>(c[2]);
  }
  int dims_[3] = {1, 1, 1};
  Vec3 lo_ = Vec3::Zero();
  double inv_cell_ = 1.0;
  std::vector<std::size_t> start_, cell_of_;
  std::vector<int> members_;
};

// with_baseline: the tracked benchmarks also time the uniform grid (UniformGridBaseline) on the same boxes in
// every iteration, with the benchmark's timer paused, and report ratio = their CPU time over the grid's
// (bench_baseline.h). Single-threaded only (the clock is this thread's).
void run_cold(benchmark::State& state, const BroadPhaseOptions& options, bool with_baseline = false) {
  const std::vector<Aabb> boxes = packing_scene(static_cast<int>(state.range(0)), 7);
  std::vector<OverlapPair> pairs, grid_pairs;
  BroadPhaseStats stats;
  UniformGridBaseline grid;
  bench::BaselineRatio ratio;
  for (auto _ : state) {
    ratio.start_measured();
    const BroadPhaseStatus st = find_overlapping_pairs(boxes, pairs, options, &stats);
    ratio.stop_measured();
    if (st != BroadPhaseStatus::kOk) {
      state.SkipWithError("broad phase failed");
      break;
    }
    benchmark::DoNotOptimize(pairs.data());
    if (with_baseline) {
      state.PauseTiming();
      ratio.start_baseline();
      grid.find(boxes, grid_pairs);
      ratio.stop_baseline();
      benchmark::DoNotOptimize(grid_pairs.data());
      state.ResumeTiming();
    }
  }
  set_counters(state, pairs.size(), stats);
  if (with_baseline) ratio.set_counters(state, static_cast<double>(state.iterations() * state.range(0)));
}

void BM_BroadPhaseCold(benchmark::State& state) { run_cold(state, {}, true); }
BENCHMARK(BM_BroadPhaseCold)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMicrosecond);

// Same scene with the grains numbered in a spatial order (by cell of a 2-unit grid, x-major, then z)
// instead of at random: the gathers and the final pair sort then touch memory almost sequentially.
// Shows what renumbering the grains spatially (as solvers do for cache locality) would give.
void BM_BroadPhaseColdSpatialIndexOrder(benchmark::State& state) {
  std::vector<Aabb> boxes = packing_scene(static_cast<int>(state.range(0)), 7);
  const auto cell = [](const Aabb& b) {
    return std::make_tuple(std::floor(b.lo.x() / 2.0), std::floor(b.lo.y() / 2.0), b.lo.z());
  };
  std::sort(boxes.begin(), boxes.end(), [&](const Aabb& a, const Aabb& b) { return cell(a) < cell(b); });
  std::vector<OverlapPair> pairs;
  BroadPhaseStats stats;
  for (auto _ : state) {
    find_overlapping_pairs(boxes, pairs, {}, &stats);
    benchmark::DoNotOptimize(pairs.data());
  }
  set_counters(state, pairs.size(), stats);
}
BENCHMARK(BM_BroadPhaseColdSpatialIndexOrder)->Arg(100000)->Unit(benchmark::kMicrosecond);

void BM_BroadPhaseColdTwoThreads(benchmark::State& state) {
  BroadPhaseOptions options;
  options.threads = 2;
  run_cold(state, options);
}
BENCHMARK(BM_BroadPhaseColdTwoThreads)->Arg(10000)->Arg(100000)->UseRealTime()->Unit(benchmark::kMicrosecond);

// The plain one-axis sweep, for comparison: not tight in 3-D (~N^(2/3) candidates per grain).
void BM_BroadPhaseColdPlainSap(benchmark::State& state) {
  BroadPhaseOptions options;
  options.use_columns = false;
  run_cold(state, options);
}
BENCHMARK(BM_BroadPhaseColdPlainSap)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMicrosecond);

// with_baseline: as in run_cold, the uniform grid on the same (moved) boxes.
void run_warm(benchmark::State& state, const BroadPhaseOptions& options, double motion = kWarmMotion,
              bool with_baseline = false) {
  const int n = static_cast<int>(state.range(0));
  const std::vector<Aabb> a = packing_scene(n, 7);
  const std::vector<Aabb> b = moved(a, 8, motion);
  SweepAndPrune sap(options);
  std::vector<OverlapPair> pairs, grid_pairs;
  sap.update(a, pairs);  // the cold start is not timed
  bool flip = true;
  std::int64_t shifts = 0, full_sorts = 0;
  UniformGridBaseline grid;
  bench::BaselineRatio ratio;
  for (auto _ : state) {
    ratio.start_measured();
    const BroadPhaseStatus st = sap.update(flip ? b : a, pairs);
    ratio.stop_measured();
    if (st != BroadPhaseStatus::kOk) {
      state.SkipWithError("broad phase failed");
      break;
    }
    benchmark::DoNotOptimize(pairs.data());
    if (with_baseline) {
      state.PauseTiming();
      ratio.start_baseline();
      grid.find(flip ? b : a, grid_pairs);
      ratio.stop_baseline();
      benchmark::DoNotOptimize(grid_pairs.data());
      state.ResumeTiming();
    }
    flip = !flip;
    shifts += sap.last_stats().insertion_shifts;
    full_sorts += sap.last_stats().full_sort ? 1 : 0;
  }
  set_counters(state, pairs.size(), sap.last_stats());
  state.counters["shifts_per_grain"] =
      static_cast<double>(shifts) / static_cast<double>(std::max<std::int64_t>(state.iterations(), 1)) / n;
  state.counters["full_sorts"] = static_cast<double>(full_sorts);
  if (with_baseline) ratio.set_counters(state, static_cast<double>(state.iterations()) * n);
}

void BM_BroadPhaseWarm(benchmark::State& state) { run_warm(state, {}, kWarmMotion, true); }
BENCHMARK(BM_BroadPhaseWarm)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMicrosecond);

void BM_BroadPhaseWarmSmallMotion(benchmark::State& state) { run_warm(state, {}, kWarmSmallMotion); }
BENCHMARK(BM_BroadPhaseWarmSmallMotion)->Arg(10000)->Arg(100000)->Unit(benchmark::kMicrosecond);

void BM_BroadPhaseWarmTwoThreads(benchmark::State& state) {
  BroadPhaseOptions options;
  options.threads = 2;
  run_warm(state, options);
}
BENCHMARK(BM_BroadPhaseWarmTwoThreads)->Arg(10000)->Arg(100000)->UseRealTime()->Unit(benchmark::kMicrosecond);

// Column width sweep at N = 10^5 (argument: width / mean extent x 10), used to choose the default.
void BM_BroadPhaseColumnWidth(benchmark::State& state) {
  const std::vector<Aabb> boxes = packing_scene(100000, 7);
  BroadPhaseOptions options;
  options.column_width_per_mean_extent = 0.1 * static_cast<double>(state.range(0));
  std::vector<OverlapPair> pairs;
  BroadPhaseStats stats;
  for (auto _ : state) {
    find_overlapping_pairs(boxes, pairs, options, &stats);
    benchmark::DoNotOptimize(pairs.data());
  }
  state.SetItemsProcessed(state.iterations() * 100000);
  state.counters["pairs"] = static_cast<double>(pairs.size());
  state.counters["candidates_per_grain"] = static_cast<double>(stats.candidate_tests) / 1e5;
  state.counters["entries_per_grain"] = static_cast<double>(stats.column_entries) / 1e5;
}
BENCHMARK(BM_BroadPhaseColumnWidth)->DenseRange(5, 40, 5)->Unit(benchmark::kMicrosecond);

void BM_BroadPhaseUniformGridBaseline(benchmark::State& state) {
  const std::vector<Aabb> boxes = packing_scene(static_cast<int>(state.range(0)), 7);
  UniformGridBaseline grid;
  std::vector<OverlapPair> pairs, expected;
  find_overlapping_pairs(boxes, expected);
  grid.find(boxes, pairs);
  if (pairs != expected) {
    state.SkipWithError("uniform grid baseline disagrees with find_overlapping_pairs");
    return;
  }
  for (auto _ : state) {
    grid.find(boxes, pairs);
    benchmark::DoNotOptimize(pairs.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.counters["pairs"] = static_cast<double>(pairs.size());
}
BENCHMARK(BM_BroadPhaseUniformGridBaseline)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMicrosecond);

void BM_BroadPhaseBruteForce(benchmark::State& state) {
  const std::vector<Aabb> boxes = packing_scene(static_cast<int>(state.range(0)), 7);
  std::vector<OverlapPair> pairs;
  for (auto _ : state) {
    find_overlapping_pairs_brute_force(boxes, pairs);
    benchmark::DoNotOptimize(pairs.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.counters["pairs"] = static_cast<double>(pairs.size());
}
BENCHMARK(BM_BroadPhaseBruteForce)->Arg(1000)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace crush
