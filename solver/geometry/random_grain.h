// Random grains as in the paper (Sec. II A): N vertices uniform by area on an ellipsoid, then the hull.
#pragma once

#include <cstdint>
#include <vector>

#include "solver/common/rng.h"
#include "solver/common/types.h"
#include "solver/geometry/hull.h"

namespace crush {

// n points distributed uniformly by surface area on the ellipsoid x^2/a^2 + y^2/b^2 + z^2/c^2 = 1.
// A uniform direction on the unit sphere, mapped to (a x, b y, c z), is kept with probability
// (local area stretch) / (largest stretch), the exact acceptance ratio for area-uniform sampling.
std::vector<Vec3> sample_ellipsoid_surface(Rng& rng, int n, const Vec3& half_axes);

// The hull of n area-uniform ellipsoid points drawn from Rng(seed). If the hull has fewer vertices than
// points (a point fell inside), that is the hull; status names any degenerate outcome.
HullResult random_grain(int n, std::uint64_t seed, const Vec3& half_axes);
HullResult random_grain(Rng& rng, int n, const Vec3& half_axes);

}  // namespace crush
