#include "solver/scene/grain_loads.h"

namespace crush {

std::vector<std::vector<ContactImpulse>> grain_loads(const World& world, StressLever lever) {
  const auto& bodies = world.bodies();
  std::vector<std::vector<ContactImpulse>> loads(bodies.size());
  const bool branch = lever == StressLever::kBranch;
  for (const Contact& c : world.contacts()) {
    if (!(c.impulse.x() > 0.0)) continue;
    const Vec3 p = c.impulse_world();  // on body b; -p on body a
    const Vec3& xb = bodies[static_cast<std::size_t>(c.b)].pose.translation;
    if (is_wall(c.a)) {
      loads[static_cast<std::size_t>(c.b)].push_back({branch ? Vec3(xb + 2.0 * (c.point - xb)) : c.point, p});
      continue;
    }
    const Vec3& xa = bodies[static_cast<std::size_t>(c.a)].pose.translation;
    loads[static_cast<std::size_t>(c.b)].push_back({branch ? xa : c.point, p});
    loads[static_cast<std::size_t>(c.a)].push_back({branch ? xb : c.point, -p});
  }
  return loads;
}

}  // namespace crush
