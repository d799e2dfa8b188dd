#include "solver/scene/placement.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace crush {
namespace {

double lowest_z(const ConvexPolyhedron& p, const Pose& pose) {
  double z = std::numeric_limits<double>::infinity();
  for (const Vec3& v : p.vertices()) z = std::min(z, pose.apply(v).z());
  return z;
}

}  // namespace

GrainPlacer::GrainPlacer(const Scene& scene)
    : scene_(scene), radius_(scene.container.cylinder ? scene.container.cylinder_radius_m : kUnboundedRadius) {}

Vec3 GrainPlacer::on_axis(const Body& body, double gap) const {
  const double below = -lowest_z(*body.shape, Pose{body.pose.rotation, Vec3::Zero()});
  return Vec3(0, 0, top_ + below + gap);
}

GrainPlacer::Placed GrainPlacer::random(std::size_t index, const Body& body, Rng& rng) const {
  const double r = body.radius;
  Placed out;
  bool ok = false;
  const double start = kRandomColumnStart * r;
  double height = std::max(start, placed_.empty() ? start : placed_.back().first.z() + kRandomColumnAbove * r);
  for (int attempt = 0; attempt < kRandomAttempts && !ok; ++attempt) {
    if (attempt % kRandomGrowEvery == kRandomGrowEvery - 1) height += r;
    const double rr = (radius_ - r) * std::sqrt(rng.uniform());
    const Vec3 dir = rng.unit_vector();
    const double len = std::hypot(dir.x(), dir.y());
    const double cx = len > 0 ? rr * dir.x() / len : 0.0, cy = len > 0 ? rr * dir.y() / len : 0.0;
    out.centre = Vec3(cx, cy, r + rng.uniform() * height);
    ok = true;
    for (const auto& [c, cr] : placed_)
      if ((c - out.centre).squaredNorm() < (cr + r) * (cr + r)) {
        ok = false;
        break;
      }
  }
  if (!ok || radius_ - r <= 0.0) {
    out.status = BuildStatus::kPlacementFailed;
    out.message = "could not place grain " + std::to_string(index) + " without overlap";
  }
  return out;
}

void GrainPlacer::record(const Body& body, const Vec3& centre) {
  const Pose pose{body.pose.rotation, centre};
  double top = -std::numeric_limits<double>::infinity();
  for (const Vec3& v : body.shape->vertices()) top = std::max(top, pose.apply(v).z());
  top_ = std::max(top_, top);
  placed_.emplace_back(centre, body.radius);
}

GrainPlacer::Placed GrainPlacer::place(std::size_t index, const Body& body, Rng& rng) {
  Placed out;
  if (index < scene_.grain.positions.size()) {
    out.centre = scene_.grain.positions[index];
  } else {
    switch (scene_.grain.placement) {
      case Placement::kCentre:
      case Placement::kExplicit: out.centre = on_axis(body, kCentreDropGap * body.diameter); break;
      case Placement::kStack: out.centre = on_axis(body, 0.0); break;
      case Placement::kRandom: out = random(index, body, rng); break;
    }
  }
  if (out.ok()) record(body, out.centre);
  return out;
}

BuildOutcome place_grains(const Scene& scene, const std::vector<ConvexPolyhedron>& shapes, Rng& rng, World& world) {
  GrainPlacer placer(scene);
  const bool turn = scene.grain.random_orientation && scene.grain.shape == GrainShape::kRandomHull;
  for (std::size_t i = 0; i < shapes.size(); ++i) {
    Pose orient;
    if (turn) orient.rotation = rng.rotation();
    Body body;
    if (!make_body(shapes[i].transformed(orient), scene.grain.density, body))
      return BuildOutcome::failure(BuildStatus::kBadGrain, "grain " + std::to_string(i) + " has no volume");
    const GrainPlacer::Placed where = placer.place(i, body, rng);
    if (!where.ok()) return where;
    body.pose.translation = where.centre;
    body.velocity = scene.grain.initial_velocity;
    world.add_body(std::move(body));
  }
  return {};
}

}  // namespace crush
