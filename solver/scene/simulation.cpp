#include "solver/scene/simulation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "solver/breakage/fragmentation.h"
#include "solver/breakage/grain_split.h"
#include "solver/breakage/grain_stress.h"
#include "solver/geometry/random_grain.h"
#include "solver/scene/containment.h"
#include "solver/scene/grain_loads.h"
#include "solver/scene/placement.h"
#include "solver/scene/scene_mapping.h"

namespace crush {

const char* to_string(Phase p) {
  switch (p) {
    case Phase::kDeposition: return "deposition";
    case Phase::kLoading: return "loading";
    case Phase::kDone: return "done";
  }
  return "unknown";
}

const char* to_string(RunStatus s) {
  switch (s) {
    case RunStatus::kRunning: return "running";
    case RunStatus::kStopHeight: return "stop_height";
    case RunStatus::kStopForce: return "stop_force";
    case RunStatus::kStopFirstBreak: return "stop_first_break";
    case RunStatus::kStopKineticEnergy: return "stop_kinetic_energy";
    case RunStatus::kMaxTime: return "max_time";
    case RunStatus::kMaxSteps: return "max_steps";
    case RunStatus::kNonFiniteState: return "non_finite_state";
    case RunStatus::kNoGrains: return "no_grains";
    case RunStatus::kFragmentLimit: return "fragment_limit";
    case RunStatus::kGrainOutside: return "grain_outside_container";
  }
  return "unknown";
}

const char* to_string(BuildStatus s) {
  switch (s) {
    case BuildStatus::kOk: return "ok";
    case BuildStatus::kBadGrain: return "bad_grain";
    case BuildStatus::kPlacementFailed: return "placement_failed";
    case BuildStatus::kUnknownRule: return "unknown_rule";
    case BuildStatus::kBadParameter: return "bad_parameter";
  }
  return "unknown";
}

namespace {

BuildResult failed(const BuildOutcome& why) {
  BuildResult r;
  r.status = why.status;
  r.message = why.message;
  return r;
}

}  // namespace

SceneGrains make_scene_grains(const Scene& scene, Rng& rng) {
  const GrainSpec& g = scene.grain;
  SceneGrains out;
  for (int i = 0; i < g.count; ++i) {
    double size = g.size_m;
    if (g.size_spread > 0.0) size *= 1.0 + g.size_spread * (2.0 * rng.uniform() - 1.0);
    switch (g.shape) {
      case GrainShape::kRandomHull: {
        const HullResult h = random_grain(rng, g.vertices, g.half_axes * size);
        if (h.status != GeometryStatus::kOk) {
          out.status = BuildStatus::kBadGrain;
          out.message = "grain " + std::to_string(i) + ": " + to_string(h.status);
          out.shapes.clear();
          return out;
        }
        out.shapes.push_back(h.polyhedron);
        break;
      }
      case GrainShape::kCube: out.shapes.push_back(make_box(Vec3::Constant(size))); break;
      case GrainShape::kBox: out.shapes.push_back(make_box(g.half_axes * size)); break;
    }
  }
  return out;
}

Simulation::Simulation(const Scene& scene, World world) : scene_(scene), world_(std::move(world)) {}

BuildResult Simulation::build(const Scene& scene) {
  if (scene.grain.count < 1)
    return failed(BuildOutcome::failure(BuildStatus::kBadParameter, "grain.count must be at least 1"));
  const Phase first_phase = scene.deposition.enabled ? Phase::kDeposition : Phase::kLoading;
  World world(world_params(scene, first_phase), wall_params(scene));

  // Grains: shapes from the scene seed, then orientation and placement from the same stream.
  Rng rng(scene.seed);
  const SceneGrains grains = make_scene_grains(scene, rng);
  if (!grains.ok()) return failed(grains);
  const BuildOutcome placed = place_grains(scene, grains.shapes, rng, world);
  if (!placed.ok()) return failed(placed);

  std::unique_ptr<Simulation> sim(new Simulation(scene, std::move(world)));
  const BuildOutcome rule = sim->make_rule();
  if (!rule.ok()) return failed(rule);
  if (sim->rule_) {
    for (const Body& b : sim->world_.bodies()) sim->grain_state(b);
    sim->sync_pf_samples();
  }
  if (first_phase == Phase::kLoading) sim->start_loading();
  sim->apply_phase_solver_params();
  BuildResult out;
  out.simulation = std::move(sim);
  return out;
}

BuildOutcome Simulation::make_rule() {
  breakage_rng_ = breakage_stream(scene_.seed);
  if (!scene_.breakage.enabled) return {};
  MadeRule made = make_breakage_rule(scene_.breakage.rule, breakage_params(scene_));
  if (made.status != BreakageStatus::kOk)
    return BuildOutcome::failure(
        made.status == BreakageStatus::kUnknownRule ? BuildStatus::kUnknownRule : BuildStatus::kBadParameter,
        "breakage.rule \"" + scene_.breakage.rule + "\": " + to_string(made.status));
  rule_ = std::move(made.rule);
  return {};
}

GrainState& Simulation::grain_state(const Body& b) {
  auto it = grain_states_.find(b.id);
  if (it != grain_states_.end()) return it->second;
  GrainState gs = make_grain_state(*b.shape, b.generation, scene_.grain.density);
  if (rule_) {
    rule_->init_grain(gs, breakage_rng_);
  }
  return grain_states_.emplace(b.id, std::move(gs)).first->second;
}

void Simulation::sync_pf_samples() {
  for (Body& b : world_.mutable_bodies()) {
    const auto it = grain_states_.find(b.id);
    if (it != grain_states_.end()) b.pf_sample = it->second.pf_sample;
  }
}

int Simulation::generation_of(std::int64_t body_id) const {
  const auto it = grain_states_.find(body_id);
  return it == grain_states_.end() ? 0 : it->second.generation;
}

double Simulation::plate_displacement() const {
  if (phase_ == Phase::kDeposition || world_.walls().top_mode == TopPlateMode::kOff) return 0.0;
  return plate_start_height_ - world_.top_z();
}

double Simulation::plate_height() const {
  if (world_.walls().top_mode == TopPlateMode::kOff) return std::numeric_limits<double>::quiet_NaN();
  return world_.top_z() - world_.walls().bottom_z;
}

double Simulation::applied_load() const {
  if (scene_.loading.mode != LoadingMode::kForce || phase_ == Phase::kDeposition) return 0.0;
  return world_.top_load(world_.time());
}

double Simulation::plate_load() const {
  return scene_.loading.mode == LoadingMode::kForce ? applied_load() : top_force();
}

void Simulation::apply_phase_solver_params() {
  apply_phase_settings(phase_solver_settings(scene_, phase_), world_.mutable_params());
}

void Simulation::start_loading() {
  phase_ = Phase::kLoading;
  apply_phase_solver_params();
  load_start_time_ = world_.time();
  if (scene_.loading.mode == LoadingMode::kNone) return;
  double top = -std::numeric_limits<double>::infinity();
  for (const Body& b : world_.bodies())
    for (const Vec3& v : b.shape->vertices()) top = std::max(top, b.pose.apply(v).z());
  const double z = scene_.loading.h0_m > 0.0 ? world_.walls().bottom_z + scene_.loading.h0_m : top + scene_.loading.gap_m;
  plate_start_height_ = z;
  world_.set_top_plate(configure_loading_walls(), z);
}

TopPlateMode Simulation::configure_loading_walls() {
  return apply_loading(scene_, load_start_time_, world_.mutable_walls());
}

SimulationStepInfo Simulation::step() {
  SimulationStepInfo info;
  if (is_stopped(status_)) return info;
  info.stats = world_.step();
  last_top_force_ = info.stats.top_force;
  if (info.stats.status == StepStatus::kNonFiniteState) {
    status_ = RunStatus::kNonFiniteState;
    return info;
  }
  if (phase_ == Phase::kDeposition) {
    const double ke = world_.kinetic_energy() / static_cast<double>(std::max<std::size_t>(1, world_.bodies().size()));
    settled_steps_ = ke < scene_.deposition.kinetic_energy_per_grain ? settled_steps_ + 1 : 0;
    if (settled_steps_ >= scene_.deposition.settle_steps || world_.time() >= scene_.deposition.max_time) {
      start_loading();
      info.entered_loading = true;
    }
  } else if (phase_ == Phase::kLoading) {
    ++loading_steps_;
    if (rule_) apply_breakage(info);
  }
  check_stop();
  return info;
}

void Simulation::apply_breakage(SimulationStepInfo& info) {
  const double dt = world_.params().dt;
  const int n = static_cast<int>(world_.bodies().size());
  const std::vector<std::vector<ContactImpulse>> loads = grain_loads(world_, scene_.breakage.lever);
  std::vector<int> to_remove;
  int breaks = 0;
  for (int i = 0; i < n; ++i) {
    if (loads[static_cast<std::size_t>(i)].size() < 2) continue;  // one contact alone cannot be balanced
    const Body parent = world_.bodies()[static_cast<std::size_t>(i)];
    const StressState world_stress =
        grain_stress_from_impulses(loads[static_cast<std::size_t>(i)], dt, parent.pose.translation, parent.volume);
    if (world_stress.status != BreakageStatus::kOk) continue;
    const Mat3 r = parent.rotation();
    const StressState body_stress = stress_state_from_tensor(r.transpose() * world_stress.tensor * r);
    GrainState& gs = grain_state(parent);
    const BreakDecision d = rule_->decide(gs, body_stress, breakage_rng_);
    if (!d.breaks) continue;

    BreakEvent ev;
    ev.time_s = world_.time();
    ev.step = world_.step_count();
    ev.parent_id = parent.id;
    ev.generation = gs.generation;
    ev.mode = d.mode;
    ev.sigma_eff_Pa = d.sigma_eff;
    ev.sigma_critical_Pa = d.sigma_critical;
    ev.sigma_zz_Pa = world_stress.tensor(2, 2);
    ev.diameter_m = gs.measures.circumscribed_diameter;
    ev.top_force_N = last_top_force_;
    // first_break_ is taken from breaks_.front() once the event is complete (split outcome included).

    const ConvexPolyhedron world_shape = parent.shape->transformed(parent.pose);
    const GrainFragments split = fragment_grain(
        world_shape, parent.velocity, parent.angular_velocity, gs.generation, d, r, scene_.breakage.min_volume_m3,
        scene_.breakage.rigid_velocity_inheritance ? VelocityInheritance::kRigidConsistent : VelocityInheritance::kParent,
        scene_.grain.density);
    ev.split_status = split.split_status;
    if (split.status != BreakageStatus::kOk) {
      ++info.refused_splits;
      breaks_.push_back(ev);
      continue;
    }
    // The runaway guard, checked at every split (a cascade cannot run past it inside one step).
    const std::size_t after = world_.bodies().size() - 1 + split.children.size();
    if (after > static_cast<std::size_t>(std::max(0, scene_.breakage.max_fragments))) {
      status_ = RunStatus::kFragmentLimit;
      std::ostringstream why;
      why << "breakage.max_fragments = " << scene_.breakage.max_fragments << " reached: rule \"" << rule_->name()
          << "\" splitting grain " << parent.id << " (generation " << gs.generation << ") into "
          << split.children.size() << " at step " << world_.step_count() << " (" << world_.bodies().size()
          << " grains)";
      stop_detail_ = why.str();
      break;
    }
    std::vector<Body> kids(split.children.size());
    bool ok = true;
    for (std::size_t k = 0; k < kids.size(); ++k) {
      const ChildGrain& ch = split.children[k];
      ok = ok && make_body(ch.shape, scene_.grain.density, kids[k]);
      kids[k].velocity = ch.velocity;
      kids[k].angular_velocity = ch.angular_velocity;
      kids[k].generation = ch.generation;
    }
    if (!ok) {
      ++info.refused_splits;
      ev.split_status = SplitStatus::kDegenerateHull;
      breaks_.push_back(ev);
      continue;
    }
    ev.split_done = true;
    ev.cut_area_m2 = split.cut_area;
    fracture_area_ += split.cut_area;
    breaks_.push_back(ev);
    grain_states_.erase(parent.id);
    for (int idx : world_.replace_with(i, std::move(kids))) {
      const Body& child = world_.bodies()[static_cast<std::size_t>(idx)];
      grain_state(child);
      if (exceeds_generation_limit(child.generation, scene_.breakage.max_generation)) to_remove.push_back(idx);
    }
    ++breaks;
  }
  std::sort(to_remove.rbegin(), to_remove.rend());
  for (int idx : to_remove) {
    grain_states_.erase(world_.bodies()[static_cast<std::size_t>(idx)].id);
    world_.remove_body(idx);
  }
  if (breaks > 0) sync_pf_samples();
  if (!first_break_ && !breaks_.empty()) first_break_ = breaks_.front();
  info.breaks = breaks;
  info.removed = static_cast<int>(to_remove.size());
}

void Simulation::check_stop() {
  if (is_stopped(status_)) return;
  if (world_.bodies().empty()) status_ = RunStatus::kNoGrains;
  else if (first_grain_outside(world_) >= 0) status_ = RunStatus::kGrainOutside;
  else if (phase_ == Phase::kLoading) {
    const StopSpec& s = scene_.stop;
    if (s.first_break && first_break_) status_ = RunStatus::kStopFirstBreak;
    else if (s.h_m > 0.0 && world_.walls().top_mode != TopPlateMode::kOff && plate_height() <= s.h_m)
      status_ = RunStatus::kStopHeight;
    else if (s.force_N > 0.0 && plate_load() >= s.force_N) status_ = RunStatus::kStopForce;
    else if (s.kinetic_energy_J > 0.0 && world_.time() - load_start_time_ >= s.min_time &&
             world_.kinetic_energy() < s.kinetic_energy_J)
      status_ = RunStatus::kStopKineticEnergy;
  }
  if (!is_stopped(status_)) status_ = limit_status();
}

RunStatus Simulation::limit_status() const {
  if (phase_ == Phase::kLoading && world_.time() - load_start_time_ >= scene_.time.max_time) return RunStatus::kMaxTime;
  if (scene_.time.max_steps >= 0 && world_.step_count() >= scene_.time.max_steps) return RunStatus::kMaxSteps;
  return RunStatus::kRunning;
}

Simulation::State Simulation::state() const {
  State s;
  s.phase = phase_;
  s.status = status_;
  s.fracture_area = fracture_area_;
  s.load_start_time = load_start_time_;
  s.plate_start_height = plate_start_height_;
  s.last_top_force = last_top_force_;
  s.loading_steps = loading_steps_;
  s.settled_steps = settled_steps_;
  s.rng_state_draws = breakage_rng_.draws();
  return s;
}

void Simulation::restore(const State& s, const World::State& ws, std::vector<Body> bodies,
                         std::vector<BreakEvent> events) {
  phase_ = s.phase;
  status_ = s.status;
  fracture_area_ = s.fracture_area;
  load_start_time_ = s.load_start_time;
  plate_start_height_ = s.plate_start_height;
  last_top_force_ = s.last_top_force;
  loading_steps_ = s.loading_steps;
  settled_steps_ = s.settled_steps;
  breaks_ = std::move(events);
  first_break_.reset();
  for (const BreakEvent& e : breaks_) {
    first_break_ = e;
    break;
  }
  if (phase_ != Phase::kDeposition && scene_.loading.mode != LoadingMode::kNone) {
    world_.mutable_walls().top_mode = configure_loading_walls();
  }
  world_.restore(ws, std::move(bodies));
  apply_phase_solver_params();
  // Grain states: rebuilt from the bodies; random_pf samples come from the bodies (kept in checkpoints).
  grain_states_.clear();
  breakage_rng_ = breakage_stream(scene_.seed);
  breakage_rng_.skip(s.rng_state_draws);
  for (const Body& b : world_.bodies()) {
    GrainState gs = make_grain_state(*b.shape, b.generation, scene_.grain.density);
    gs.pf_sample = b.pf_sample;
    grain_states_.emplace(b.id, std::move(gs));
  }
  // A run stopped by a step or time limit goes on when the scene's limits (an override on resume) allow it.
  if (status_ == RunStatus::kMaxSteps || status_ == RunStatus::kMaxTime) status_ = limit_status();
  // A runaway stays stopped (the split it refused is not made up for); the detail is not in the checkpoint.
  if (status_ == RunStatus::kFragmentLimit)
    stop_detail_ = "breakage.max_fragments reached before the checkpoint this run resumed from (rule \"" +
                   scene_.breakage.rule + "\")";
}

}  // namespace crush
