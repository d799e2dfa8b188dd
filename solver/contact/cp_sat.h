// Internal: the slow exact fallbacks, used only when GJK or EPA report a failure (capacity, a broken
// horizon on near-coplanar faces, the iteration cap). Exhaustive and simple, so that a failure of the
// fast path costs time, never accuracy.
#pragma once

#include "solver/contact/cp_pair.h"

namespace crush::cp {

struct PlaneResult {
  Vec3 normal = Vec3::UnitZ();   // A frame, from A to B
  double gap = 0.0;
};

// Separation of the plane with normal n (A frame): min over B of n . b minus max over A of n . a.
double plane_separation(const Pair& pair, const Vec3& n);

// Maximum separation over all face normals of A and B and all edge pairs that form a face of the
// Minkowski difference (Gauss-map arc test). Equals the common plane's gap when the pair overlaps or
// touches (for separated pairs it is a lower bound of the distance).
PlaneResult sat_exhaustive(const Pair& pair);

// Exact Euclidean distance by enumerating vertex-face and edge-edge feature pairs (separated pairs).
PlaneResult distance_exhaustive(const Pair& pair);

}  // namespace crush::cp
