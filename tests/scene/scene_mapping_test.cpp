// The scene -> solver mapping (solver/scene/scene_mapping.h): every key the solver reads lands in its
// field, the pour's own settings replace the loading ones only where set, the solver's structs hold no
// defaults of their own, and Simulation::build takes its parameters from the mapping.
#include "solver/scene/scene_mapping.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "tests/scene/verify_util.h"

namespace crush {
namespace {

// Every key the mapping reads set to a value of its own (none equal to a default, none equal to another),
// so that a field copied from the wrong key, or not copied, shows.
Scene distinct_scene() {
  Scene s;
  s.time.dt = 1.5e-5;
  s.time.theta = 0.75;
  s.container.gravity = Vec3(0.1, -0.2, -7.5);
  s.container.bottom_plate = false;
  s.container.cylinder = true;
  s.container.cylinder_radius_m = 0.21;
  s.container.friction_cylinder = 0.05;
  s.container.friction_plate = 0.15;
  s.solver.friction = 0.45;
  s.solver.contact_margin = 0.07;
  s.solver.overlap_recovery = 0.35;
  s.solver.gs_tolerance = 3e-7;
  s.solver.gs_max_iterations = 777;
  s.solver.brute_force_pairs = true;
  s.solver.warm_start = false;
  s.solver.threads = 3;
  s.solver.method = FrictionMethod::kProxNewton;
  s.solver.gs_order = SweepOrder::kForward;
  s.solver.newton_warmup_tolerance = 3e-3;
  s.solver.newton_warmup_sweeps = 17;
  s.solver.newton_max_iterations = 321;
  s.solver.newton_inner = BodyInnerSolver::kAlartCurnier;
  s.solver.newton_anderson_memory = 9;
  s.deposition.dt = 4e-4;
  s.deposition.gs_tolerance = 2e-3;
  s.deposition.gs_max_iterations = 55;
  s.deposition.method = DepositionMethod::kGaussSeidel;
  s.loading.mode = LoadingMode::kForce;
  s.loading.rate = 1234.0;
  s.loading.plate_mass_kg = 0.02;
  s.loading.machine_stiffness = 3e6;
  s.loading.force_offset_N = 5.5;
  s.breakage.sigma_C = 21e6;
  s.breakage.sigma_T = 11e6;
  s.breakage.sigma_S = 9e6;
  s.breakage.d0 = 0.045;
  s.breakage.weibull_m = 4.5;
  s.breakage.pf = 0.35;
  s.breakage.beta = 0.8;
  s.breakage.diameter = DiameterMeasure::kCentroid;
  s.breakage.params = {{"pf_max", 0.7}};
  return s;
}

TEST(SceneMapping, WorldParamsFromTheirKeys) {
  const Scene s = distinct_scene();
  const WorldParams p = world_params(s, Phase::kLoading);
  EXPECT_EQ(p.dt, 1.5e-5);
  EXPECT_EQ(p.theta, 0.75);
  EXPECT_EQ(p.gravity, Vec3(0.1, -0.2, -7.5));
  EXPECT_EQ(p.friction, 0.45);
  EXPECT_EQ(p.contact_margin, 0.07);
  EXPECT_EQ(p.overlap_recovery, 0.35);
  EXPECT_EQ(p.gs_tolerance, 3e-7);
  EXPECT_EQ(p.gs_max_iterations, 777);
  EXPECT_TRUE(p.brute_force_pairs);
  EXPECT_FALSE(p.warm_start);
  EXPECT_FALSE(p.narrow_phase.warm_start);  // one key for both warm starts
  EXPECT_EQ(p.threads, 3);
  EXPECT_EQ(p.solver_method, FrictionMethod::kProxNewton);
  EXPECT_EQ(p.gs_order, SweepOrder::kForward);
  EXPECT_EQ(p.newton_warmup_tolerance, 3e-3);
  EXPECT_EQ(p.newton_warmup_sweeps, 17);
  EXPECT_EQ(p.newton_max_iterations, 321);
  EXPECT_EQ(p.newton_inner, BodyInnerSolver::kAlartCurnier);
  EXPECT_EQ(p.newton_anderson_memory, 9);
  // Not scene keys: the solver's own settings stay as the solver has them.
  EXPECT_EQ(p.gs_relaxation, WorldParams{}.gs_relaxation);
}

TEST(SceneMapping, ThePourHasItsOwnSettingsWhereSet) {
  const Scene s = distinct_scene();
  const WorldParams pour = world_params(s, Phase::kDeposition);
  EXPECT_EQ(pour.dt, 4e-4);
  EXPECT_EQ(pour.gs_tolerance, 2e-3);
  EXPECT_EQ(pour.gs_max_iterations, 55);
  EXPECT_EQ(pour.solver_method, FrictionMethod::kGaussSeidel);
  EXPECT_EQ(world_params(s, Phase::kLoading).solver_method, FrictionMethod::kProxNewton);
  // Everything else as in loading.
  EXPECT_EQ(pour.friction, 0.45);
  EXPECT_EQ(pour.theta, 0.75);
  // 0 = the loading values, setting by setting.
  Scene z = s;
  z.deposition.dt = 0.0;
  z.deposition.gs_max_iterations = 0;
  z.deposition.method = DepositionMethod::kSolver;
  const PhaseSolverSettings mixed = phase_solver_settings(z, Phase::kDeposition);
  EXPECT_EQ(mixed.dt, 1.5e-5);
  EXPECT_EQ(mixed.gs_tolerance, 2e-3);
  EXPECT_EQ(mixed.gs_max_iterations, 777);
  EXPECT_EQ(mixed.method, FrictionMethod::kProxNewton);
  z.solver.method = FrictionMethod::kGaussSeidel;
  z.deposition.method = DepositionMethod::kProxNewton;
  EXPECT_EQ(phase_solver_settings(z, Phase::kDeposition).method, FrictionMethod::kProxNewton);
  EXPECT_EQ(phase_solver_settings(z, Phase::kLoading).method, FrictionMethod::kGaussSeidel);
  // After the pour (loading, and a stopped run) always the loading values.
  for (Phase ph : {Phase::kLoading, Phase::kDone}) {
    const PhaseSolverSettings l = phase_solver_settings(s, ph);
    EXPECT_EQ(l.dt, 1.5e-5);
    EXPECT_EQ(l.gs_tolerance, 3e-7);
    EXPECT_EQ(l.gs_max_iterations, 777);
    EXPECT_EQ(l.method, FrictionMethod::kProxNewton);
  }
  WorldParams p;
  apply_phase_settings(phase_solver_settings(s, Phase::kDeposition), p);
  EXPECT_EQ(p.dt, 4e-4);
  EXPECT_EQ(p.gs_tolerance, 2e-3);
  EXPECT_EQ(p.gs_max_iterations, 55);
  EXPECT_EQ(p.solver_method, FrictionMethod::kGaussSeidel);
}

TEST(SceneMapping, WallParamsFromTheirKeys) {
  const Scene s = distinct_scene();
  const WallParams w = wall_params(s);
  EXPECT_FALSE(w.bottom_plate);
  EXPECT_TRUE(w.cylinder);
  EXPECT_EQ(w.cylinder_radius, 0.21);
  EXPECT_EQ(w.friction_cylinder, 0.05);
  EXPECT_EQ(w.friction_plate, 0.15);
  EXPECT_EQ(w.top_mode, TopPlateMode::kOff);  // the plate comes in when loading starts
  EXPECT_EQ(w.top_mass, 0.02);
  EXPECT_EQ(w.top_stiffness, 3e6);
  EXPECT_EQ(w.top_rate, 1234.0);
  EXPECT_EQ(w.top_force_rate, 1234.0);
  // friction_plate < 0 takes the particle friction; 0 is a value of its own.
  Scene t = s;
  t.container.friction_plate = -1.0;
  EXPECT_EQ(wall_params(t).friction_plate, 0.45);
  t.container.friction_plate = 0.0;
  EXPECT_EQ(wall_params(t).friction_plate, 0.0);
  // No force ramp outside force control.
  t.loading.mode = LoadingMode::kDisplacement;
  EXPECT_EQ(wall_params(t).top_force_rate, 0.0);
}

TEST(SceneMapping, LoadingStartsAtItsTime) {
  Scene s = distinct_scene();
  WallParams w = wall_params(s);
  EXPECT_EQ(apply_loading(s, 2.0, w), TopPlateMode::kForce);
  EXPECT_EQ(w.top_force_rate, 1234.0);
  EXPECT_EQ(w.top_force_offset, 5.5 - 1234.0 * 2.0);  // F(2 s) = the offset
  s.loading.mode = LoadingMode::kDisplacement;
  s.loading.rate = 0.01;
  w = wall_params(s);
  EXPECT_EQ(apply_loading(s, 2.0, w), TopPlateMode::kDisplacement);
  EXPECT_EQ(w.top_rate, 0.01);
  s.loading.mode = LoadingMode::kNone;
  const WallParams before = wall_params(s);
  w = before;
  EXPECT_EQ(apply_loading(s, 2.0, w), TopPlateMode::kOff);
  EXPECT_EQ(w.top_rate, before.top_rate);
  EXPECT_EQ(w.top_force_offset, before.top_force_offset);
}

TEST(SceneMapping, BreakageParamsFromTheirKeys) {
  const BreakageParams b = breakage_params(distinct_scene());
  EXPECT_EQ(b.strength.sigma_C, 21e6);
  EXPECT_EQ(b.strength.sigma_T, 11e6);
  EXPECT_EQ(b.strength.sigma_S, 9e6);
  EXPECT_EQ(b.strength.d0, 0.045);
  EXPECT_EQ(b.strength.weibull_m, 4.5);
  EXPECT_EQ(b.strength.pf, 0.35);
  EXPECT_EQ(b.beta, 0.8);
  EXPECT_EQ(b.diameter, DiameterMeasure::kCentroid);
  EXPECT_EQ(b.own, (std::map<std::string, double>{{"pf_max", 0.7}}));  // the rule's defaults come with the rule
}

// The defaults live in the scene only: mapped, they are Table I in SI and every rule accepts them; the
// solver's structs alone have none.
TEST(SceneMapping, TheDefaultsAreTheScenes) {
  const Scene s;
  const BreakageParams b = breakage_params(s);
  EXPECT_EQ(b.strength.sigma_C, 20e6);
  EXPECT_EQ(b.strength.sigma_T, 10e6);
  EXPECT_EQ(b.strength.sigma_S, 10e6);
  EXPECT_EQ(b.strength.d0, 0.05);
  EXPECT_EQ(b.strength.weibull_m, 3.0);
  EXPECT_EQ(b.strength.pf, 0.6);
  EXPECT_EQ(b.beta, 1.0);
  for (const std::string& rule : breakage_rule_names())
    EXPECT_EQ(make_breakage_rule(rule, b).status, BreakageStatus::kOk) << rule;
  const auto names = breakage_rule_names();
  EXPECT_NE(std::find(names.begin(), names.end(), s.breakage.rule), names.end());
  const WorldParams p = world_params(s, Phase::kLoading);
  EXPECT_EQ(p.dt, 5e-5);
  EXPECT_EQ(p.gravity, Vec3(0.0, 0.0, -9.8));
  for (double v : {p.dt, p.theta, p.friction, p.contact_margin, p.overlap_recovery, p.gs_tolerance})
    EXPECT_TRUE(std::isfinite(v));
  const WallParams w = wall_params(s);
  for (double v : {w.cylinder_radius, w.top_mass, w.friction_plate, w.friction_cylinder})
    EXPECT_TRUE(std::isfinite(v));
  // Unmapped, the solver's structs are unset (NaN), not a second set of defaults.
  const WorldParams unset;
  const WallParams unset_walls;
  for (double v : {unset.dt, unset.theta, unset.friction, unset.contact_margin, unset.overlap_recovery,
                   unset.gs_tolerance, unset_walls.cylinder_radius, unset_walls.top_mass, unset_walls.friction_plate,
                   unset_walls.friction_cylinder})
    EXPECT_TRUE(std::isnan(v));
  EXPECT_TRUE(unset.gravity.array().isNaN().all());
}

// The simulation runs with exactly what the mapping gives, in each phase.
TEST(SceneMapping, TheSimulationTakesItsParametersFromTheMapping) {
  Scene s = test::cube_scene(2);
  s.deposition.enabled = true;
  s.deposition.dt = 1e-4;
  s.deposition.gs_tolerance = 1e-6;
  s.deposition.gs_max_iterations = 100;
  s.deposition.max_time = 3e-4;
  s.solver.contact_margin = 0.06;
  auto sim = test::build_or_fail(s);
  ASSERT_TRUE(sim);
  const auto expect_same = [](const WorldParams& a, const WorldParams& b) {
    EXPECT_EQ(a.dt, b.dt);
    EXPECT_EQ(a.theta, b.theta);
    EXPECT_EQ(a.gravity, b.gravity);
    EXPECT_EQ(a.friction, b.friction);
    EXPECT_EQ(a.contact_margin, b.contact_margin);
    EXPECT_EQ(a.overlap_recovery, b.overlap_recovery);
    EXPECT_EQ(a.gs_tolerance, b.gs_tolerance);
    EXPECT_EQ(a.gs_max_iterations, b.gs_max_iterations);
    EXPECT_EQ(a.brute_force_pairs, b.brute_force_pairs);
    EXPECT_EQ(a.warm_start, b.warm_start);
    EXPECT_EQ(a.narrow_phase.warm_start, b.narrow_phase.warm_start);
    EXPECT_EQ(a.threads, b.threads);
  };
  ASSERT_EQ(sim->phase(), Phase::kDeposition);
  expect_same(sim->world().params(), world_params(s, Phase::kDeposition));
  const WallParams w = wall_params(s);
  EXPECT_EQ(sim->world().walls().friction_plate, w.friction_plate);
  EXPECT_EQ(sim->world().walls().bottom_plate, w.bottom_plate);
  for (int i = 0; i < 10 && sim->phase() == Phase::kDeposition; ++i) sim->step();
  ASSERT_EQ(sim->phase(), Phase::kLoading);  // deposition.max_time = 3 steps of 1e-4 s
  expect_same(sim->world().params(), world_params(s, Phase::kLoading));
}

}  // namespace
}  // namespace crush
