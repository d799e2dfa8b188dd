// The smallest sphere that encloses a point set (Welzl's recursion, unrolled into nested loops over the
// support set). The paper's grain diameter d is "the diameter of the circumscribed sphere of each
// polyhedron": for a hull of points on a generating sphere that is the generating sphere itself, which
// 2 max |v - centroid| overestimates (by ~15% at 10 random vertices, because the centroid is off the
// sphere's centre).
//
// Deterministic: the points are visited in the given order (no shuffling), so the same input gives the
// same bits. The worst case is O(n^4) for adversarial orders; grains have tens of vertices.
#pragma once

#include <vector>

#include "solver/common/types.h"

namespace crush {

enum class EnclosingSphereStatus {
  kOk,
  kEmpty,           // no points
  kNonFiniteInput,  // a coordinate is NaN or infinite
};

const char* to_string(EnclosingSphereStatus s);

struct EnclosingSphere {
  EnclosingSphereStatus status = EnclosingSphereStatus::kOk;
  Vec3 centre = Vec3::Zero();
  double radius = 0.0;  // 0 for a single point (or all points equal); 0 and centre 0 unless kOk
};

// Every point lies within radius (1 + tol::kEnclosingSphereSlack) of the centre, up to the extent-relative
// slack, and no smaller sphere does this (up to the same slack).
EnclosingSphere smallest_enclosing_sphere(const std::vector<Vec3>& points);

// The paper's d: 2 x the smallest enclosing sphere's radius, or `fallback` when there is none (empty or
// non-finite points, which a valid polyhedron never has).
double circumscribed_diameter(const std::vector<Vec3>& points, double fallback);

}  // namespace crush
