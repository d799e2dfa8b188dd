#include "solver/common/rng.h"

#include <cmath>
#include <limits>

namespace crush {

std::uint64_t Rng::below(std::uint64_t n) {
  const std::uint64_t limit = std::numeric_limits<std::uint64_t>::max() - std::numeric_limits<std::uint64_t>::max() % n;
  std::uint64_t x;
  do {
    x = next_u64();
  } while (x >= limit);
  return x % n;
}

Vec3 Rng::unit_vector() {
  for (;;) {
    const double x1 = uniform(-1.0, 1.0);
    const double x2 = uniform(-1.0, 1.0);
    const double s = x1 * x1 + x2 * x2;
    if (s >= 1.0 || s == 0.0) continue;
    const double root = 2.0 * std::sqrt(1.0 - s);
    return {x1 * root, x2 * root, 1.0 - 2.0 * s};
  }
}

Quat Rng::rotation() {
  // Marsaglia (1972): two points uniform in the unit disc give a uniform point on S^3.
  double x1, x2, s1, x3, x4, s2;
  do {
    x1 = uniform(-1.0, 1.0);
    x2 = uniform(-1.0, 1.0);
    s1 = x1 * x1 + x2 * x2;
  } while (s1 >= 1.0 || s1 == 0.0);
  do {
    x3 = uniform(-1.0, 1.0);
    x4 = uniform(-1.0, 1.0);
    s2 = x3 * x3 + x4 * x4;
  } while (s2 >= 1.0 || s2 == 0.0);
  const double f = std::sqrt((1.0 - s1) / s2);
  Quat q(x1, x2, x3 * f, x4 * f);  // (w, x, y, z)
  q.normalize();
  return q;
}

double Rng::normal() {
  for (;;) {
    const double u = uniform(-1.0, 1.0);
    const double v = uniform(-1.0, 1.0);
    const double s = u * u + v * v;
    if (s >= 1.0 || s == 0.0) continue;
    return u * std::sqrt(-2.0 * std::log(s) / s);
  }
}

}  // namespace crush
