// From the scene to the solver's parameter structs: the one place where a scene key reaches WorldParams,
// WallParams or BreakageParams. The solver's structs hold no physical defaults (their fields start at
// kUnset, solver/common/types.h); the scene (scene.h) holds them, and these functions copy them over,
// renaming on the way where the solver has its own name (breakage.weibull_m -> StrengthParams::weibull_m,
// loading.plate_mass_kg -> WallParams::top_mass, loading.machine_stiffness -> WallParams::top_stiffness,
// container.cylinder_radius_m -> WallParams::cylinder_radius, ...).
//
// A new scene key that the solver reads: its field and default in scene.h; its entry in the key table of
// app/io/scene_file.cpp (type, range, unit, meaning; `crushbench keys` and docs/scene_keys.md come from
// it); the one line here that copies it into the solver's struct; an expectation in
// tests/scene/scene_mapping_test.cpp (which sets every key to a value of its own and checks where it lands).
#pragma once

#include "solver/breakage/breakage_rule.h"
#include "solver/dynamics/world.h"
#include "solver/scene/phase.h"
#include "solver/scene/scene.h"

namespace crush {

// The time step, the contact-solve method and its tolerance and cap of a phase: the pour's own
// deposition.dt, deposition.method, deposition.gs_tolerance and deposition.gs_max_iterations where they are
// set (> 0, not "solver"), the loading values time.dt, solver.method, solver.gs_tolerance and
// solver.gs_max_iterations otherwise (and in every other phase).
struct PhaseSolverSettings {
  double dt = kUnset;             // s
  FrictionMethod method = FrictionMethod::kGaussSeidel;
  double gs_tolerance = kUnset;   // relative residual
  int gs_max_iterations = 0;
};
PhaseSolverSettings phase_solver_settings(const Scene& scene, Phase phase);
// Writes the phase's settings into `params` (the only fields that change between phases).
void apply_phase_settings(const PhaseSolverSettings& settings, WorldParams& params);

// Every WorldParams field the scene sets, with the settings of `phase`.
WorldParams world_params(const Scene& scene, Phase phase);

// The container and the top plate's parameters, the plate itself off (the run puts it in when loading
// starts: apply_loading). container.friction_plate < 0 takes solver.friction.
WallParams wall_params(const Scene& scene);

// The top plate's loading for a load that starts at time `load_start_time` (s): force control ramps
// F(t) = loading.rate (t - t_start) + loading.force_offset_N; displacement control moves the target down at
// loading.rate. Writes those fields of `walls` and returns the plate's mode (loading.mode none: kOff,
// nothing written).
TopPlateMode apply_loading(const Scene& scene, double load_start_time, WallParams& walls);

// The breakage rule's parameters (breakage.sigma_C ... breakage.diameter, and [breakage.params] as set).
BreakageParams breakage_params(const Scene& scene);

}  // namespace crush
