// The one run loop: every way a scene is run (`crushbench run`, `ensemble`, `validate`) steps its
// Simulation through a RunLoop, which decides once, by the rules below, what the outputs need after each
// step and tells its listener: a time-series row is due, a snapshot height or load was crossed, the step is
// done, the run stopped. The file writers of `run` (app/io/runner.cpp) and the records of `ensemble` and
// `validate` (validation/ensemble.cpp) are two listeners of the same events, so the same scene gives the
// same rows and snapshots through either. No I/O here.
//
// Rows (every N steps; N = output.timeseries_every for `run`, --series-every for `ensemble`):
//   during the pour at the world steps that are multiples of N; during loading at the loading steps that
//   are multiples of N, counted from the step that ends the pour (loading step 0, which so always has a
//   row); and at the step where the run stops, unless that step had its row already. Simulation::run_phase()
//   says which of the two counts applies.
// Snapshots: each entry of output.snapshot_h_m once, when the plate height first is <= it; each entry of
//   output.snapshot_force_N once, when Simulation::plate_load() first is >= it (the applied load under
//   force control, the measured plate force under displacement control: the load stop.force_N reads);
//   only during loading, heights high to low and then loads low to high when one step crosses several;
//   and "final" when the run stops.
// A step that ends in a non-finite state (the state is then the last good one, not advanced) has no
//   scheduled row or snapshot; the stop's final row and snapshot follow as for any stop.
//
// The events of one step, in this order: row_due (if on schedule), snapshot_crossed (each crossed), and
// step_done; then, when the run stopped: row_due (the final row, if none yet at this step),
// snapshot_crossed ("final") and stopped. A loop started on a simulation that has stopped already (a
// resumed finished run) emits only that stop sequence.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "solver/scene/simulation.h"

namespace crush {

// Snapshot tags: "h0.0300m" (plate height, 0.1 mm), "F54000N" (load, 1 N), "final".
std::string height_tag(double h_m);
std::string load_tag(double load_N);
// The tags of one list (output.snapshot_h_m: height; snapshot_force_N: load): each value's tag above,
// except that values whose tags would be the same as another value's get their shortest exact digits
// ([0.4, 0.3] N: "F0.4N", "F0.3N", not "F0N" twice), so that no snapshot overwrites another.
std::vector<std::string> snapshot_tags(const std::vector<double>& values, bool height);

struct SnapshotMark {
  enum class Kind : std::uint8_t { kHeight = 0, kLoad, kFinal };
  Kind kind = Kind::kFinal;
  double value = 0.0;   // the height (m) or load (N) crossed; 0 for kFinal
  std::string tag;      // file and record tag
};

// Solver statistics summed over the steps the loop ran (a step that left a non-finite state was not
// taken: it adds only its narrow-phase failures).
struct StepCounters {
  std::int64_t steps = 0;                 // world steps taken
  std::int64_t total_gs_iterations = 0;
  std::int64_t max_gs_iterations = 0;
  std::int64_t unconverged_steps = 0;     // StepStatus::kNotConverged or kSolverFailed (the solve's
                                          // status was not converged; capped/stalled/failed say why)
  double max_residual = 0.0;
  std::int64_t total_contacts = 0;        // sum over steps of contact points in the problem
  std::int64_t contact_failures = 0;      // narrow-phase failures (pairs skipped), summed
  std::int64_t removed_grains = 0;        // by the generation cap
  std::int64_t capped_steps = 0;          // the solve stopped at its cap (max_sweeps, max_newton_iterations)
  std::int64_t stalled_steps = 0;         // prox Newton: line search stalled
  std::int64_t failed_steps = 0;          // factorisation failed, numerical failure or invalid input
  std::int64_t total_newton_iterations = 0;
};

// What the loop remembers between steps; `run` keeps it in its checkpoint.
struct RunLoopState {
  std::int64_t last_row_step = -1;         // world step of the last row (-1: none yet)
  std::vector<std::uint8_t> height_done;   // per entry of output.snapshot_h_m, in the scene's order
  std::vector<std::uint8_t> load_done;     // per entry of output.snapshot_force_N
  StepCounters counters;
};

class RunListener {
 public:
  virtual ~RunListener() = default;
  // `step` is the step just taken (for the final row of a loop that took none: a default StepStats).
  virtual void row_due(const Simulation& /*sim*/, const SimulationStepInfo& /*step*/) {}
  virtual void snapshot_crossed(const Simulation& /*sim*/, const SnapshotMark& /*mark*/) {}
  virtual void step_done(const Simulation& /*sim*/, const SimulationStepInfo& /*step*/) {}
  virtual void stopped(const Simulation& /*sim*/, const SimulationStepInfo& /*last*/) {}
};

class RunLoop {
 public:
  // A fresh loop; `row_every` >= 1 (values below are taken as 1).
  RunLoop(Simulation& sim, int row_every);
  // A loop continuing from `state` (a checkpoint). Its snapshot lists must have the scene's sizes
  // (fits() says whether they do).
  RunLoop(Simulation& sim, int row_every, RunLoopState state);
  static bool fits(const Scene& scene, const RunLoopState& state);

  // Steps until the run stops, or until `interrupt` (checked before every step) returns true. Returns true
  // when the run stopped (its stop sequence emitted), false when interrupted (every event of the last step
  // emitted, nothing of a stop).
  bool run(RunListener& listener, const std::function<bool()>& interrupt = {});

  const RunLoopState& state() const { return state_; }
  const Simulation& simulation() const { return sim_; }

 private:
  void count(const SimulationStepInfo& info);
  bool row_on_schedule() const;
  void emit_row(RunListener& listener, const SimulationStepInfo& info);
  void emit_crossed(RunListener& listener);
  void emit_stop(RunListener& listener, const SimulationStepInfo& info);

  Simulation& sim_;
  int row_every_ = 1;
  RunLoopState state_;
  std::vector<std::size_t> height_order_;  // indices of output.snapshot_h_m, highest first
  std::vector<std::size_t> load_order_;    // indices of output.snapshot_force_N, lowest first
  std::vector<std::string> height_tags_, load_tags_;  // snapshot_tags of each list
};

}  // namespace crush
