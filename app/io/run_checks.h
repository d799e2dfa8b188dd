// Checks that a scene can run to a meaningful end, before it runs (`crushbench run`, `ensemble`): one line
// naming the keys, thrown as SceneError (exit code 2), nothing written. What each check refuses, and why:
//
//   check_scene_runnable (the resolved scene, before the build):
//   - no stop that can trigger: none of stop.h_m / stop.force_N (with a plate that moves: loading.rate > 0,
//     or under force control an offset that reaches it), stop.first_break (with breakage.enabled),
//     stop.kinetic_energy_J, or a limit the scene sets (time.max_steps >= 0 or a finite time.max_time, at
//     another value than its default). The defaults (kDefaultMaxSteps, kDefaultMaxTime) stop every run, but
//     they are a safety net (hours to days of a scene that measures nothing), not a scene's end;
//   - time.dt (and deposition.dt when set) below kMinDt (denormal or absurd), or too large for the scene's
//     time scales: a grain falling from rest moves g dt^2 per step, a plate rate dt, a grain its initial
//     speed times dt; each must be at most kMaxStepFraction of the smallest grain size;
//   - grain.density above kMaxDensity (denser than any solid: the masses and impulses overflow).
//
//   check_built_geometry (the built simulation, before the first step):
//   - a grain that cannot fit in the cylinder in any orientation (its smallest width, over its face normals,
//     above the diameter), or whose centre was placed outside the cylinder or below the bottom plate;
//   - loading.h0_m at or below the height of a grain resting on its flattest face (the plate would start
//     inside the grain), or, when loading starts at once (deposition off), a grain above the top plate.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "solver/scene/scene.h"

namespace crush {
class Simulation;
}

namespace crush::io {

inline constexpr std::int64_t kDefaultMaxSteps = 20'000'000;  // = Scene{}.time.max_steps
inline constexpr double kDefaultMaxTime = 1e9;                 // = Scene{}.time.max_time. Unit: s
inline constexpr double kMinDt = 1e-9;                         // Unit: s
inline constexpr double kMaxStepFraction = 0.01;               // of the smallest grain size, per step
inline constexpr double kMaxDensity = 1e5;                     // Unit: kg/m^3 (osmium: 22 590)

// solver.threads above the processors of this machine (omp_get_num_procs) are clamped to them: the
// results are identical for any count, and libgomp's waiting threads, oversubscribed, made 1000 threads on
// 2 processors hundreds of times slower. Returns the count to use and, when it differs, a one-line note.
int usable_threads(int requested, std::string& note);

void check_scene_runnable(const Scene& scene, const std::string& source);
void check_built_geometry(const Simulation& sim, const std::string& source);

// The dotted keys whose values differ between two scenes (scene_to_json's leaves), in table order.
std::vector<std::string> differing_scene_keys(const Scene& a, const Scene& b);

}  // namespace crush::io
