#include "solver/scene/containment.h"

#include <cmath>
#include <cstdio>

namespace crush {

namespace {

// How the grain at `b` left the container: 1 the cylinder, 2 the bottom plate, 0 it has not.
int outside(const World& world, const Body& b) {
  const WallParams& w = world.walls();
  const Vec3& x = b.pose.translation;
  if (!std::isfinite(x.x()) || !std::isfinite(x.y()) || !std::isfinite(x.z())) return 0;  // non_finite_state's case
  if (w.cylinder) {
    const Vec3 d = x - w.cylinder_axis_point;
    if (std::hypot(d.x(), d.y()) - b.radius > w.cylinder_radius) return 1;
  }
  if (w.bottom_plate && x.z() + b.radius < w.bottom_z) return 2;
  return 0;
}

}  // namespace

int first_grain_outside(const World& world) {
  const std::vector<Body>& bodies = world.bodies();
  for (std::size_t i = 0; i < bodies.size(); ++i)
    if (outside(world, bodies[i]) != 0) return static_cast<int>(i);
  return -1;
}

std::string describe_grain_outside(const World& world) {
  const int i = first_grain_outside(world);
  if (i < 0) return {};
  const Body& b = world.bodies()[static_cast<std::size_t>(i)];
  const Vec3& x = b.pose.translation;
  const WallParams& w = world.walls();
  char buf[320];
  if (outside(world, b) == 1)
    std::snprintf(buf, sizeof buf,
                  "grain %lld (bounding radius %.4g m) left the cylinder at step %lld: its centre is %.4g m from the "
                  "axis, container.cylinder_radius_m = %.4g",
                  static_cast<long long>(b.id), b.radius, static_cast<long long>(world.step_count()),
                  std::hypot(x.x() - w.cylinder_axis_point.x(), x.y() - w.cylinder_axis_point.y()), w.cylinder_radius);
  else
    std::snprintf(buf, sizeof buf,
                  "grain %lld (bounding radius %.4g m) fell through the bottom plate at step %lld: its centre is at "
                  "z = %.4g m, the plate at %.4g m",
                  static_cast<long long>(b.id), b.radius, static_cast<long long>(world.step_count()), x.z(), w.bottom_z);
  return buf;
}

}  // namespace crush
