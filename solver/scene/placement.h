// Where a scene's grains start: each grain is oriented (grain.random_orientation: a uniform rotation of a
// random_hull grain) and placed (grain.positions first, then grain.placement), in order, every draw from
// the stream that drew the shapes, so that a scene and its seed give the same start on every machine.
//
//   centre / explicit  on the axis, the lowest vertex kCentreDropGap d above the top of the grains placed
//                      so far (the bottom plate, z = 0, for the first): each drops a little onto the last.
//   stack              on the axis, the lowest vertex on that top: a touching column (verification).
//   random             uniform in a column of the cylinder (at most kRandomAttempts draws per grain), the
//                      bounding spheres apart; the column starts kRandomColumnStart bounding radii high, or
//                      kRandomColumnAbove radii above the last grain placed, and grows by one radius every
//                      kRandomGrowEvery failed draws, so that a full column makes room upward.
#pragma once

#include <cstddef>
#include <utility>
#include <vector>

#include "solver/common/rng.h"
#include "solver/dynamics/body.h"
#include "solver/dynamics/world.h"
#include "solver/geometry/polyhedron.h"
#include "solver/scene/build_status.h"
#include "solver/scene/scene.h"

namespace crush {

// Gap between a centred grain's lowest vertex and the top below it. Unit: fraction of the grain's d.
inline constexpr double kCentreDropGap = 0.02;
// Random placement: draws per grain before the placement fails.
inline constexpr int kRandomAttempts = 20000;
// Random placement: failed draws after which the column grows by one bounding radius.
inline constexpr int kRandomGrowEvery = 200;
// Random placement: the column's starting height, and its height above the last grain placed. Unit:
// bounding radii of the grain being placed.
inline constexpr double kRandomColumnStart = 4.0;
inline constexpr double kRandomColumnAbove = 2.0;
// The radius the random placement draws in without a cylinder (no bound). Unit: m.
inline constexpr double kUnboundedRadius = 1e300;

// The placement of one grain after another.
class GrainPlacer {
 public:
  explicit GrainPlacer(const Scene& scene);

  struct Placed : BuildOutcome {
    Vec3 centre = Vec3::Zero();
  };
  // The centre of grain `index` (`body` oriented, its pose's translation ignored), its random draws from
  // `rng`. On success the grain counts as placed: the next ones go above or beside it.
  Placed place(std::size_t index, const Body& body, Rng& rng);

 private:
  Vec3 on_axis(const Body& body, double gap) const;
  Placed random(std::size_t index, const Body& body, Rng& rng) const;
  void record(const Body& body, const Vec3& centre);

  const Scene& scene_;
  double radius_;                 // the cylinder's, or kUnboundedRadius
  double top_ = 0.0;              // highest vertex of the grains placed so far (the bottom plate: z = 0)
  std::vector<std::pair<Vec3, double>> placed_;  // centre and bounding radius of each grain placed
};

// Orients and places every shape (index order) and adds the grains to `world` with grain.density and
// grain.initial_velocity. kBadGrain for a shape without volume, kPlacementFailed when a random placement
// finds no room.
BuildOutcome place_grains(const Scene& scene, const std::vector<ConvexPolyhedron>& shapes, Rng& rng, World& world);

}  // namespace crush
