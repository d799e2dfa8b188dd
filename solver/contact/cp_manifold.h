// Internal: the contact manifold of a pair given its common plane (normal n from A to B, gap g), in
// A's frame. The support features of A along n and of B along -n (vertices within the manifold
// tolerance of the extreme) decide the type:
//  - both an edge (2 vertices each): edge-edge, one point at the closest points of the two edges
//    (two if the edges are parallel: the ends of their common stretch);
//  - neither side has 3 or more (vertex-vertex, vertex-edge, only for separated pairs): one point;
//  - otherwise a face is involved: the reference face (of A or B, the face at the support most
//    (anti)parallel to n) and the incident face (of the other body, the one at its support most
//    anti-parallel to the reference face's normal); the incident polygon is clipped against the
//    reference face's side planes (Sutherland-Hodgman) and the clipped points whose gap (along n, to
//    the reference plane) is at most max(g, 0) + tolerance are kept. So near-parallel faces give an
//    area-like manifold: every point of the incident face that penetrates.
// Each point sits midway between the two surfaces along n and carries its own gap.
#pragma once

#include "solver/contact/contact_types.h"
#include "solver/contact/cp_pair.h"

namespace crush::cp {

struct ManifoldPoint {
  Vec3 x;   // A frame
  double gap;
};

struct Manifold {
  ContactType type = ContactType::kNone;
  int count = 0;
  ManifoldPoint pts[kMaxContactPoints];
};

// The faces at the two support vertices, kept between queries of a pair. Reused only after a sound
// check: on a closed polyhedral surface exactly deg(v) faces meet at v, so deg(v) distinct faces that
// each contain v are all of them. Anything else (another pair's data, a changed support) is recomputed.
struct FaceHint {
  static constexpr int kMax = 12;
  int vertex = -1;
  int count = 0;
  int face[kMax] = {};
};

// tolerance: a length (manifold_tolerance * s). hint_a / hint_b may be null.
Manifold build_manifold(const Pair& pair, const Vec3& n, double gap, double tolerance, FaceHint* hint_a = nullptr,
                        FaceHint* hint_b = nullptr);

}  // namespace crush::cp
