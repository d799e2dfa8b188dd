// NSCD world benchmarks: where Gauss-Seidel convergence degrades (mass ratio of a fragment on a whole
// grain, stack height as a proxy for coordination and chain length), and the cost of one step.
// Counters: gs_sweeps (sweeps of the measured step to the tolerance), contacts, and per-contact-sweep ns.
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <string>

#include "solver/scene/simulation.h"

namespace {

using namespace crush;

std::unique_ptr<Simulation> build(const Scene& s) {
  BuildResult built = Simulation::build(s);
  return built.ok() ? std::move(built.simulation) : nullptr;
}

// A small cube resting on a big cube on the plate: mass ratio (big/small) = (edge ratio)^3.
void BM_GaussSeidelMassRatio(benchmark::State& state) {
  const double ratio = static_cast<double>(state.range(0));
  const double big = 0.0125, small = big / std::cbrt(ratio);
  Scene s;
  s.grain.shape = GrainShape::kCube;
  s.grain.count = 1;
  s.grain.size_m = big;
  s.grain.placement = Placement::kStack;
  s.grain.random_orientation = false;
  s.container.cylinder = false;
  s.deposition.enabled = false;
  s.solver.brute_force_pairs = true;
  s.solver.gs_tolerance = 1e-8;
  s.solver.gs_max_iterations = 100000;
  s.solver.warm_start = false;  // every step solved from zero: the convergence rate itself
  auto sim = build(s);
  if (!sim) {
    state.SkipWithError("build failed");
    return;
  }
  Body top;
  const Body& base = sim->world().bodies()[0];
  make_body(base.shape->transformed(Pose{Quat::Identity(), Vec3::Zero()}), 2500.0, top);
  // Scale the top cube's shape to the small size.
  std::vector<Vec3> v;
  for (const Vec3& x : base.shape->vertices()) v.push_back(x * (small / big));
  ConvexPolyhedron small_shape;
  ConvexPolyhedron::from_faces(v, base.shape->face_lists(), small_shape);
  make_body(small_shape, 2500.0, top);
  top.pose.translation = Vec3(0, 0, 2.0 * big + small);
  sim->mutable_world().add_body(top);
  for (int i = 0; i < 5; ++i) sim->step();
  StepStats last;
  for (auto _ : state) last = sim->step().stats;
  state.counters["gs_sweeps"] = last.iterations;
  state.counters["contacts"] = last.contacts;
  state.counters["mass_ratio"] = ratio;
}
BENCHMARK(BM_GaussSeidelMassRatio)->Arg(1)->Arg(10)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond);

// A column of n cubes: the load path grows with n (chain length and coordination of the contact graph).
void BM_GaussSeidelStackHeight(benchmark::State& state) {
  Scene s;
  s.grain.shape = GrainShape::kCube;
  s.grain.count = static_cast<int>(state.range(0));
  s.grain.size_m = 0.0125;
  s.grain.placement = Placement::kStack;
  s.grain.random_orientation = false;
  s.container.cylinder = false;
  s.deposition.enabled = false;
  s.solver.brute_force_pairs = true;
  s.solver.gs_tolerance = 1e-8;
  s.solver.gs_max_iterations = 100000;
  s.solver.warm_start = false;
  auto sim = build(s);
  if (!sim) {
    state.SkipWithError("build failed");
    return;
  }
  StepStats last;
  for (auto _ : state) last = sim->step().stats;
  state.counters["gs_sweeps"] = last.iterations;
  state.counters["contacts"] = last.contacts;
}
BENCHMARK(BM_GaussSeidelStackHeight)->Arg(2)->Arg(4)->Arg(8)->Unit(benchmark::kMillisecond);

// One full step of N random grains falling in the cylinder (contact detection + Gauss-Seidel + update).
void BM_WorldStep(benchmark::State& state) {
  Scene s;
  s.grain.vertices = 20;
  s.grain.size_m = 0.005;
  s.grain.count = static_cast<int>(state.range(0));
  s.grain.placement = Placement::kRandom;
  s.container.cylinder_radius_m = 0.005 * std::sqrt(static_cast<double>(state.range(0)));
  s.deposition.enabled = false;
  s.time.dt = 1e-4;
  s.solver.gs_tolerance = 1e-6;
  s.solver.gs_max_iterations = 200;
  auto sim = build(s);
  if (!sim) {
    state.SkipWithError("build failed");
    return;
  }
  for (int i = 0; i < 200; ++i) sim->step();  // let the grains meet
  StepStats last;
  for (auto _ : state) last = sim->step().stats;
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.counters["contacts"] = last.contacts;
  state.counters["gs_sweeps"] = last.iterations;
}
BENCHMARK(BM_WorldStep)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond);

}  // namespace
