// The tabular outputs of a run: timeseries.csv (a row whenever the run loop has one due: every
// output.timeseries_every steps of the pour and of the loading, and at the last step; solver/scene/run_loop.h),
// fragments_<tag>.csv and contacts_<tag>.csv snapshots, and summary.json. Doubles are
// written with 17 significant digits (%.17g: they read back to the same bits).
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/io/atomic_file.h"
#include "app/io/checkpoint.h"
#include "solver/scene/simulation.h"

namespace crush::io {

// %.17g, with "nan", "inf", "-inf" for non-finite values.
std::string format_double(double v);

// ---------------------------------------------------------------- timeseries.csv
struct TimeseriesRow {
  std::int64_t step = 0;
  double t_s = 0.0;
  Phase phase = Phase::kDeposition;  // the run phase of the step (Simulation::run_phase())
  double u_z_m = 0.0;            // plate displacement since loading began (positive downward)
  double h_m = 0.0;              // plate height above the bottom plate (nan without a top plate)
  double top_force_N = 0.0;      // force of the grains on the top plate
  double applied_load_N = 0.0;   // force mode: F(t); otherwise 0
  double fracture_area_m2 = 0.0;
  double kinetic_energy_J = 0.0;
  std::int64_t grains = 0;
  std::int64_t contacts = 0;     // contact points in the problem
  std::int64_t active_contacts = 0;
  std::int64_t gs_iterations = 0;
  std::int64_t breaks = 0;       // successful splits so far
};
TimeseriesRow make_timeseries_row(const Simulation& sim, const SimulationStepInfo& info);

// The header line (no newline) of timeseries.csv.
const char* timeseries_header();

class TimeseriesWriter {
 public:
  TimeseriesWriter() = default;
  ~TimeseriesWriter();
  TimeseriesWriter(const TimeseriesWriter&) = delete;
  TimeseriesWriter& operator=(const TimeseriesWriter&) = delete;
  // Starts a new file with its header.
  IoStatus create(const std::string& path);
  // Continues an existing file: keeps the header and the first `keep_rows` data rows, drops the rest
  // (rows written after the checkpoint that is being resumed), then appends.
  IoStatus resume(const std::string& path, std::int64_t keep_rows);
  // Appends one row and flushes it (a run that stops early keeps every row written).
  IoStatus write(const TimeseriesRow& row);
  std::int64_t rows() const { return rows_; }

 private:
  IoStatus start(const std::string& path, const std::string& text);
  std::FILE* f_ = nullptr;
  std::int64_t rows_ = 0;
};

// ---------------------------------------------------------------- snapshots
// Tags (solver/scene/run_loop.h: height_tag, load_tag): h0.0300m (plate height), F54000N (load), final.

// fragments_<tag>.csv: id,generation,volume_m3,diameter_m,eq_diameter_m,coordination,x_m,y_m,z_m.
std::string fragments_csv(const World& world);
// contacts_<tag>.csv: i,j,nx,ny,nz,normal_force_N,generation_i,generation_j; one row per touching pair
// (points' forces summed), walls named bottom / top / cylinder, generation -1 for walls.
std::string contacts_csv(const World& world);
std::string wall_name(std::int64_t id);

// Writes both files of a snapshot into `dir` (each atomically).
IoStatus write_snapshot(const std::string& dir, const std::string& tag, const World& world);

// ---------------------------------------------------------------- summary.json
struct SummaryInfo {
  nlohmann::json scene;          // scene_to_json of the resolved scene
  std::string version;
  double wall_time_s = 0.0;
  std::string status;            // to_string(RunStatus), or "interrupted"
  bool complete = true;
  // What ended the run: the status of a complete run (its stop criterion or limit), "interrupted", or a
  // failure (non_finite_state, grain_outside_container) with `failure` its one-line reason.
  std::string failure;
  StepCounters counters;
};
nlohmann::json make_summary(const Simulation& sim, const SummaryInfo& info);

}  // namespace crush::io
