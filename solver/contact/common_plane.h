// Narrow phase by the Common Plane method (Cundall 1988; Fast Common Plane, Nezami et al. 2004):
// the plane that maximises the separation of two convex polyhedra. Its normal is the contact normal,
// its separation the signed gap (the exact distance when apart, minus the minimum translation
// distance when overlapping), and the features of both bodies nearest to it give the contact points:
// one (point contact), two (line) or the clipped overlap polygon (area).
//
// How (solver/contact/cp_*.{h,cpp}): everything in A's body frame (one cancellation of the world
// translations). GJK on the Minkowski difference M = B - A gives the exact distance of separated pairs
// (it stops when the support point is already in its simplex). Overlapping or touching pairs go to EPA
// from GJK's simplex: the closest face of the inner polytope is a lower bound of the depth and the
// support value along its normal an upper bound, so EPA stops on a certificate (bracket below
// contact_tol::kEpaStop * s). Warm: EPA continues from the cached polytope re-evaluated at the new poses
// (accepted only if still convex, so the bound argument holds); separated pairs restart GJK from the
// cached simplex. If any fast step reports failure, an exhaustive separating-axis test / feature-pair
// distance answers (exact, slow). The manifold is described in cp_manifold.h.

#pragma once

#include <array>
#include <cstdint>

#include "solver/common/types.h"
#include "solver/contact/contact_tolerances.h"
#include "solver/contact/contact_types.h"
#include "solver/geometry/polyhedron.h"

namespace crush {

struct CommonPlaneOptions {
  // Build the contact manifold (points); false gives normal and gap only.
  bool manifold = true;
  // Use and refresh the per-pair cache (the previous step's plane).
  bool warm_start = true;
  // Stop tolerance of the penetration search (EPA): it stops when the depth is bracketed to within
  // tolerance * s (s = the larger circumscribed radius about the body origins). Unit: fraction of s.
  // The default is the certificate constant contact_tol::kEpaStop (exact to rounding); larger values trade
  // accuracy for fewer iterations (the speed-accuracy chart of `crushbench contact-check --knobs`).
  double tolerance = contact_tol::kEpaStop;
  // Stop tolerance of the distance search (GJK) for separated pairs: it stops when the duality gap bounds
  // the distance error by gjk_tolerance * distance (or by contact_tol::kGjkAbsolute * s). Unit: ratio.
  // Default contact_tol::kGjkRelative. On polytopes GJK usually stops earlier, exactly.
  double gjk_tolerance = contact_tol::kGjkRelative;
  // Cap on GJK and on EPA iterations each; reaching it sends the query to the exhaustive fallback.
  int max_iterations = 64;
  // Features within this fraction of the size of the plane join the manifold (face-face -> area).
  // The size is s = the larger circumscribed radius of the two bodies about their body origins. Clipped
  // points are kept while their gap is at most max(gap, 0) + manifold_tolerance * s.
  double manifold_tolerance = 1e-6;
};

// What the last query left in a CommonPlaneCache. The values are stored in checkpoints (app/io/checkpoint.cpp):
// keep them.
enum class CommonPlaneFeature : std::int32_t {
  kNone = 0,               // nothing kept: the next query runs cold
  kSeparated = 1,          // separated: GJK's simplex kept
  kOverlapping = 2,        // overlapping: EPA's polytope kept
  kPolytopeTooLarge = 3,   // overlapping, but the polytope was too large to keep: the next query runs cold
};
// The largest value (checks of stored codes).
inline constexpr CommonPlaneFeature kLastCommonPlaneFeature = CommonPlaneFeature::kPolytopeTooLarge;

// What a pair keeps between steps: the last common plane in A's body frame and the features that
// defined it. Plain data; zero-initialised (or default-constructed) means "cold".
//
// Besides the plane, it keeps what makes a warm query cheap and still certified:
//  - separated pairs: GJK's final simplex (vertex index pairs), from which GJK restarts;
//  - overlapping pairs: EPA's final polytope (index pairs and triangles). After a small motion it is
//    re-evaluated at the new poses; if still convex, it is an inner polytope of the Minkowski
//    difference again, and EPA continues from it: usually one support query certifies the answer.
// About 0.85 kB per pair (sizeof). feature_kind says which of the two is kept.
struct CommonPlaneCache {
  static constexpr int kMaxPolytopeVertices = 40;
  static constexpr int kMaxPolytopeFaces = 2 * kMaxPolytopeVertices - 4;

  bool valid = false;
  Vec3 normal_in_a = Vec3::UnitZ();   // last normal, in A's body frame
  std::int32_t feature_a = -1;        // last support vertex of A (hill-climbing start)
  std::int32_t feature_b = -1;        // last support vertex of B
  CommonPlaneFeature feature_kind = CommonPlaneFeature::kNone;

  std::int32_t simplex_count = 0;
  std::array<std::int32_t, 4> simplex_a{};
  std::array<std::int32_t, 4> simplex_b{};

  std::int32_t polytope_vertices = 0;
  std::int32_t polytope_faces = 0;
  std::array<std::int16_t, kMaxPolytopeVertices> polytope_a{};
  std::array<std::int16_t, kMaxPolytopeVertices> polytope_b{};
  // Per face: vertices (3), neighbours (3), and the neighbour's edge index (2 bits each, packed).
  std::array<std::array<std::uint8_t, 7>, kMaxPolytopeFaces> polytope_face{};

  // Manifold: the faces meeting at the last support vertex of A and of B (reused after a sound check).
  static constexpr int kMaxVertexFaces = 12;
  std::int32_t manifold_vertex_a = -1;
  std::int32_t manifold_vertex_b = -1;
  std::int32_t manifold_faces_a_count = 0;
  std::int32_t manifold_faces_b_count = 0;
  std::array<std::int16_t, kMaxVertexFaces> manifold_faces_a{};
  std::array<std::int16_t, kMaxVertexFaces> manifold_faces_b{};
};

// Per-query diagnostics (optional): which path answered.
enum class CommonPlanePath : std::uint8_t {
  kNone = 0,
  kGjk,            // separated: GJK distance
  kGjkEpa,         // overlapping / touching: GJK then EPA from its simplex
  kWarmEpa,        // overlapping: EPA continued from the cached polytope
  kWarmGjk,        // separated: GJK from the cached simplex
  kFallbackSat,    // the fast path reported failure: exhaustive separating axes (exact, slow)
  kFallbackDistance,   // ... and exhaustive feature-pair distance
  kWarmFace,       // overlapping: the cached closest face and apex certified the answer (one support query)
};
const char* to_string(CommonPlanePath p);

struct CommonPlaneStats {
  CommonPlanePath path = CommonPlanePath::kNone;
  int support_calls = 0;
  int gjk_iterations = 0;
  int epa_iterations = 0;
};

// Shapes are given in their body frames with their poses (as a simulation holds them).
ContactResult common_plane_contact(const ConvexPolyhedron& a, const Pose& pose_a, const ConvexPolyhedron& b,
                                   const Pose& pose_b, const CommonPlaneOptions& options = {},
                                   CommonPlaneCache* cache = nullptr);

// The same, reporting which path answered (tests, benchmarks). stats may be null.
ContactResult common_plane_contact_with_stats(const ConvexPolyhedron& a, const Pose& pose_a,
                                              const ConvexPolyhedron& b, const Pose& pose_b,
                                              const CommonPlaneOptions& options, CommonPlaneCache* cache,
                                              CommonPlaneStats* stats);

}  // namespace crush
