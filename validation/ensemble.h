// Running realisations of a scene in-process and keeping what the validation cases need: the first
// break, the time series, and fragment/contact snapshots at the scene's plate heights or loads.
// Plain data in, plain data out; the MPI split and the writers live in app/.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "solver/scene/observers.h"
#include "solver/scene/run_loop.h"
#include "solver/scene/scene.h"
#include "solver/scene/simulation.h"

namespace crush::validation {

struct TimeRow {
  double t_s = 0.0, u_z_m = 0.0, h_m = 0.0, top_force_N = 0.0, load_N = 0.0, fracture_area_m2 = 0.0;
  double kinetic_energy_J = 0.0;
  int grains = 0, contacts = 0, gs_iterations = 0;
};

struct Snapshot {
  std::string tag;          // "h0.0300m" or "F54000N" or "final"
  double h_m = 0.0, load_N = 0.0, u_z_m = 0.0, t_s = 0.0;
  std::vector<FragmentRecord> fragments;
  std::vector<ContactPairRecord> contacts;
};

struct RunRecord {
  std::uint64_t seed = 0;
  std::string status;                        // to_string(RunStatus) or the build error
  bool ok = false;                           // built and ended by a stop criterion (not NaN, not a build error)
  std::string error;
  double initial_diameter_m = 0.0;           // circumscribed d of the first grain as generated
  double initial_volume_m3 = 0.0;
  double plate_start_height_m = 0.0;
  std::optional<BreakEvent> first_break;
  std::vector<TimeRow> series;
  std::vector<Snapshot> snapshots;
  double wall_time_s = 0.0;
  std::int64_t steps = 0;
  std::int64_t unconverged_steps = 0;   // the solve's status was not converged (StepCounters)
  std::int64_t capped_steps = 0;        // of those: stopped at the sweep or Newton cap
  std::int64_t stalled_steps = 0;       // line search stalled
  std::int64_t failed_steps = 0;        // factorisation / numerical failure, invalid input
  double mean_gs_iterations = 0.0;
  double mean_newton_iterations = 0.0;
  double max_residual = 0.0;            // largest fc3d_error of a step's returned impulses
  int breaks = 0;
  double fracture_area_m2 = 0.0;
  int final_grains = 0;
  double final_u_z_m = 0.0;
};

struct RecordOptions {
  int series_every = 50;     // steps between time-series rows (the run loop's N; rows of the loading only)
  bool final_snapshot = true;
};

// Builds and runs one realisation of `scene` to its stop criterion through the run loop
// (solver/scene/run_loop.h, the same rules as `crushbench run`): the rows of the loading phase and the
// final row, the snapshots crossed and the final one. Snapshot tags: height_tag, load_tag (run_loop.h).
RunRecord run_realisation(const Scene& scene, const RecordOptions& options = {});

}  // namespace crush::validation
