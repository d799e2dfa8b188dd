// The phases a scene's run goes through: the pour (deposition under gravity), then the loading by the top
// plate; kDone once a stop criterion holds (Simulation::phase()).
#pragma once

#include <cstdint>

namespace crush {

enum class Phase : std::uint8_t { kDeposition = 0, kLoading, kDone };
const char* to_string(Phase p);

}  // namespace crush
