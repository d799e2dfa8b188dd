// The scene-level part of the rule contract (tests/breakage/rule_contract_test.cpp), over the registry: one
// weak grain crushed between the plates under every registered rule. A run keeps breakage.max_generation
// (no grain of more fractures survives a step) and breakage.min_volume_m3 (no fragment at or below it),
// gives the same bits twice from one seed, and a rule that runs away is stopped by breakage.max_fragments
// with status fragment_limit and a detail naming the rule and the grain.
#include <cstring>
#include <string>

#include <gtest/gtest.h>

#include "solver/breakage/breakage_rule.h"
#include "solver/scene/simulation.h"
#include "verify_util.h"

namespace crush {
namespace {

// One random grain (r_p 2.5 cm) dropped on the bottom plate, the top plate 0.1 mm above it coming down at
// 0.5 m/s; strengths 1/20 of Table I, so that it first breaks near step 240 and goes on breaking (paper: 8
// splits in 300 steps, multi_fragment 10 events, 21 grains; 0.2-0.5 s each).
Scene crush_scene(const std::string& rule) {
  Scene s;
  s.name = "rule_contract";
  s.seed = 3;
  s.grain.shape = GrainShape::kRandomHull;
  s.grain.vertices = 12;
  s.grain.half_axes = Vec3(1.0, 0.9, 0.85);
  s.grain.size_m = 0.025;
  s.grain.count = 1;
  s.grain.placement = Placement::kCentre;
  s.container.cylinder = false;
  s.deposition.enabled = false;
  s.loading.mode = LoadingMode::kDisplacement;
  s.loading.rate = 0.5;
  s.loading.gap_m = 1e-4;
  s.solver.friction = 0.3;
  s.solver.gs_max_iterations = 200;
  s.time.dt = 5e-5;
  s.time.max_steps = 300;
  s.breakage.enabled = true;
  s.breakage.rule = rule;
  s.breakage.sigma_C = 1e6;
  s.breakage.sigma_T = s.breakage.sigma_S = 5e5;
  s.breakage.lever = StressLever::kBranch;
  // Far above what a rule that keeps to the contract makes here (21 grains at most), low enough that a rule
  // that cascades stops in seconds with status fragment_limit (which the tests below reject by name) instead
  // of running for many minutes (found following the README tutorial with such a rule).
  s.breakage.max_fragments = 500;
  return s;
}

class RuleContractRun : public ::testing::TestWithParam<std::string> {};

std::string rule_name(const ::testing::TestParamInfo<std::string>& info) { return info.param; }

TEST_P(RuleContractRun, KeepsMaxGenerationAndMinVolume) {
  Scene s = crush_scene(GetParam());
  s.breakage.max_generation = 2;
  auto probe = test::build_or_fail(s);
  ASSERT_TRUE(probe);
  const double v0 = probe->world().bodies()[0].volume;
  s.breakage.min_volume_m3 = 0.02 * v0;
  auto sim = test::build_or_fail(s);
  ASSERT_TRUE(sim);
  int breaks = 0, refused = 0;
  while (!is_stopped(sim->status())) {
    const SimulationStepInfo info = sim->step();
    breaks += info.breaks;
    refused += info.refused_splits;
    for (const Body& b : sim->world().bodies()) {
      ASSERT_LE(b.generation, 2) << "step " << sim->world().step_count();
      ASSERT_GT(b.volume, s.breakage.min_volume_m3) << "step " << sim->world().step_count();
    }
  }
  EXPECT_NE(sim->status(), RunStatus::kNonFiniteState);
  EXPECT_NE(sim->status(), RunStatus::kFragmentLimit);
  if (breakage_rule_can_break(GetParam())) EXPECT_GT(breaks, 0) << "the scene must exercise the rule";
  else EXPECT_EQ(breaks + refused, 0);
}

TEST_P(RuleContractRun, SameSeedSameBits) {
  const Scene s = crush_scene(GetParam());
  auto a = test::build_or_fail(s), b = test::build_or_fail(s);
  ASSERT_TRUE(a && b);
  for (int i = 0; i < 300; ++i) {
    a->step();
    b->step();
  }
  ASSERT_EQ(a->world().bodies().size(), b->world().bodies().size());
  for (std::size_t i = 0; i < a->world().bodies().size(); ++i) {
    const Body &x = a->world().bodies()[i], &y = b->world().bodies()[i];
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.pose.translation, y.pose.translation);
    EXPECT_EQ(x.velocity, y.velocity);
    EXPECT_EQ(x.shape->vertices(), y.shape->vertices());
  }
  const double fa = a->fracture_area(), fb = b->fracture_area();
  EXPECT_EQ(std::memcmp(&fa, &fb, sizeof(double)), 0);
  EXPECT_EQ(a->breaks().size(), b->breaks().size());
}

TEST_P(RuleContractRun, RunawayStoppedByMaxFragmentsNamingRuleAndGrain) {
  Scene s = crush_scene(GetParam());
  s.breakage.max_fragments = 2;
  auto sim = test::build_or_fail(s);
  ASSERT_TRUE(sim);
  while (!is_stopped(sim->status())) {
    sim->step();
    ASSERT_LE(sim->world().bodies().size(), 2u);
  }
  if (!breakage_rule_can_break(GetParam())) {
    EXPECT_NE(sim->status(), RunStatus::kFragmentLimit);
    EXPECT_TRUE(sim->stop_detail().empty());
    return;
  }
  ASSERT_EQ(sim->status(), RunStatus::kFragmentLimit);
  EXPECT_STREQ(to_string(sim->status()), "fragment_limit");
  const std::string& why = sim->stop_detail();
  EXPECT_NE(why.find("breakage.max_fragments = 2"), std::string::npos) << why;
  EXPECT_NE(why.find("rule \"" + GetParam() + "\""), std::string::npos) << why;
  EXPECT_NE(why.find("splitting grain "), std::string::npos) << why;
  EXPECT_EQ(sim->phase(), Phase::kDone);
}

INSTANTIATE_TEST_SUITE_P(Registry, RuleContractRun, ::testing::ValuesIn(breakage_rule_names()), rule_name);

}  // namespace
}  // namespace crush
