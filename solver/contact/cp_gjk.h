// Internal: GJK distance between A and B (Gilbert, Johnson, Keerthi 1988) on M = B - A, with the
// closest-point sub-problems solved by Voronoi-region tests (Ericson, Real-Time Collision Detection,
// 5.1.5). On polytopes GJK ends when the support point is already in the simplex: the closest point
// of the reduced simplex is then the exact closest point of M (up to rounding).
#pragma once

#include "solver/contact/cp_pair.h"

namespace crush::cp {

enum class GjkOutcome : std::uint8_t {
  kSeparated,     // v is the closest point of M to the origin, |v| > touching tolerance
  kTouching,      // |v| at or below the touching tolerance: origin on (or within rounding of) M's boundary
  kOverlap,       // the simplex (4 points) contains the origin
  kNotConverged,  // iteration cap
};

struct Simplex {
  MPoint pts[4];
  int count = 0;
};

struct GjkResult {
  GjkOutcome outcome = GjkOutcome::kNotConverged;
  Vec3 v = Vec3::Zero();   // closest point of M (A frame)
  Simplex simplex;         // reduced simplex supporting v (4 points when kOverlap)
  int iterations = 0;
};

// start: an initial simplex (may be empty: then a cold start from the centres' offset).
GjkResult gjk_distance(Pair& pair, const Simplex& start, int max_iterations);

}  // namespace crush::cp
