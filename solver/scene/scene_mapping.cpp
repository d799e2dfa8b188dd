#include "solver/scene/scene_mapping.h"

namespace crush {

PhaseSolverSettings phase_solver_settings(const Scene& scene, Phase phase) {
  const bool pour = phase == Phase::kDeposition;
  const DepositionSpec& d = scene.deposition;
  PhaseSolverSettings s;
  s.dt = pour && d.dt > 0.0 ? d.dt : scene.time.dt;
  s.method = scene.solver.method;
  if (pour && d.method == DepositionMethod::kGaussSeidel) s.method = FrictionMethod::kGaussSeidel;
  if (pour && d.method == DepositionMethod::kProxNewton) s.method = FrictionMethod::kProxNewton;
  s.gs_tolerance = pour && d.gs_tolerance > 0.0 ? d.gs_tolerance : scene.solver.gs_tolerance;
  s.gs_max_iterations = pour && d.gs_max_iterations > 0 ? d.gs_max_iterations : scene.solver.gs_max_iterations;
  return s;
}

void apply_phase_settings(const PhaseSolverSettings& settings, WorldParams& params) {
  params.dt = settings.dt;
  params.solver_method = settings.method;
  params.gs_tolerance = settings.gs_tolerance;
  params.gs_max_iterations = settings.gs_max_iterations;
}

WorldParams world_params(const Scene& scene, Phase phase) {
  WorldParams p;
  apply_phase_settings(phase_solver_settings(scene, phase), p);
  p.theta = scene.time.theta;
  p.gravity = scene.container.gravity;
  p.friction = scene.solver.friction;
  p.contact_margin = scene.solver.contact_margin;
  p.overlap_recovery = scene.solver.overlap_recovery;
  p.brute_force_pairs = scene.solver.brute_force_pairs;
  p.warm_start = scene.solver.warm_start;
  p.narrow_phase.warm_start = scene.solver.warm_start;
  p.threads = scene.solver.threads;
  p.gs_order = scene.solver.gs_order;
  p.newton_warmup_tolerance = scene.solver.newton_warmup_tolerance;
  p.newton_warmup_sweeps = scene.solver.newton_warmup_sweeps;
  p.newton_max_iterations = scene.solver.newton_max_iterations;
  p.newton_inner = scene.solver.newton_inner;
  p.newton_anderson_memory = scene.solver.newton_anderson_memory;
  return p;
}

WallParams wall_params(const Scene& scene) {
  const ContainerSpec& c = scene.container;
  const LoadingSpec& l = scene.loading;
  WallParams w;
  w.bottom_plate = c.bottom_plate;
  w.cylinder = c.cylinder;
  w.cylinder_radius = c.cylinder_radius_m;
  w.friction_cylinder = c.friction_cylinder;
  w.friction_plate = c.friction_plate >= 0.0 ? c.friction_plate : scene.solver.friction;
  w.top_mode = TopPlateMode::kOff;
  w.top_rate = l.rate;
  w.top_mass = l.plate_mass_kg;
  w.top_stiffness = l.machine_stiffness;
  w.top_force_rate = l.mode == LoadingMode::kForce ? l.rate : 0.0;
  return w;
}

TopPlateMode apply_loading(const Scene& scene, double load_start_time, WallParams& walls) {
  const LoadingSpec& l = scene.loading;
  switch (l.mode) {
    case LoadingMode::kNone: return TopPlateMode::kOff;
    case LoadingMode::kForce:
      // F(t) = F_dot (t - t_start) + offset, downward.
      walls.top_force_rate = l.rate;
      walls.top_force_offset = l.force_offset_N - l.rate * load_start_time;
      return TopPlateMode::kForce;
    case LoadingMode::kDisplacement: walls.top_rate = l.rate; return TopPlateMode::kDisplacement;
  }
  return TopPlateMode::kOff;
}

BreakageParams breakage_params(const Scene& scene) {
  const BreakageSpec& b = scene.breakage;
  BreakageParams p;
  p.strength.sigma_C = b.sigma_C;
  p.strength.sigma_T = b.sigma_T;
  p.strength.sigma_S = b.sigma_S;
  p.strength.d0 = b.d0;
  p.strength.weibull_m = b.weibull_m;
  p.strength.pf = b.pf;
  p.beta = b.beta;
  p.diameter = b.diameter;
  p.own = b.params;  // make_breakage_rule adds the rule's declared defaults
  return p;
}

}  // namespace crush
