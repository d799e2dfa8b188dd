#include "validation/ensemble.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "solver/geometry/enclosing_sphere.h"

namespace crush::validation {

std::string height_tag(double h_m) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "h%.4fm", h_m);
  return buf;
}

std::string load_tag(double load_N) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "F%.0fN", load_N);
  return buf;
}

namespace {

Snapshot take_snapshot(const Simulation& sim, const std::string& tag) {
  Snapshot s;
  s.tag = tag;
  s.h_m = sim.plate_height();
  s.load_N = sim.applied_load();
  s.u_z_m = sim.plate_displacement();
  s.t_s = sim.world().time();
  s.fragments = fragment_table(sim.world());
  s.contacts = contact_pairs(sim.world());
  return s;
}

}  // namespace

RunRecord run_realisation(const Scene& scene, const RecordOptions& options) {
  RunRecord rec;
  rec.seed = scene.seed;
  const auto t0 = std::chrono::steady_clock::now();
  std::unique_ptr<Simulation> sim;
  std::string why;
  const BuildStatus bs = Simulation::build(scene, sim, why);
  if (bs != BuildStatus::kOk) {
    rec.status = to_string(bs);
    rec.error = why;
    return rec;
  }
  if (!sim->world().bodies().empty()) {
    // The same d as the fragment table's (smallest enclosing sphere), so d / d_initial <= 1 for a part.
    const Body& first = sim->world().bodies()[0];
    rec.initial_diameter_m = circumscribed_diameter(first.shape->vertices(), first.diameter);
    rec.initial_volume_m3 = sim->world().bodies()[0].volume;
  }
  std::vector<double> heights = scene.output.snapshot_h_m;
  std::vector<double> loads = scene.output.snapshot_force_N;
  std::sort(heights.rbegin(), heights.rend());  // crossed from the top down
  std::sort(loads.begin(), loads.end());
  std::size_t next_h = 0, next_f = 0;
  double gs_sum = 0.0;
  while (!is_stopped(sim->status())) {
    const SimulationStepInfo info = sim->step();
    ++rec.steps;
    gs_sum += info.stats.iterations;
    rec.unconverged_steps += info.stats.status == StepStatus::kNotConverged;
    if (sim->phase() == Phase::kDeposition) continue;
    if (info.entered_loading) rec.plate_start_height_m = sim->plate_start_height();
    const bool row = sim->loading_steps() % std::max(1, options.series_every) == 0 || is_stopped(sim->status());
    if (row) {
      TimeRow r;
      r.t_s = sim->world().time();
      r.u_z_m = sim->plate_displacement();
      r.h_m = sim->plate_height();
      r.top_force_N = sim->top_force();
      r.load_N = sim->applied_load();
      r.fracture_area_m2 = sim->fracture_area();
      r.kinetic_energy_J = sim->world().kinetic_energy();
      r.grains = static_cast<int>(sim->world().bodies().size());
      r.contacts = info.stats.contacts;
      r.gs_iterations = info.stats.iterations;
      rec.series.push_back(r);
    }
    const double h = sim->plate_height();
    while (next_h < heights.size() && std::isfinite(h) && h <= heights[next_h])
      rec.snapshots.push_back(take_snapshot(*sim, height_tag(heights[next_h++])));
    const double load = sim->applied_load();
    while (next_f < loads.size() && load >= loads[next_f])
      rec.snapshots.push_back(take_snapshot(*sim, load_tag(loads[next_f++])));
  }
  if (options.final_snapshot) rec.snapshots.push_back(take_snapshot(*sim, "final"));
  rec.status = to_string(sim->status());
  rec.ok = sim->status() != RunStatus::kNonFiniteState;
  rec.first_break = sim->first_break();
  rec.plate_start_height_m = sim->plate_start_height();
  rec.mean_gs_iterations = rec.steps > 0 ? gs_sum / static_cast<double>(rec.steps) : 0.0;
  for (const BreakEvent& e : sim->breaks()) rec.breaks += e.split_done;
  rec.fracture_area_m2 = sim->fracture_area();
  rec.final_grains = static_cast<int>(sim->world().bodies().size());
  rec.final_u_z_m = sim->plate_displacement();
  rec.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rec;
}

}  // namespace crush::validation
