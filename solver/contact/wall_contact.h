// Grain-wall contacts: a grain against a plane (the plates) and against the inside of a vertical
// cylinder (the container). Same ContactResult as the grain-grain narrow phase; the normal points from
// the wall into the domain (towards the grain), gaps are negative when a vertex is beyond the wall.
#pragma once

#include "solver/common/types.h"
#include "solver/contact/contact_types.h"
#include "solver/geometry/polyhedron.h"

namespace crush {

// A plane wall: the points x with normal . (x - point) = 0; the domain (the grains' side) is where
// normal . (x - point) > 0. normal need not be unit (it is normalised; zero -> kInvalidInput).
struct PlaneWall {
  Vec3 point = Vec3::Zero();
  Vec3 normal = Vec3::UnitZ();
};

// The inside of a cylinder of radius `radius` whose axis is the vertical line through axis_point
// (direction +z). The domain is the inside (radial distance < radius).
struct CylinderWall {
  Vec3 axis_point = Vec3::Zero();
  double radius = 1.0;
};

struct WallContactOptions {
  // Vertices whose gap to the wall is below `margin` (a length, >= 0) are reported too, with their
  // positive gap: the NSCD solver needs contacts whose predicted gap may close within the step.
  double margin = 0.0;
  // Vertices within manifold_tolerance * (circumscribed radius of the grain about its pose origin) of the
  // deepest vertex's gap form the manifold; their count gives point (1), line (2) or area (>= 3).
  double manifold_tolerance = 1e-6;
};

// Grain (body frame + pose) against a plane. Normal: the wall normal. gap: the smallest vertex gap.
// Points: every vertex whose gap is at most `margin` (at most kMaxContactPoints: beyond that the deepest
// and then the farthest-spread are kept, deterministically), each midway between the vertex and the
// wall, with its own gap. Type: by the number of vertices within the manifold tolerance of the deepest
// (1 point, 2 line, 3 or more area). No vertex within margin: status kOk, type kNone, gap = smallest
// vertex gap, no points. A non-finite pose, wall or margin, or a zero normal: kInvalidInput.
ContactResult plane_wall_contact(const ConvexPolyhedron& grain, const Pose& pose, const PlaneWall& wall,
                                 const WallContactOptions& options = {});

// Grain against the inside of a vertical cylinder. Per vertex: gap = R - radial distance, normal radial
// inward (from the wall towards the axis). The result's normal is the one at the deepest vertex; each
// point carries its own exact radial gap and sits midway between the vertex and the wall along its own
// radial line. (ContactResult holds one normal: points far around the circumference from the deepest
// one have a radial direction that differs from it by their angle about the axis, at most ~ d / R.)
// Radius not positive or non-finite: kInvalidInput; the deepest vertex on the axis: kDegenerate.
ContactResult cylinder_wall_contact(const ConvexPolyhedron& grain, const Pose& pose, const CylinderWall& wall,
                                    const WallContactOptions& options = {});

}  // namespace crush
