// Whether the grains are still inside the container: a grain wholly outside the cylinder or wholly below
// the bottom plate has left it (a time step too large for the scene, or a non-physical parameter), and a
// run that goes on with it measures nothing. Simulation::check_stop stops such a run with
// RunStatus::kGrainOutside; `run` names the grain from describe_grain_outside. No I/O.
#pragma once

#include <string>

#include "solver/dynamics/world.h"

namespace crush {

// The index (into world.bodies()) of the first grain wholly outside the enabled cylinder or wholly below
// the enabled bottom plate, or -1 when every grain is (at least partly) inside.
int first_grain_outside(const World& world);

// One line naming that grain, where it is and the wall it left; empty when first_grain_outside is -1.
std::string describe_grain_outside(const World& world);

}  // namespace crush
