// Benchmark states of the paper's two CI scenes at a chosen number of grains, built directly instead of
// by crushing for hours.
//
// How a state is built (so that a reader knows what the timed steps start from):
//  - single grain (data/scenes/single_grain_ci.toml): the scene's own grain is built and deposited on the
//    bottom plate under gravity exactly as `crushbench run` does (Simulation::step() through the
//    deposition phase; one grain settles in a few thousand cheap steps). The deposited grain is then cut
//    in place into N convex fragments by the breakage plane split (split_grain): always the largest
//    fragment, through its centre of mass, across its widest extent among 8 random directions (crush::Rng,
//    seeded from the scene seed), so the fragments are roughly equant. Each fragment's generation is its
//    depth in the cut tree. The fragments tile the grain exactly: every cut face touches its neighbour at
//    zero gap, i.e. the densest arrangement a crushed grain can have (an upper bound on contacts per
//    fragment). The displacement-controlled top plate (machine stiffness, rate of the scene) is placed at
//    the fragments' top, so it presses from the first step.
//  - packed bed (data/scenes/packed_bed_ci.toml): the solid volume of the scene's 40 grains (generated from
//    the scene's seed) as a compact: a 16-sided prism inscribed in the cylinder (circumradius 0.999 R) on the
//    bottom plate, of the height that holds that volume, cut into N convex grains in the same way
//    (generation 0: whole grains of a bed at zero porosity). The force-controlled top plate (its mass, the
//    scene's force ramp from zero) rests on the top. N = 1 is the prism itself, one big block.
//  The state goes into the Simulation through Simulation::restore (the checkpoint path), in the loading
//  phase, with the scene's solver, wall, breakage and stop settings unchanged. A few untimed settling steps
//  follow (Simulation::step()), then the benchmark times Simulation::step().
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <queue>
#include <string>
#include <utility>
#include <vector>

#include <time.h>

#include "app/io/scene_file.h"
#include "solver/breakage/grain_split.h"
#include "solver/common/constants.h"
#include "solver/common/rng.h"
#include "solver/geometry/mass_properties.h"
#include "solver/scene/simulation.h"

namespace crush::bench {

enum class SceneKind : std::uint8_t { kSingleGrain = 0, kPackedBed };

inline const char* scene_file(SceneKind k) {
  return k == SceneKind::kSingleGrain ? "single_grain_ci.toml" : "packed_bed_ci.toml";
}

// Directions tried per cut; the widest is cut across (more: more equant fragments, slower setup).
inline constexpr int kCutDirections = 8;
// A refused cut (through a vertex, a sliver) is retried with new directions this many times.
inline constexpr int kCutRetries = 16;
// The prism's circumradius as a fraction of the cylinder radius: its corners stay clear of the wall.
inline constexpr double kPrismRadiusFraction = 0.999;
inline constexpr int kPrismSides = 16;
// Seed offset of the cutting stream (separate from the scene's geometry and breakage streams).
inline constexpr std::uint64_t kCutSeedOffset = 0x5ce9eb1e5c0ffeeULL;

// Reads data/scenes/<file> (with its include). Throws io::SceneError on a bad file.
// The contact solve is pinned to Gauss-Seidel at the single-grain scene's former tolerance, 1e-6 (the sweep
// cap stays the scene's): the CI single-grain scene runs prox_newton at 1e-4 since the single-grain tolerance
// sweep (README, "The contact solve"), while these families keep timing and hashing what they always did;
// Converged/* and Factorisation/* time prox Newton on the same states. The packed bed's scene is Gauss-Seidel
// at 1e-4 and stays as it is.
inline constexpr double kPinnedSingleGrainTolerance = 1e-6;
inline Scene load_ci_scene(SceneKind k) {
  Scene s = io::load_scene_file(std::string(CRUSHBENCH_SOURCE_DIR) + "/data/scenes/" + scene_file(k));
  s.solver.method = FrictionMethod::kGaussSeidel;
  if (k == SceneKind::kSingleGrain) s.solver.gs_tolerance = kPinnedSingleGrainTolerance;
  return s;
}

inline double extent_along(const ConvexPolyhedron& p, const Vec3& d) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Vec3& v : p.vertices()) {
    const double s = d.dot(v);
    lo = std::min(lo, s);
    hi = std::max(hi, s);
  }
  return hi - lo;
}

struct Cell {
  ConvexPolyhedron shape;  // world frame
  double volume = 0.0;
  int depth = 0;
};

// Cuts `whole` (world frame) into n cells; false (with `why`) if a cell cannot be cut after the retries.
inline bool cut_into_cells(const ConvexPolyhedron& whole, int n, std::uint64_t seed, double density,
                           std::vector<Cell>& cells, std::string& why) {
  cells.clear();
  Rng rng(seed);
  cells.push_back({whole, compute_mass_properties(whole, density).volume, 0});
  // Max-heap on (volume, index): the largest cell is cut next; ties by index, so the order is fixed.
  std::priority_queue<std::pair<double, std::size_t>> heap;
  heap.push({cells[0].volume, 0});
  while (static_cast<int>(cells.size()) < n) {
    if (heap.empty()) {
      why = "no cuttable cell left at " + std::to_string(cells.size()) + " cells";
      return false;
    }
    const std::size_t i = heap.top().second;
    heap.pop();
    bool done = false;
    for (int attempt = 0; attempt < kCutRetries && !done; ++attempt) {
      Vec3 best = Vec3::UnitZ();
      double widest = -1.0;
      for (int k = 0; k < kCutDirections; ++k) {
        const Vec3 d = rng.unit_vector();
        const double e = extent_along(cells[i].shape, d);
        if (e > widest) {
          widest = e;
          best = d;
        }
      }
      const GrainSplit s = split_grain(cells[i].shape, Vec3::Zero(), Vec3::Zero(), cells[i].depth, best, 0.0,
                                       VelocityInheritance::kParent, density);
      if (s.status != BreakageStatus::kOk) continue;
      const int depth = cells[i].depth + 1;
      cells[i] = {s.children[0].shape, s.children[0].mass.volume, depth};
      cells.push_back({s.children[1].shape, s.children[1].mass.volume, depth});
      heap.push({cells[i].volume, i});
      heap.push({cells.back().volume, cells.size() - 1});
      done = true;
    }
    // A cell that refuses every cut stays whole (it is not pushed back); the next largest is cut instead.
  }
  return true;
}

// The compact of the packed bed: a kPrismSides-gon prism of circumradius r and height h on z = 0.
inline bool make_prism(double r, double h, ConvexPolyhedron& out) {
  const int n = kPrismSides;
  std::vector<Vec3> v;
  for (int ring = 0; ring < 2; ++ring)
    for (int i = 0; i < n; ++i) {
      const double a = 2.0 * kPi * i / n;
      v.emplace_back(r * std::cos(a), r * std::sin(a), ring == 0 ? 0.0 : h);
    }
  std::vector<std::vector<int>> f;
  std::vector<int> bottom, top;
  for (int i = n - 1; i >= 0; --i) bottom.push_back(i);  // counter-clockwise seen from below
  for (int i = 0; i < n; ++i) top.push_back(n + i);
  f.push_back(bottom);
  f.push_back(top);
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    f.push_back({i, j, n + j, n + i});
  }
  return ConvexPolyhedron::from_faces(v, f, out) == GeometryStatus::kOk;
}

struct BenchState {
  std::unique_ptr<Simulation> sim;
  std::string why;               // non-empty: the state could not be built
  double setup_s = 0.0;          // wall time of the whole setup (deposition, cutting, settling)
  double cut_s = 0.0;            // of which: cutting the cells and restoring them as bodies
  double settle_s = 0.0;         // of which: the untimed settling steps
  std::int64_t deposition_steps = 0;
  int settle_steps = 0;
};

inline bool build_sim(const Scene& s, BenchState& out) {
  BuildResult built = Simulation::build(s);
  if (!built.ok()) {
    out.why = std::string("build: ") + to_string(built.status) + ": " + built.message;
    out.sim.reset();
    return false;
  }
  out.sim = std::move(built.simulation);
  return true;
}

// Puts `cells` into sim as bodies (loading phase, top plate at the cells' top).
inline bool restore_cells(Simulation& sim, const std::vector<Cell>& cells, bool depth_as_generation,
                          std::string& why) {
  World::State ws = sim.world().state();
  std::vector<Body> bodies;
  bodies.reserve(cells.size());
  double top = -std::numeric_limits<double>::infinity();
  for (const Cell& c : cells) {
    Body b;
    if (!make_body(c.shape, sim.scene().grain.density, b)) {
      why = "a cell has no volume";
      return false;
    }
    b.id = ws.next_id++;
    b.generation = depth_as_generation ? c.depth : 0;
    for (const Vec3& v : c.shape.vertices()) top = std::max(top, v.z());
    bodies.push_back(std::move(b));
  }
  const bool displacement = sim.scene().loading.mode == LoadingMode::kDisplacement;
  ws.top_z = top;
  ws.top_target_z = top;
  ws.top_v = displacement ? -sim.scene().loading.rate : 0.0;
  Simulation::State st = sim.state();
  st.phase = Phase::kLoading;
  st.status = RunStatus::kRunning;
  st.load_start_time = ws.time;
  st.plate_start_height = top;
  st.last_top_force = 0.0;
  st.loading_steps = 0;
  sim.restore(st, ws, std::move(bodies), {});
  return true;
}

// `tweak` changes the scene after it is read (the off/on benchmarks); settle_steps untimed steps follow.
template <class Tweak>
BenchState make_bench_state(SceneKind kind, int grains, int settle_steps, Tweak tweak) {
  const auto t0 = std::chrono::steady_clock::now();
  BenchState out;
  Scene scene;
  try {
    scene = load_ci_scene(kind);
  } catch (const io::SceneError& e) {
    out.why = e.what();
    return out;
  }
  tweak(scene);
  std::vector<Cell> cells;
  std::chrono::steady_clock::time_point t_cut;
  const std::uint64_t cut_seed = scene.seed ^ kCutSeedOffset;
  if (kind == SceneKind::kSingleGrain) {
    Scene s = scene;
    s.grain.count = 1;
    if (!build_sim(s, out)) return out;
    // Deposition of the one grain, as the run does it (bounded by the scene's own deposition.max_time).
    const std::int64_t cap = static_cast<std::int64_t>(std::ceil(s.deposition.max_time / s.time.dt)) + 10;
    while (out.sim->phase() == Phase::kDeposition && out.deposition_steps < cap) {
      out.sim->step();
      ++out.deposition_steps;
    }
    if (out.sim->phase() != Phase::kLoading) {
      out.why = std::string("deposition did not end: ") + to_string(out.sim->status());
      out.sim.reset();
      return out;
    }
    t_cut = std::chrono::steady_clock::now();
    const Body& g = out.sim->world().bodies()[0];
    if (!cut_into_cells(g.shape->transformed(g.pose), grains, cut_seed, s.grain.density, cells, out.why)) {
      out.sim.reset();
      return out;
    }
    if (!restore_cells(*out.sim, cells, true, out.why)) {
      out.sim.reset();
      return out;
    }
  } else {
    // Solid volume of the scene's grains (same seed, same generator as the run).
    Rng rng(scene.seed);
    const SceneGrains made = make_scene_grains(scene, rng);
    if (!made.ok()) {
      out.why = made.message;
      return out;
    }
    double solid = 0.0;
    for (const ConvexPolyhedron& p : made.shapes) solid += compute_mass_properties(p).volume;
    const double r = kPrismRadiusFraction * scene.container.cylinder_radius_m;
    const double area = 0.5 * kPrismSides * r * r * std::sin(2.0 * kPi / kPrismSides);
    ConvexPolyhedron prism;
    if (!make_prism(r, solid / area, prism)) {
      out.why = "prism failed";
      return out;
    }
    t_cut = std::chrono::steady_clock::now();
    Scene s = scene;
    s.grain.count = 1;  // the built grain is replaced; one keeps the build cheap
    s.deposition.enabled = false;
    if (!build_sim(s, out)) return out;
    if (!cut_into_cells(prism, grains, cut_seed, s.grain.density, cells, out.why) ||
        !restore_cells(*out.sim, cells, false, out.why)) {
      out.sim.reset();
      return out;
    }
  }
  const auto t_settle = std::chrono::steady_clock::now();
  out.cut_s = std::chrono::duration<double>(t_settle - t_cut).count();
  for (int i = 0; i < settle_steps && !is_stopped(out.sim->status()); ++i) out.sim->step();
  out.settle_steps = settle_steps;
  if (is_stopped(out.sim->status())) {
    out.why = std::string("stopped while settling: ") + to_string(out.sim->status());
    out.sim.reset();
  }
  const auto t_end = std::chrono::steady_clock::now();
  out.settle_s = std::chrono::duration<double>(t_end - t_settle).count();
  out.setup_s = std::chrono::duration<double>(t_end - t0).count();
  return out;
}

inline BenchState make_bench_state(SceneKind kind, int grains, int settle_steps) {
  return make_bench_state(kind, grains, settle_steps, [](Scene&) {});
}

// CPU time of the calling thread over the timed loop, for the ms_per_step counter (the same clock Google
// Benchmark's "CPU" column uses for a single-threaded benchmark; on this shared 2-core machine the wall
// time also counts the time other processes hold the core).
class ThreadCpuTimer {
 public:
  ThreadCpuTimer() : start_(now()) {}
  void stop() { elapsed_ = now() - start_; }
  double ms_per(std::int64_t steps) const { return steps > 0 ? 1e3 * elapsed_ / static_cast<double>(steps) : 0.0; }

 private:
  static double now() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  }
  double start_;
  double elapsed_ = 0.0;
};

// Sums over the timed steps, for counters.
struct StepTotals {
  std::int64_t steps = 0;
  std::int64_t gs_sweeps = 0;
  int max_sweeps = 0;
  std::int64_t unconverged = 0;
  std::int64_t newton = 0;      // Newton iterations (solver.method = prox_newton)
  double max_residual = 0.0;    // largest fc3d_error of a timed step
  std::int64_t breaks = 0;
  std::int64_t contacts = 0;
  int last_contacts = 0;
  int last_active = 0;
  double last_residual = 0.0;
  double contact_sweeps = 0.0;  // sum over steps of contact points x sweeps: the Gauss-Seidel work
  void add(const SimulationStepInfo& info) {
    ++steps;
    gs_sweeps += info.stats.iterations;
    max_sweeps = std::max(max_sweeps, info.stats.iterations);
    unconverged += info.stats.status == StepStatus::kNotConverged ? 1 : 0;
    newton += info.stats.newton_iterations;
    max_residual = std::max(max_residual, info.stats.residual);
    breaks += info.breaks;
    contacts += info.stats.contacts;
    last_contacts = info.stats.contacts;
    last_active = info.stats.active_contacts;
    last_residual = info.stats.residual;
    contact_sweeps += static_cast<double>(info.stats.contacts) * static_cast<double>(info.stats.iterations);
  }
};

}  // namespace crush::bench
