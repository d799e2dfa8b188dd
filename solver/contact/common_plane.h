// Narrow phase by the Common Plane method (Cundall 1988; Fast Common Plane, Nezami et al. 2004):
// the plane that maximises the separation of two convex polyhedra. Its normal is the contact normal,
// its separation the signed gap (the exact distance when apart, minus the minimum translation
// distance when overlapping), and the features of both bodies nearest to it give the contact points:
// one (point contact), two (line) or the clipped overlap polygon (area).
#pragma once

#include <cstdint>

#include "solver/common/types.h"
#include "solver/contact/contact_types.h"
#include "solver/geometry/polyhedron.h"

namespace crush {

struct CommonPlaneOptions {
  // Build the contact manifold (points); false gives normal and gap only.
  bool manifold = true;
  // Use and refresh the per-pair cache (the previous step's plane).
  bool warm_start = true;
  // Relative accuracy of the plane search, as a fraction of the smaller body's size.
  double tolerance = 1e-12;
  int max_iterations = 64;
  // Features within this fraction of the size of the plane join the manifold (face-face -> area).
  double manifold_tolerance = 1e-6;
};

// What a pair keeps between steps: the last common plane in B's body frame and the features that
// defined it. Plain data; zero-initialised means "cold".
struct CommonPlaneCache {
  bool valid = false;
  Vec3 normal_in_a = Vec3::UnitZ();   // last normal, in A's body frame
  std::int32_t feature_a = -1;
  std::int32_t feature_b = -1;
  std::int32_t feature_kind = 0;
};

// Shapes are given in their body frames with their poses (as a simulation holds them).
ContactResult common_plane_contact(const ConvexPolyhedron& a, const Pose& pose_a, const ConvexPolyhedron& b,
                                   const Pose& pose_b, const CommonPlaneOptions& options = {},
                                   CommonPlaneCache* cache = nullptr);

}  // namespace crush
