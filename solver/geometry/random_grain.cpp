#include "solver/geometry/random_grain.h"

#include <algorithm>
#include <cmath>

namespace crush {

std::vector<Vec3> sample_ellipsoid_surface(Rng& rng, int n, const Vec3& half_axes) {
  std::vector<Vec3> pts;
  if (n <= 0) return pts;
  pts.reserve(static_cast<std::size_t>(n));
  const double a = half_axes.x(), b = half_axes.y(), c = half_axes.z();
  // The map (x, y, z) -> (a x, b y, c z) from the unit sphere stretches the area element at the
  // sphere point u by |grad| = sqrt((b c u_x)^2 + (a c u_y)^2 + (a b u_z)^2). Accepting u with
  // probability stretch / max stretch makes the images uniform by area on the ellipsoid.
  const double bc = b * c, ac = a * c, ab = a * b;
  const double max_stretch = std::max({bc, ac, ab});
  while (static_cast<int>(pts.size()) < n) {
    const Vec3 u = rng.unit_vector();
    const double stretch = std::sqrt(bc * bc * u.x() * u.x() + ac * ac * u.y() * u.y() + ab * ab * u.z() * u.z());
    if (rng.uniform() * max_stretch <= stretch) pts.emplace_back(a * u.x(), b * u.y(), c * u.z());
  }
  return pts;
}

HullResult random_grain(Rng& rng, int n, const Vec3& half_axes) {
  if (n < 4 || !half_axes.allFinite() || !(half_axes.minCoeff() > 0.0)) {
    HullResult r;
    r.status = n < 4 ? GeometryStatus::kTooFewPoints : GeometryStatus::kInvalidInput;
    return r;
  }
  return convex_hull(sample_ellipsoid_surface(rng, n, half_axes));
}

HullResult random_grain(int n, std::uint64_t seed, const Vec3& half_axes) {
  Rng rng(seed);
  return random_grain(rng, n, half_axes);
}

}  // namespace crush
