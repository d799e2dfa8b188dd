// Common plane narrow phase: pairs per second by regime (separated: gap 5% of d, shallow: overlap 1% of d,
// deep: 20%), vertex count (8, 30, 100), cold / warm, manifold on / off; and libccd's MPR on the same pairs
// in the same run, so that the ratio is measured, not quoted.
//
// Warm: each pair has two poses, B rotated 0.5 degrees and moved 0.1% of d between them; the query
// alternates between them with the cache left by the previous query, so every warm query is one time
// step of motion away from its cache (no cache copy inside the timed loop).
//
// The tracked figure (scripts/bench-compare) is the counter `ratio`: the common plane's CPU time over libccd
// MPR's (ccdMPRPenetration, cold) on the same 128 pairs at the same poses, both measured in every iteration
// (bench_baseline.h): a slower or busier machine slows both alike. The benchmark's own time is the common
// plane's alone (the MPR pass runs with the timer paused); `baseline_ns` is MPR's time per pair.
//
// Run: build/bench_contact --benchmark_filter=CommonPlane --benchmark_min_time=0.2
#include <benchmark/benchmark.h>

#include <ccd/ccd.h>

#include <cmath>
#include <map>
#include <vector>

#include "benchmarks/contact/bench_baseline.h"
#include "solver/common/rng.h"
#include "solver/contact/common_plane.h"
#include "solver/geometry/random_grain.h"

namespace crush {
namespace {

constexpr int kPairs = 128;

// How this program's own code was built, in the JSON's context (Google Benchmark's library_build_type is the
// library's, "debug" for Debian's package): "release" when optimised with NDEBUG. scripts/bench-compare --keep
// keeps only release results of bench_contact.
const bool kBuildContext = [] {
#if defined(NDEBUG) && defined(__OPTIMIZE__)
  benchmark::AddCustomContext("crushbench_build", "release");
#else
  benchmark::AddCustomContext("crushbench_build", "debug");
#endif
  return true;
}();

struct PairSet {
  std::vector<ConvexPolyhedron> a, b;
  std::vector<Pose> pose_b[2];                  // [0] placed, [1] moved one step
  std::vector<std::vector<Vec3>> world_a, world_b[2];   // world vertices for MPR
  std::vector<CommonPlaneCache> cache;
};

double regime_gap(int regime) { return regime == 0 ? 0.05 : (regime == 1 ? -0.01 : -0.2); }

const PairSet& pair_set(int vertices, int regime) {
  static std::map<std::pair<int, int>, PairSet> sets;
  auto it = sets.find({vertices, regime});
  if (it != sets.end()) return it->second;
  PairSet& s = sets[{vertices, regime}];
  Rng rng(static_cast<std::uint64_t>(1000 * vertices + regime));
  CommonPlaneOptions opt;
  opt.manifold = false;
  opt.warm_start = false;
  while (static_cast<int>(s.a.size()) < kPairs) {
    HullResult ha = random_grain(rng, vertices, Vec3(1.0, 0.9, 0.85));
    HullResult hb = random_grain(rng, vertices, Vec3(1.0, 0.9, 0.85));
    if (ha.status != GeometryStatus::kOk || hb.status != GeometryStatus::kOk) continue;
    const double d = 2.0 * std::max(ha.polyhedron.max_distance_from(Vec3::Zero()), hb.polyhedron.max_distance_from(Vec3::Zero()));
    const Vec3 u = rng.unit_vector();
    Pose pb;
    pb.rotation = rng.rotation();
    // Bisect the offset distance until the exact gap equals the target.
    double lo = 0.0, hi = 4.0 * d;
    for (int k = 0; k < 80; ++k) {
      pb.translation = 0.5 * (lo + hi) * u;
      const ContactResult r = common_plane_contact(ha.polyhedron, Pose(), hb.polyhedron, pb, opt);
      (r.gap < regime_gap(regime) * d ? lo : hi) = 0.5 * (lo + hi);
    }
    pb.translation = 0.5 * (lo + hi) * u;
    Pose moved = pb;
    moved.rotation = Quat(Eigen::AngleAxisd(0.5 * M_PI / 180.0, rng.unit_vector())) * pb.rotation;
    moved.translation += 0.001 * d * rng.unit_vector();
    s.a.push_back(ha.polyhedron);
    s.b.push_back(hb.polyhedron);
    s.pose_b[0].push_back(pb);
    s.pose_b[1].push_back(moved);
  }
  for (int k = 0; k < kPairs; ++k) {
    s.world_a.push_back(s.a[static_cast<std::size_t>(k)].vertices());
    for (int m = 0; m < 2; ++m) {
      std::vector<Vec3> w;
      for (const Vec3& v : s.b[static_cast<std::size_t>(k)].vertices()) w.push_back(s.pose_b[m][static_cast<std::size_t>(k)].apply(v));
      s.world_b[m].push_back(w);
    }
  }
  s.cache.resize(kPairs);
  return s;
}

// ---------------------------------------------------------------- libccd MPR baseline
void mpr_support(const void* obj, const ccd_vec3_t* dir, ccd_vec3_t* out) {
  const auto& v = *static_cast<const std::vector<Vec3>*>(obj);
  const Vec3 d(dir->v[0], dir->v[1], dir->v[2]);
  std::size_t best = 0;
  double bd = d.dot(v[0]);
  for (std::size_t k = 1; k < v.size(); ++k) {
    const double x = d.dot(v[k]);
    if (x > bd) {
      bd = x;
      best = k;
    }
  }
  ccdVec3Set(out, v[best].x(), v[best].y(), v[best].z());
}

void mpr_center(const void* obj, ccd_vec3_t* c) {
  const auto& v = *static_cast<const std::vector<Vec3>*>(obj);
  Vec3 m = Vec3::Zero();
  for (const Vec3& x : v) m += x;
  m /= static_cast<double>(v.size());
  ccdVec3Set(c, m.x(), m.y(), m.z());
}

// One MPR pass over the pair set at pose `which` of B (what the baseline benchmark and the ratio time).
void mpr_pass(const PairSet& s, int which, const ccd_t& ccd) {
  for (int k = 0; k < kPairs; ++k) {
    ccd_real_t depth = 0;
    ccd_vec3_t dir, pos;
    const int hit = ccdMPRPenetration(&s.world_a[static_cast<std::size_t>(k)],
                                      &s.world_b[which][static_cast<std::size_t>(k)], &ccd, &depth, &dir, &pos);
    benchmark::DoNotOptimize(hit);
    benchmark::DoNotOptimize(depth);
  }
}

ccd_t mpr_setup() {
  ccd_t ccd;
  CCD_INIT(&ccd);
  ccd.support1 = mpr_support;
  ccd.support2 = mpr_support;
  ccd.center1 = mpr_center;
  ccd.center2 = mpr_center;
  return ccd;
}

void run_common_plane(benchmark::State& state, bool warm) {
  const int vertices = static_cast<int>(state.range(0));
  const int regime = static_cast<int>(state.range(1));
  const bool manifold = state.range(2) != 0;
  const PairSet& cs = pair_set(vertices, regime);
  PairSet& s = const_cast<PairSet&>(cs);
  CommonPlaneOptions opt;
  opt.manifold = manifold;
  opt.warm_start = warm;
  // Warm: prime every cache at pose 0.
  if (warm)
    for (int k = 0; k < kPairs; ++k) {
      s.cache[static_cast<std::size_t>(k)] = CommonPlaneCache{};
      common_plane_contact(s.a[static_cast<std::size_t>(k)], Pose(), s.b[static_cast<std::size_t>(k)], s.pose_b[0][static_cast<std::size_t>(k)], opt,
                           &s.cache[static_cast<std::size_t>(k)]);
    }
  std::int64_t n = 0;
  int which = 1;
  int warm_epa = 0, fallbacks = 0, queries = 0;
  double supports = 0, gjk_it = 0, epa_it = 0;
  const ccd_t ccd = mpr_setup();
  bench::BaselineRatio ratio;
  for (auto _ : state) {
    const int at = warm ? which : 0;
    ratio.start_measured();
    for (int k = 0; k < kPairs; ++k) {
      const std::size_t i = static_cast<std::size_t>(k);
      CommonPlaneStats st;
      const ContactResult r = common_plane_contact_with_stats(s.a[i], Pose(), s.b[i], warm ? s.pose_b[which][i] : s.pose_b[0][i],
                                                              opt, warm ? &s.cache[i] : nullptr, &st);
      benchmark::DoNotOptimize(r);
      warm_epa += st.path == CommonPlanePath::kWarmEpa || st.path == CommonPlanePath::kWarmGjk ||
                  st.path == CommonPlanePath::kWarmFace;
      fallbacks += st.path == CommonPlanePath::kFallbackSat || st.path == CommonPlanePath::kFallbackDistance;
      ++queries;
      supports += st.support_calls;
      gjk_it += st.gjk_iterations;
      epa_it += st.epa_iterations;
    }
    ratio.stop_measured();
    state.PauseTiming();
    ratio.start_baseline();
    mpr_pass(s, at, ccd);
    ratio.stop_baseline();
    state.ResumeTiming();
    n += kPairs;
    which ^= 1;
  }
  state.SetItemsProcessed(n);
  ratio.set_counters(state, static_cast<double>(n));
  state.counters["warm_hit"] = static_cast<double>(warm_epa) / std::max(1, queries);
  state.counters["supports"] = supports / std::max(1, queries);
  state.counters["gjk_it"] = gjk_it / std::max(1, queries);
  state.counters["epa_it"] = epa_it / std::max(1, queries);
  state.counters["fallback"] = static_cast<double>(fallbacks) / std::max(1, queries);
}

void BM_CommonPlaneCold(benchmark::State& state) { run_common_plane(state, false); }
void BM_CommonPlaneWarm(benchmark::State& state) { run_common_plane(state, true); }

void BM_CommonPlaneBaselineMPR(benchmark::State& state) {
  const int vertices = static_cast<int>(state.range(0));
  const int regime = static_cast<int>(state.range(1));
  const PairSet& s = pair_set(vertices, regime);
  const ccd_t ccd = mpr_setup();
  std::int64_t n = 0;
  for (auto _ : state) {
    mpr_pass(s, 0, ccd);
    n += kPairs;
  }
  state.SetItemsProcessed(n);
}

void common_args(benchmark::internal::Benchmark* b) {
  b->ArgNames({"verts", "regime", "manifold"});
  for (int v : {8, 30, 100})
    for (int r : {0, 1, 2})
      for (int m : {0, 1}) b->Args({v, r, m});
}
void mpr_args(benchmark::internal::Benchmark* b) {
  b->ArgNames({"verts", "regime"});
  for (int v : {8, 30, 100})
    for (int r : {0, 1, 2}) b->Args({v, r});
}

BENCHMARK(BM_CommonPlaneBaselineMPR)->Apply(mpr_args);
BENCHMARK(BM_CommonPlaneCold)->Apply(common_args);
BENCHMARK(BM_CommonPlaneWarm)->Apply(common_args);

}  // namespace
}  // namespace crush
