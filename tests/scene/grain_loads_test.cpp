// grain_loads: the loads of Eq. (2) with the contact lever (docs/model.md) and with the paper's branch
// vector read literally, on two equal cubes stacked on the plate, where both have closed forms.
#include "solver/scene/grain_loads.h"

#include <cmath>

#include <gtest/gtest.h>

#include "tests/scene/verify_util.h"

namespace crush {
namespace {

// Two cubes of half-edge h at rest on the bottom plate (gravity only): the lower cube carries the upper
// one's weight W on its top face and 2W on its bottom face.
std::unique_ptr<Simulation> resting_stack() {
  Scene s = test::cube_scene(2);
  auto sim = test::build_or_fail(s);
  for (int i = 0; i < 20 && sim; ++i) sim->step();
  return sim;
}

TEST(GrainLoads, ContactLeverGivesTheExactMeanStress) {
  auto sim = resting_stack();
  ASSERT_TRUE(sim);
  const World& w = sim->world();
  const auto loads = grain_loads(w, StressLever::kContact);
  ASSERT_EQ(loads.size(), 2u);
  const double dt = w.params().dt, h = 0.0125;
  const Body& low = w.bodies()[0].pose.translation.z() < w.bodies()[1].pose.translation.z() ? w.bodies()[0] : w.bodies()[1];
  const std::size_t i_low = &low == &w.bodies()[0] ? 0 : 1;
  const double weight = low.mass * 9.8;  // equal cubes
  // Eq. (2): sigma_zz = (1/V) [(-h)(2W) + (h)(-W)] = -3 h W / V.
  const StressState st = grain_stress_from_impulses(loads[i_low], dt, low.pose.translation, low.volume);
  ASSERT_EQ(st.status, BreakageStatus::kOk);
  EXPECT_NEAR(st.tensor(2, 2), -3.0 * h * weight / low.volume, 1e-6 * h * weight / low.volume);
}

TEST(GrainLoads, BranchLeverDoublesTheStressOfEqualAlignedGrains) {
  // Centre to centre is 2h = twice the contact vector's z; at the plate the mirror image gives 2x too.
  auto sim = resting_stack();
  ASSERT_TRUE(sim);
  const World& w = sim->world();
  const double dt = w.params().dt;
  const auto contact = grain_loads(w, StressLever::kContact);
  const auto branch = grain_loads(w, StressLever::kBranch);
  for (std::size_t i = 0; i < 2; ++i) {
    ASSERT_EQ(contact[i].size(), branch[i].size());
    const Body& b = w.bodies()[i];
    const StressState sc = grain_stress_from_impulses(contact[i], dt, b.pose.translation, b.volume);
    const StressState sb = grain_stress_from_impulses(branch[i], dt, b.pose.translation, b.volume);
    ASSERT_EQ(sb.status, BreakageStatus::kOk);
    EXPECT_NEAR(sb.tensor(2, 2), 2.0 * sc.tensor(2, 2), 1e-6 * std::abs(sc.tensor(2, 2))) << "body " << i;
  }
  // Every grain-grain entry of the branch lever sits at the other grain's centre.
  const Vec3& x0 = w.bodies()[0].pose.translation;
  const Vec3& x1 = w.bodies()[1].pose.translation;
  int pair_entries = 0;
  for (const ContactImpulse& c : branch[0])
    if ((c.point - x1).norm() < 1e-15) ++pair_entries;
  for (const ContactImpulse& c : branch[1])
    if ((c.point - x0).norm() < 1e-15) ++pair_entries;
  EXPECT_GE(pair_entries, 2);
}

TEST(GrainLoads, UnloadedContactsCarryNothing) {
  Scene s = test::cube_scene(1);
  auto sim = test::build_or_fail(s);
  ASSERT_TRUE(sim);
  // Before any step there are no contacts; the lists exist and are empty.
  const auto loads = grain_loads(sim->world(), StressLever::kBranch);
  ASSERT_EQ(loads.size(), 1u);
  EXPECT_TRUE(loads[0].empty());
}

}  // namespace
}  // namespace crush
