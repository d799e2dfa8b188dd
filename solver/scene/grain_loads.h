// The contact loads each grain's stress (Eq. (2)) is built from: for every contact with a compressive
// impulse, its impulse on each grain and the lever arm l_c the stress multiplies it by.
//
// The paper calls l_c "the branch vector of the two particles forming the contact". kContact (the
// default) reads it as the contact vector x_contact - x_centre: the exact mean stress of a rigid grain in
// equilibrium, defined at walls too (docs/model.md, "Lever arm"). kBranch takes the paper's words literally: for a
// grain-grain contact the centre-to-centre vector x_other - x_self, for a wall contact the vector to
// the grain's mirror image, 2 (x_contact - x_centre). For equal grains it roughly doubles the stress, so
// grains break at about half the load; kept to measure the reading.
#pragma once

#include <vector>

#include "solver/breakage/grain_stress.h"
#include "solver/dynamics/world.h"
#include "solver/scene/scene.h"

namespace crush {

// One list per body (world.bodies() order). Each entry's point is x_centre + l_c, so that
// grain_stress_from_impulses(entry list, dt, x_centre, V) gives Eq. (2) with the chosen lever.
// Contacts with a non-positive normal impulse carry no load and are skipped.
std::vector<std::vector<ContactImpulse>> grain_loads(const World& world, StressLever lever);

}  // namespace crush
