#include "app/io/run_checks.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <omp.h>

#include "app/io/scene_file.h"
#include "solver/scene/simulation.h"

namespace crush::io {

namespace {

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

[[noreturn]] void refuse(const std::string& source, const std::string& msg) { throw SceneError(source + ": " + msg); }

// The smallest size of a grain of the scene before it is built (m): its smallest extent.
double smallest_grain_size(const Scene& s) {
  const GrainSpec& g = s.grain;
  const double scale = g.size_m * (1.0 - g.size_spread);
  if (g.shape == GrainShape::kCube) return 2.0 * scale;
  return 2.0 * scale * g.half_axes.minCoeff();
}

// Why a stop key that is set cannot trigger ("" when it can, or is not set).
std::string plate_stop_problem(const Scene& s, const char* key, bool offset_reaches) {
  const LoadingSpec& l = s.loading;
  if (l.mode == LoadingMode::kNone) return std::string(key) + " needs a top plate (loading.mode)";
  if (l.rate > 0.0 || offset_reaches) return {};
  return std::string(key) + " needs a moving plate (loading.rate = 0)";
}

void check_dt(const Scene& s, const char* key, double dt, bool loading, const std::string& source) {
  if (!(dt >= kMinDt))
    refuse(source, "key '" + std::string(key) + "' = " + num(dt) + ": must be at least " + num(kMinDt) + " s");
  const double d = smallest_grain_size(s);
  const double limit = kMaxStepFraction * d;
  const double fall = s.container.gravity.norm() * dt * dt;
  const std::string tail = " > " + num(kMaxStepFraction) + " x the smallest grain size (" + num(d) +
                           " m, grain.size_m): the time step is too large for the scene";
  if (!(fall <= limit))
    refuse(source, "key '" + std::string(key) + "' = " + num(dt) + ": a grain falls |container.gravity| dt^2 = " +
                       num(fall) + " m per step" + tail);
  const double v0 = s.grain.initial_velocity.norm() * dt;
  if (!(v0 <= limit))
    refuse(source, "key '" + std::string(key) + "' = " + num(dt) + ": a grain moves |grain.initial_velocity| dt = " +
                       num(v0) + " m per step" + tail);
  if (loading && s.loading.mode == LoadingMode::kDisplacement) {
    const double plate = s.loading.rate * dt;
    if (!(plate <= limit))
      refuse(source, "key '" + std::string(key) + "' = " + num(dt) + ": the plate moves loading.rate dt = " +
                         num(plate) + " m per step" + tail);
  }
}

// The distance from the centroid (the body-frame origin) to its nearest face plane: a ball of that radius
// is inside the grain, so the grain is at least twice as wide in every direction.
double inradius(const ConvexPolyhedron& shape) {
  double r = std::numeric_limits<double>::infinity();
  for (int f = 0; f < shape.face_count(); ++f) r = std::min(r, shape.face_offset(f));
  return r;
}

void flatten(const nlohmann::json& j, const std::string& prefix, std::vector<std::pair<std::string, std::string>>& out) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) flatten(it.value(), prefix.empty() ? it.key() : prefix + "." + it.key(), out);
    return;
  }
  out.emplace_back(prefix, j.dump());
}

}  // namespace

int usable_threads(int requested, std::string& note) {
  const int procs = std::max(1, omp_get_num_procs());
  if (requested <= procs) return requested;
  note = "solver.threads = " + std::to_string(requested) + " is more than the " + std::to_string(procs) +
         " processors here: the contact detection runs on " + std::to_string(procs) + " (results are identical)";
  return procs;
}

void check_scene_runnable(const Scene& s, const std::string& source) {
  // Ranges that the key table's own cannot say (they depend on nothing else, but are physical).
  if (!(s.grain.density <= kMaxDensity))
    refuse(source, "key 'grain.density' = " + num(s.grain.density) + ": must be at most " + num(kMaxDensity) +
                       " kg/m^3 (denser than any solid)");
  check_dt(s, "time.dt", s.time.dt, true, source);
  // A step limit of 0 would still take one step (the loop checks the limit after a step): no run at all.
  if (s.time.max_steps == 0)
    refuse(source, "key 'time.max_steps' = 0: must be at least 1 (or < 0 for no step limit)");
  if (s.deposition.enabled && s.deposition.dt > 0.0) check_dt(s, "deposition.dt", s.deposition.dt, false, source);

  // A stop that can trigger.
  const StopSpec& st = s.stop;
  std::vector<std::string> problems;
  bool can_stop = false;
  if (st.h_m > 0.0) {
    const std::string p = plate_stop_problem(s, "stop.h_m", s.loading.mode == LoadingMode::kForce && s.loading.force_offset_N > 0.0);
    if (p.empty()) can_stop = true;
    else problems.push_back(p);
  }
  if (st.force_N > 0.0) {
    const std::string p =
        plate_stop_problem(s, "stop.force_N", s.loading.mode == LoadingMode::kForce && s.loading.force_offset_N >= st.force_N);
    if (p.empty()) can_stop = true;
    else problems.push_back(p);
  }
  if (st.first_break) {
    if (s.breakage.enabled) can_stop = true;
    else problems.push_back("stop.first_break = true needs breakage.enabled = true");
  }
  if (st.kinetic_energy_J > 0.0) can_stop = true;
  // A limit the scene sets (another value than the default safety limit) is its stop.
  if (s.time.max_steps >= 0 && s.time.max_steps != kDefaultMaxSteps) can_stop = true;
  if (s.time.max_time != kDefaultMaxTime && std::isfinite(s.time.max_time)) can_stop = true;
  if (can_stop) return;
  std::string why;
  for (const std::string& p : problems) why += (why.empty() ? "" : "; ") + p;
  refuse(source, "no stop can trigger (" + (why.empty() ? std::string("no stop is set") : why) +
                     "): set stop.h_m, stop.force_N, stop.first_break, stop.kinetic_energy_J, time.max_steps or "
                     "time.max_time (their defaults, " + std::to_string(kDefaultMaxSteps) + " steps and " +
                     num(kDefaultMaxTime) + " s, are a safety limit, not a stop)");
}

void check_built_geometry(const Simulation& sim, const std::string& source) {
  const World& w = sim.world();
  const WallParams& walls = w.walls();
  const Scene& s = sim.scene();
  double tallest = 0.0;  // the largest lower bound of a grain's height on the plate
  for (const Body& b : w.bodies()) {
    const double r_in = inradius(*b.shape);
    tallest = std::max(tallest, 2.0 * r_in);
    const Vec3& x = b.pose.translation;
    if (walls.cylinder) {
      if (r_in > walls.cylinder_radius)
        refuse(source, "key 'container.cylinder_radius_m' = " + num(walls.cylinder_radius) + ": grain " +
                           std::to_string(b.id) + " is at least " + num(2.0 * r_in) +
                           " m wide in every direction and cannot fit (grain.size_m = " + num(s.grain.size_m) + ")");
      const Vec3 d = x - walls.cylinder_axis_point;
      if (std::hypot(d.x(), d.y()) > walls.cylinder_radius)
        refuse(source, "grain " + std::to_string(b.id) + " is placed outside the cylinder (centre " +
                           num(std::hypot(d.x(), d.y())) + " m from the axis, container.cylinder_radius_m = " +
                           num(walls.cylinder_radius) + "): check grain.positions");
    }
    if (walls.bottom_plate && x.z() < walls.bottom_z)
      refuse(source, "grain " + std::to_string(b.id) + " is placed below the bottom plate (z = " + num(x.z()) +
                         " m): check grain.positions");
  }
  if (s.loading.mode != LoadingMode::kNone && s.loading.h0_m > 0.0 && walls.bottom_plate && s.loading.h0_m <= tallest)
    refuse(source, "key 'loading.h0_m' = " + num(s.loading.h0_m) + ": a grain of this scene is at least " +
                       num(tallest) + " m tall on the bottom plate: the top plate would start inside it");
  if (sim.run_phase() == Phase::kLoading && walls.top_mode != TopPlateMode::kOff) {
    for (const Body& b : w.bodies())
      for (const Vec3& v : b.shape->vertices()) {
        const double z = b.pose.apply(v).z();
        if (z > w.top_z())
          refuse(source, "grain " + std::to_string(b.id) + " reaches z = " + num(z) + " m, above the top plate at " +
                             num(w.top_z()) + " m (loading.h0_m = " + num(s.loading.h0_m) + ")");
      }
  }
}

std::vector<std::string> differing_scene_keys(const Scene& a, const Scene& b) {
  std::vector<std::pair<std::string, std::string>> fa, fb;
  flatten(scene_to_json(a), "", fa);
  flatten(scene_to_json(b), "", fb);
  std::vector<std::string> out;
  for (const auto& [k, v] : fa) {
    const auto it = std::find_if(fb.begin(), fb.end(), [&](const auto& e) { return e.first == k; });
    if (it == fb.end() || it->second != v) out.push_back(k);
  }
  for (const auto& [k, v] : fb)
    if (std::find_if(fa.begin(), fa.end(), [&](const auto& e) { return e.first == k; }) == fa.end()) out.push_back(k);
  return out;
}

}  // namespace crush::io
