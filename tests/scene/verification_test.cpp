// The verification scenes of the NSCD solver (issue: rest, incline, stack, plate compression, closed box).
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "scene/verify_util.h"
#include "solver/breakage/grain_stress.h"
#include "solver/scene/observers.h"

namespace crush {
namespace {

TEST(Verify, RestPlateForceEqualsWeight) {
  // One cube dropped from 1% of its size above the plate settles; tolerance: plate force = weight to
  // 1e-6 relative (the issue), overlap below 1e-9 d (nothing pushes a resting grain into the plate:
  // the Signorini condition holds the end-of-step gap at zero up to rounding).
  const Scene s = test::verify_scene("rest");
  auto sim = test::build_or_fail(s);
  ASSERT_TRUE(sim);
  StepStats last;
  while (!is_stopped(sim->status())) last = sim->step().stats;
  EXPECT_EQ(sim->world().step_count(), 4000);
  const Body& b = sim->world().bodies()[0];
  const double weight = b.mass * 9.8;
  EXPECT_NEAR(last.bottom_force, weight, 1e-6 * weight);
  double lowest = 1e9;
  for (const Vec3& v : b.shape->vertices()) lowest = std::min(lowest, b.pose.apply(v).z());
  EXPECT_GT(lowest, -1e-9 * b.diameter) << "overlap with the plate";
  EXPECT_LT(lowest, 1e-9 * b.diameter) << "hovering above the plate";
  EXPECT_LT(b.velocity.norm(), 1e-9);
  EXPECT_EQ(last.status, StepStatus::kOk);
}

struct Incline {
  const char* name;
  double tan_theta;
};

class InclineTest : public ::testing::TestWithParam<Incline> {};

TEST_P(InclineTest, StickBelowSlideAbove) {
  // A cube on the plate under gravity tilted by theta. mu = 0.3: tan(theta) < mu sticks; above it slides with
  // a = g (sin theta - mu cos theta), checked to 1% (the tolerance).
  const double mu = 0.3, g = 9.8, tan_t = GetParam().tan_theta;
  const double theta = std::atan(tan_t);
  const Scene s = test::verify_scene(GetParam().name);
  ASSERT_NEAR(s.container.gravity.x() / -s.container.gravity.z(), tan_t, 1e-15);
  ASSERT_EQ(s.solver.friction, mu);
  auto sim = test::build_or_fail(s);
  ASSERT_TRUE(sim);
  for (int i = 0; i < 200; ++i) sim->step();
  const double x0 = sim->world().bodies()[0].pose.translation.x();
  const double v0 = sim->world().bodies()[0].velocity.x();
  const int steps = 2000;
  for (int i = 0; i < steps; ++i) sim->step();
  const Body& b = sim->world().bodies()[0];
  const double t = steps * s.time.dt;
  if (tan_t < mu) {
    EXPECT_LT(std::abs(b.pose.translation.x() - x0), 1e-9 * b.diameter);
    EXPECT_LT(b.velocity.norm(), 1e-9);
  } else {
    const double a_expected = g * (std::sin(theta) - mu * std::cos(theta));
    const double a_measured = (b.velocity.x() - v0) / t;
    EXPECT_NEAR(a_measured, a_expected, 0.01 * a_expected);
    // It slides without lifting or tipping.
    EXPECT_LT(std::abs(b.velocity.z()), 1e-6);
    EXPECT_LT(b.angular_velocity.norm(), 1e-6);
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, InclineTest, ::testing::Values(Incline{"incline_stick", 0.2}, Incline{"incline_slide", 0.5}),
                         [](const ::testing::TestParamInfo<Incline>& i) { return std::string(i.param.name); });

TEST(Verify, StackOfTenCubesStaysAtRest) {
  // Ten cubes stacked exactly: no drift over 10^4 steps. Tolerance 1e-6 d in position: the Gauss-Seidel
  // stops at a relative impulse change of 1e-8, which leaves velocities of a few nm/s in this stack of
  // redundant (4-point) contacts; over 0.5 s that is well below 1e-6 d, and a real drift (a sliding
  // or sinking stack) is orders of magnitude above it.
  const Scene s = test::verify_scene("stack");
  ASSERT_EQ(s.grain.count, 10);
  auto sim = test::build_or_fail(s);
  ASSERT_TRUE(sim);
  std::vector<Vec3> start;
  for (const Body& b : sim->world().bodies()) start.push_back(b.pose.translation);
  // A cold 10-high stack of redundant 4-point contacts is Gauss-Seidel's worst case: the first steps
  // hit the iteration cap (named status kNotConverged) and the warm start carries the impulses to
  // convergence within a few dozen steps. After step 100 every step must converge.
  int unconverged = 0;
  for (int i = 0; i < 10000; ++i) {
    const StepStats st = sim->step().stats;
    if (i >= 100) unconverged += st.status != StepStatus::kOk;
  }
  const auto& bodies = sim->world().bodies();
  double drift = 0.0;
  for (std::size_t i = 0; i < bodies.size(); ++i) drift = std::max(drift, (bodies[i].pose.translation - start[i]).norm());
  EXPECT_LT(drift, 1e-6 * bodies[0].diameter);
  EXPECT_EQ(unconverged, 0);
  // The plate carries the whole stack.
  double bottom = 0.0;
  for (const Contact& c : sim->world().contacts())
    if (c.a == kBottomPlate) bottom += c.impulse.x() / s.time.dt;
  const double weight = 10 * bodies[0].mass * 9.8;
  EXPECT_NEAR(bottom, weight, 1e-6 * weight);
}

TEST(Verify, PlateCompressionForceAndStress) {
  // An unbreakable box between plates, the top plate moving down at constant rate: the top-plate force
  // equals the sum of the contact normal forces on it, and the grain's stress Eq. (2) gives
  // sigma_zz = -F / A for a prism of cross-section A (sigma_zz = -F h / V).
  const Scene s = test::verify_scene("plate_compression");
  auto sim = test::build_or_fail(s);
  ASSERT_TRUE(sim);
  while (!is_stopped(sim->status())) sim->step();
  // The plate advances into a rigid grain: after contact the grain is held; the force is what the
  // Signorini condition needs to stop the plate's approach (the plate is kinematic).
  const auto& contacts = sim->world().contacts();
  double sum_normal = 0.0;
  std::vector<ContactImpulse> loads;
  for (const Contact& c : contacts) {
    const Vec3 p = c.impulse_world();
    if (c.a == kTopPlate) sum_normal += c.impulse.x() / s.time.dt;
    loads.push_back({c.point, p});
  }
  const double f = sim->top_force();
  ASSERT_GT(f, 0.0);
  EXPECT_NEAR(f, sum_normal, 1e-12 * f);
  const Body& b = sim->world().bodies()[0];
  const StressState st = grain_stress_from_impulses(loads, s.time.dt, b.pose.translation, b.volume);
  const double area = 0.025 * 0.025;
  // The bottom plate carries the load plus the weight; Eq. (2) with contact vectors from the centroid
  // then gives sigma_zz = -(F_top + F_bottom) (h / 2) / V = -(F_top + F_bottom) / (2 A).
  const double f_bottom = sim->world().contacts().empty() ? 0.0 : [&] {
    double sum = 0.0;
    for (const Contact& c : contacts)
      if (c.a == kBottomPlate) sum += c.impulse.x() / s.time.dt;
    return sum;
  }();
  EXPECT_NEAR(f_bottom - f, b.mass * 9.8, 1e-6 * b.mass * 9.8);
  EXPECT_NEAR(st.tensor(2, 2), -(f + f_bottom) / (2.0 * area), 1e-9 * f / area);
  // Away from the weight's share, the stress is F over the plate area to the weight's fraction.
  EXPECT_NEAR(st.tensor(2, 2), -f / area, (b.mass * 9.8 / 2.0 + 1e-9 * f) / area);
  EXPECT_GT(f, 10.0 * b.mass * 9.8) << "the plate should have loaded the grain by now";
}

TEST(Verify, ClosedBoxGainsNoEnergy) {
  // Cubes with random velocities in a closed container (plates and cylinder), no gravity: with e = 0 and
  // dissipative friction the kinetic energy may only fall. Checked step by step with a relative slack of
  // 1e-9 for rounding.
  const Scene s = test::verify_scene("closed_box");
  auto sim = test::build_or_fail(s);
  ASSERT_TRUE(sim);
  Rng rng(3);
  for (Body& b : sim->mutable_world().mutable_bodies()) {
    b.velocity = 0.2 * rng.unit_vector();
    b.angular_velocity = 5.0 * rng.unit_vector();
  }
  double ke = sim->world().kinetic_energy();
  const double ke0 = ke;
  int gains = 0;
  for (int i = 0; i < 4000; ++i) {
    sim->step();
    const double now = sim->world().kinetic_energy();
    if (now > ke * (1.0 + 1e-9) + 1e-15 * ke0) ++gains;
    ke = now;
  }
  EXPECT_EQ(gains, 0);
  EXPECT_LT(ke, ke0);
}

TEST(Verify, DepositComesToRest) {
  // 200 grains poured into the cylinder come to rest: total kinetic energy below the scene's 1e-6 J
  // (stop.kinetic_energy_J) before its 3 s limit. The packing fraction is printed; the check on it is
  // only a sanity band, [0.40, 0.70] for the bulk (random loose to dense random packings of convex
  // polyhedra lie near 0.55-0.65), since no published value exists for these grains.
#ifdef CRUSHBENCH_SANITIZED
  GTEST_SKIP() << "a minute of CPU in Release: not run under the sanitizers";
#endif
  const Scene s = test::verify_scene("deposit");
  auto sim = test::build_or_fail(s);
  ASSERT_TRUE(sim);
  while (!is_stopped(sim->status())) sim->step();
  EXPECT_EQ(sim->status(), RunStatus::kStopKineticEnergy) << to_string(sim->status());
  EXPECT_LT(sim->world().kinetic_energy(), s.stop.kinetic_energy_J);
  EXPECT_LT(sim->world().time(), s.time.max_time);
  const PackingFraction pf = packing_fraction(sim->world());
  ASSERT_TRUE(pf.valid);
  std::printf("deposit: at rest at t = %.3f s, packing fraction bulk %.4f overall %.4f, bed height %.4f m\n",
              sim->world().time(), pf.bulk, pf.overall, pf.bed_height_m);
  EXPECT_GT(pf.bulk, 0.40);
  EXPECT_LT(pf.bulk, 0.70);
  EXPECT_LT(pf.overall, pf.bulk + 0.05);  // the rough top surface can only lower the overall value
}

TEST(Verify, WarmStartFollowsATimeStepChange) {
  // A cube at rest on the plate, then dt falls tenfold (as when deposition hands over to loading): the
  // remembered impulses are forces times the old dt, so the warm start rescales them. Rescaled, the first
  // step at the new dt starts at the solution (4 corner points: the same distribution) and converges in
  // the first residual check (2 sweeps); taken unscaled it starts 10x off and needs many more.
  Scene s = test::cube_scene(1);
  s.time.dt = 1e-3;
  s.solver.gs_tolerance = 1e-8;
  s.solver.gs_max_iterations = 10000;
  auto sim = test::build_or_fail(s);
  ASSERT_TRUE(sim);
  for (int i = 0; i < 50; ++i) sim->step();
  sim->mutable_world().mutable_params().dt = 1e-4;
  const StepStats st = sim->step().stats;
  EXPECT_EQ(st.status, StepStatus::kOk);
  EXPECT_LE(st.iterations, 2);
  const double weight = sim->world().bodies()[0].mass * 9.8;
  EXPECT_NEAR(st.bottom_force, weight, 1e-6 * weight);
}

}  // namespace
}  // namespace crush
