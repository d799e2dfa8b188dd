// Helpers for the verification scenes: build a Simulation and step it.
#pragma once

#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "app/io/scene_file.h"
#include "solver/scene/simulation.h"

namespace crush::test {

inline std::unique_ptr<Simulation> build_or_fail(const Scene& scene) {
  BuildResult built = Simulation::build(scene);
  EXPECT_EQ(built.status, BuildStatus::kOk) << built.message;
  return std::move(built.simulation);
}

// The scene file data/scenes/verify/<name>.toml, resolved as `crushbench run` resolves it.
inline Scene verify_scene(const std::string& name) {
  return io::resolve_scene(std::string(CRUSHBENCH_SOURCE_DIR) + "/data/scenes/verify/" + name + ".toml", {}, nullptr);
}

// A cube of half-edge h at rest on the plate (placement kStack puts it exactly on the plate), friction mu,
// no deposition, no top plate, brute-force pairs.
inline Scene cube_scene(int count, double h = 0.0125, double mu = 0.3) {
  Scene s;
  s.name = "cubes";
  s.grain.shape = GrainShape::kCube;
  s.grain.size_m = h;
  s.grain.count = count;
  s.grain.placement = Placement::kStack;
  s.grain.random_orientation = false;
  s.container.cylinder = false;
  s.deposition.enabled = false;
  s.solver.friction = mu;
  s.solver.brute_force_pairs = true;
  s.solver.gs_tolerance = 1e-12;
  s.solver.gs_max_iterations = 5000;
  s.time.dt = 5e-5;
  return s;
}

}  // namespace crush::test
