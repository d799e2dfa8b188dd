// Grain placement (solver/scene/placement.h): the column of a stack touches, centred grains drop by the
// stated gap, random grains stay apart inside the cylinder, given positions win, and a placement that
// finds no room or a shape without volume is named; Simulation::build reports it with its message.
#include "solver/scene/placement.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "solver/scene/simulation.h"
#include "tests/scene/verify_util.h"

namespace crush {
namespace {

double lowest(const Body& b) {
  double z = std::numeric_limits<double>::infinity();
  for (const Vec3& v : b.shape->vertices()) z = std::min(z, b.pose.apply(v).z());
  return z;
}
double highest(const Body& b) {
  double z = -std::numeric_limits<double>::infinity();
  for (const Vec3& v : b.shape->vertices()) z = std::max(z, b.pose.apply(v).z());
  return z;
}

// The grains of `scene` placed into a world of its walls.
std::vector<Body> placed(const Scene& scene, BuildOutcome* outcome = nullptr) {
  Rng rng(scene.seed);
  const SceneGrains grains = make_scene_grains(scene, rng);
  EXPECT_TRUE(grains.ok()) << grains.message;
  World world;
  const BuildOutcome o = place_grains(scene, grains.shapes, rng, world);
  if (outcome) *outcome = o;
  else EXPECT_TRUE(o.ok()) << o.message;
  return world.bodies();
}

TEST(Placement, AStackTouches) {
  const std::vector<Body> b = placed(test::cube_scene(3, 0.01));
  ASSERT_EQ(b.size(), 3u);
  // Cubes of edge 2 cm: 0 / 2 / 4 cm, each on the one below (to rounding).
  EXPECT_NEAR(lowest(b[0]), 0.0, 1e-15);
  EXPECT_NEAR(lowest(b[1]), highest(b[0]), 1e-15);
  EXPECT_NEAR(lowest(b[2]), highest(b[1]), 1e-15);
  for (const Body& x : b) EXPECT_EQ(x.pose.translation.head<2>(), Vec3::Zero().head<2>());
}

TEST(Placement, CentredGrainsDropByTheGap) {
  Scene s;
  s.grain.count = 2;
  s.seed = 4;
  const std::vector<Body> b = placed(s);
  ASSERT_EQ(b.size(), 2u);
  EXPECT_NEAR(lowest(b[0]), kCentreDropGap * b[0].diameter, 1e-15);
  EXPECT_NEAR(lowest(b[1]), highest(b[0]) + kCentreDropGap * b[1].diameter, 1e-14);
}

TEST(Placement, RandomGrainsApartInsideTheCylinder) {
  Scene s;
  s.grain.count = 30;
  s.grain.placement = Placement::kRandom;
  s.container.cylinder_radius_m = 0.175;
  const std::vector<Body> b = placed(s);
  ASSERT_EQ(b.size(), 30u);
  for (std::size_t i = 0; i < b.size(); ++i) {
    const Vec3& c = b[i].pose.translation;
    EXPECT_LE(std::hypot(c.x(), c.y()) + b[i].radius, 0.175 * (1 + 1e-15)) << i;
    EXPECT_GE(c.z(), b[i].radius) << i;
    for (std::size_t j = 0; j < i; ++j)
      EXPECT_GE((c - b[j].pose.translation).norm(), b[i].radius + b[j].radius) << i << " " << j;
  }
  // The same seed, the same placement (bits).
  const std::vector<Body> again = placed(s);
  for (std::size_t i = 0; i < b.size(); ++i) EXPECT_EQ(again[i].pose.translation, b[i].pose.translation);
}

TEST(Placement, GivenPositionsComeFirst) {
  Scene s = test::cube_scene(2, 0.01);
  s.grain.positions = {Vec3(0.1, 0.0, 0.5)};
  const std::vector<Body> b = placed(s);
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(b[0].pose.translation, Vec3(0.1, 0.0, 0.5));
  EXPECT_NEAR(lowest(b[1]), highest(b[0]), 1e-15);  // the stack goes on above the given grain
}

TEST(Placement, NoRoomIsNamed) {
  Scene s;
  s.grain.count = 1;
  s.grain.placement = Placement::kRandom;
  s.container.cylinder_radius_m = 0.01;  // smaller than the grain
  BuildOutcome o;
  placed(s, &o);
  EXPECT_EQ(o.status, BuildStatus::kPlacementFailed);
  EXPECT_EQ(o.message, "could not place grain 0 without overlap");
  const BuildResult built = Simulation::build(s);
  EXPECT_EQ(built.status, BuildStatus::kPlacementFailed);
  EXPECT_EQ(built.message, o.message);
  EXPECT_EQ(built.simulation, nullptr);
}

TEST(Placement, BuildNamesWhatFailed) {
  Scene s;
  s.grain.count = 0;
  BuildResult r = Simulation::build(s);
  EXPECT_EQ(r.status, BuildStatus::kBadParameter);
  EXPECT_EQ(r.message, "grain.count must be at least 1");
  EXPECT_FALSE(r.ok());
  s = Scene{};
  s.breakage.enabled = true;
  s.breakage.rule = "nope";
  r = Simulation::build(s);
  EXPECT_EQ(r.status, BuildStatus::kUnknownRule);
  EXPECT_EQ(r.message, "breakage.rule \"nope\": unknown_rule");
  s.breakage.rule = "paper";
  s.breakage.pf = 1.5;
  r = Simulation::build(s);
  EXPECT_EQ(r.status, BuildStatus::kBadParameter);
  EXPECT_NE(r.message.find("breakage.rule \"paper\""), std::string::npos) << r.message;
  s = Scene{};
  r = Simulation::build(s);
  EXPECT_TRUE(r.ok());
  EXPECT_TRUE(r.message.empty());
  ASSERT_NE(r.simulation, nullptr);
  EXPECT_EQ(r.simulation->world().bodies().size(), 1u);
}

}  // namespace
}  // namespace crush
