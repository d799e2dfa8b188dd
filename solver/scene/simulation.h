// A run of a scene: builds the world (grains, walls), deposits the grains under gravity, then loads them
// by the top plate, applies the breakage rule after every loading step, and says when a stop criterion
// holds. No I/O: the command line reads the scene file and writes the outputs from what this exposes.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "solver/breakage/breakage_rule.h"
#include "solver/common/rng.h"
#include "solver/dynamics/world.h"
#include "solver/geometry/plane_split.h"
#include "solver/scene/build_status.h"
#include "solver/scene/phase.h"
#include "solver/scene/scene.h"

namespace crush {

enum class RunStatus : std::uint8_t {
  kRunning = 0,
  kStopHeight,         // plate reached stop.h_m
  kStopForce,          // load reached stop.force_N
  kStopFirstBreak,     // stop.first_break and a grain broke
  kStopKineticEnergy,  // stop.kinetic_energy_J reached (deposit scenes)
  kMaxTime,            // time.max_time reached
  kMaxSteps,           // time.max_steps reached
  kNonFiniteState,     // NaN/inf in the state: the run stops, the last good checkpoint stays
  kNoGrains,           // every grain was removed
  kFragmentLimit,      // a split would exceed breakage.max_fragments: a runaway rule (stop_detail() says which)
  kGrainOutside,       // a grain left the container (containment.h): a failure, like kNonFiniteState
};
const char* to_string(RunStatus s);
inline bool is_stopped(RunStatus s) { return s != RunStatus::kRunning; }
// A stop that is a failure of the run (its results mean nothing), not one of its stop criteria or limits.
// A runaway rule (kFragmentLimit) is one too: its run has no result, and stop_detail() names the rule and grain.
inline bool is_failure(RunStatus s) {
  return s == RunStatus::kNonFiniteState || s == RunStatus::kGrainOutside || s == RunStatus::kFragmentLimit;
}


struct BreakEvent {
  double time_s = 0.0;
  std::int64_t step = 0;
  std::int64_t parent_id = 0;
  int generation = 0;          // parent's generation
  FailureMode mode = FailureMode::kNone;
  double sigma_eff_Pa = 0.0;
  double sigma_critical_Pa = 0.0;
  double sigma_zz_Pa = 0.0;    // the grain's zz stress (compression negative, as Eq. (2) gives it)
  double diameter_m = 0.0;     // circumscribed d of the parent (smallest enclosing sphere)
  double top_force_N = 0.0;    // top-plate force in the step of the break
  double cut_area_m2 = 0.0;
  bool split_done = false;     // false: the split was refused (split_status says why)
  SplitStatus split_status = SplitStatus::kOk;
};

struct SimulationStepInfo {
  StepStats stats;
  int breaks = 0;                // successful splits this step
  int refused_splits = 0;
  int removed = 0;               // grains removed by the generation cap this step
  bool entered_loading = false;  // deposition ended in this step
};

class Simulation;

// What Simulation::build gives: the simulation, or the status and the one-line message of what failed.
struct BuildResult : BuildOutcome {
  std::unique_ptr<Simulation> simulation;  // set when ok()
};

class Simulation {
 public:
  // Builds from a scene, in named stages: the world from the mapped parameters (scene_mapping.h), the
  // grains' shapes (make_scene_grains), their orientation and placement (placement.h), the breakage rule
  // and its grain states, then the first phase.
  static BuildResult build(const Scene& scene);

  SimulationStepInfo step();

  const Scene& scene() const { return scene_; }
  const World& world() const { return world_; }
  World& mutable_world() { return world_; }
  // The phase; kDone once a stop criterion holds.
  Phase phase() const { return is_stopped(status_) ? Phase::kDone : phase_; }
  // The phase the run is in or stopped in (kDeposition or kLoading, never kDone): the step that ends the
  // pour is in loading already (its loading step 0).
  Phase run_phase() const { return phase_; }
  RunStatus status() const { return status_; }
  double fracture_area() const { return fracture_area_; }
  const std::vector<BreakEvent>& breaks() const { return breaks_; }
  // Why the run stopped, in one line, when the status alone does not say it (kFragmentLimit: the rule, the
  // grain and its generation, the step); empty otherwise.
  const std::string& stop_detail() const { return stop_detail_; }
  const std::optional<BreakEvent>& first_break() const { return first_break_; }
  double load_start_time() const { return load_start_time_; }
  double plate_start_height() const { return plate_start_height_; }
  // Plate displacement since loading began (m, positive downward) and its height above the bottom.
  double plate_displacement() const;
  double plate_height() const;
  // The load on the top plate: the force of the grains on it (N), from the last step.
  double top_force() const { return last_top_force_; }
  // The applied load (force mode) at the current time; 0 in any other mode and during the pour.
  double applied_load() const;
  // The load on the plate that stop.force_N and output.snapshot_force_N read: the applied load under force
  // control (what the machine prescribes), the measured force of the grains on the plate (top_force) under
  // displacement control.
  double plate_load() const;
  std::int64_t loading_steps() const { return loading_steps_; }
  int generation_of(std::int64_t body_id) const;

  // Checkpoint support: everything that is not in World::State and the bodies.
  struct State {
    Phase phase = Phase::kDeposition;   // run_phase()
    RunStatus status = RunStatus::kRunning;
    double fracture_area = 0.0;
    double load_start_time = 0.0;
    double plate_start_height = 0.0;
    double last_top_force = 0.0;
    std::int64_t loading_steps = 0;
    int settled_steps = 0;
    std::uint64_t rng_state_draws = 0;
  };
  State state() const;
  // The breakage RNG is reproduced by replaying draws: restore(..) re-seeds and skips `rng_state_draws`.
  // A state stopped by time.max_steps or time.max_time runs on when this scene's limits allow it (a resume
  // with a larger limit continues where the run stopped, in the phase it stopped in).
  void restore(const State& s, const World::State& ws, std::vector<Body> bodies, std::vector<BreakEvent> events);

 private:
  Simulation(const Scene& scene, World world);
  void start_loading();
  // Sets the walls' loading parameters (rate, force ramp from load_start_time_) and returns the plate mode.
  TopPlateMode configure_loading_walls();
  // The time step and Gauss-Seidel settings of the current phase (deposition may have its own).
  void apply_phase_solver_params();
  // The breakage rule, or kUnknownRule / kBadParameter with the rule's status in the message.
  BuildOutcome make_rule();
  // The rule decides on every grain with at least two contacts; the breaks split, the generation cap
  // removes (counted in `info`).
  void apply_breakage(SimulationStepInfo& info);
  void check_stop();
  // kMaxTime or kMaxSteps when that limit is reached, else kRunning.
  RunStatus limit_status() const;
  GrainState& grain_state(const Body& b);
  // Copies per-grain P_f samples into the bodies (so checkpoints carry them).
  void sync_pf_samples();

  Scene scene_;
  World world_;
  Phase phase_ = Phase::kDeposition;
  RunStatus status_ = RunStatus::kRunning;
  std::unique_ptr<BreakageRule> rule_;
  Rng breakage_rng_{0};
  double fracture_area_ = 0.0;
  std::vector<BreakEvent> breaks_;
  std::optional<BreakEvent> first_break_;
  double load_start_time_ = 0.0;
  double plate_start_height_ = 0.0;
  double last_top_force_ = 0.0;
  std::int64_t loading_steps_ = 0;
  int settled_steps_ = 0;
  std::map<std::int64_t, GrainState> grain_states_;  // body frame measures, per body id
  std::string stop_detail_;
};

// The shapes of a scene's grains (local frame, centred on the origin), drawn from `rng` (the scene's seed);
// kBadGrain naming the grain whose generator failed.
struct SceneGrains : BuildOutcome {
  std::vector<ConvexPolyhedron> shapes;
};
SceneGrains make_scene_grains(const Scene& scene, Rng& rng);

// The breakage rule's random stream: separate from the geometry stream (the scene's seed), so that the
// choice of rule never changes the grains. The salt is the 64-bit golden ratio (any fixed constant would
// do; this one is in every checkpoint's replayed draws, so it stays).
inline constexpr std::uint64_t kBreakageStreamSalt = 0x9e3779b97f4a7c15ULL;
inline Rng breakage_stream(std::uint64_t scene_seed) { return Rng(scene_seed ^ kBreakageStreamSalt); }

}  // namespace crush
