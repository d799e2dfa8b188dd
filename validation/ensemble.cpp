#include "validation/ensemble.h"

#include <chrono>

#include "solver/geometry/enclosing_sphere.h"
#include "solver/scene/run_loop.h"

namespace crush::validation {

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

// The record as a listener of the run loop: the rows of the loading phase (and the final one), every
// snapshot crossed and the final one (RecordOptions::final_snapshot).
class RecordListener final : public RunListener {
 public:
  RecordListener(RunRecord& rec, const RecordOptions& options) : rec_(rec), options_(options) {}

  void row_due(const Simulation& sim, const SimulationStepInfo& info) override {
    if (sim.phase() == Phase::kDeposition) return;  // the statistics are about the loading
    TimeRow r;
    r.t_s = sim.world().time();
    r.u_z_m = sim.plate_displacement();
    r.h_m = sim.plate_height();
    r.top_force_N = sim.top_force();
    r.load_N = sim.applied_load();
    r.fracture_area_m2 = sim.fracture_area();
    r.kinetic_energy_J = sim.world().kinetic_energy();
    r.grains = static_cast<int>(sim.world().bodies().size());
    r.contacts = info.stats.contacts;
    r.gs_iterations = info.stats.iterations;
    rec_.series.push_back(r);
  }
  void snapshot_crossed(const Simulation& sim, const SnapshotMark& mark) override {
    if (mark.kind == SnapshotMark::Kind::kFinal && !options_.final_snapshot) return;
    rec_.snapshots.push_back(take_snapshot(sim, mark.tag));
  }

 private:
  RunRecord& rec_;
  const RecordOptions& options_;
};

}  // namespace

RunRecord run_realisation(const Scene& scene, const RecordOptions& options) {
  RunRecord rec;
  rec.seed = scene.seed;
  const auto t0 = std::chrono::steady_clock::now();
  BuildResult built = Simulation::build(scene);
  if (!built.ok()) {
    rec.status = to_string(built.status);
    rec.error = built.message;
    return rec;
  }
  const std::unique_ptr<Simulation> sim = std::move(built.simulation);
  if (!sim->world().bodies().empty()) {
    // The same d as the fragment table's (smallest enclosing sphere), so d / d_initial <= 1 for a part.
    const Body& first = sim->world().bodies()[0];
    rec.initial_diameter_m = circumscribed_diameter(first.shape->vertices(), first.diameter);
    rec.initial_volume_m3 = sim->world().bodies()[0].volume;
  }
  RunLoop loop(*sim, options.series_every);
  RecordListener listener(rec, options);
  loop.run(listener);
  const StepCounters& k = loop.state().counters;
  rec.steps = k.steps;
  rec.unconverged_steps = k.unconverged_steps;
  rec.capped_steps = k.capped_steps;
  rec.stalled_steps = k.stalled_steps;
  rec.failed_steps = k.failed_steps;
  rec.mean_gs_iterations =
      k.steps > 0 ? static_cast<double>(k.total_gs_iterations) / static_cast<double>(k.steps) : 0.0;
  rec.mean_newton_iterations =
      k.steps > 0 ? static_cast<double>(k.total_newton_iterations) / static_cast<double>(k.steps) : 0.0;
  rec.max_residual = k.max_residual;
  rec.status = to_string(sim->status());
  rec.ok = !is_failure(sim->status());
  if (!sim->stop_detail().empty()) rec.error = sim->stop_detail();
  rec.first_break = sim->first_break();
  rec.plate_start_height_m = sim->plate_start_height();
  for (const BreakEvent& e : sim->breaks()) rec.breaks += e.split_done;
  rec.fracture_area_m2 = sim->fracture_area();
  rec.final_grains = static_cast<int>(sim->world().bodies().size());
  rec.final_u_z_m = sim->plate_displacement();
  rec.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rec;
}

}  // namespace crush::validation
