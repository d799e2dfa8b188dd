// World's body edits keep the last step's contacts consistent with the body list. Observers read
// contacts() after the breakage that follows a step; before this was kept, a removed grain left contacts
// whose body index ran past the end of bodies() (an out-of-bounds write in coordination_numbers, which
// hung a nightly packed-bed realisation in a corrupted std::set) and a replaced grain's contacts were
// counted for its fragment.
#include <algorithm>
#include <set>

#include <gtest/gtest.h>

#include "solver/scene/observers.h"
#include "tests/scene/verify_util.h"

namespace crush {
namespace {

// Every contact names bodies that exist, by index and by id.
void expect_consistent(const World& w) {
  const int n = static_cast<int>(w.bodies().size());
  for (const Contact& c : w.contacts()) {
    ASSERT_GE(c.b, 0);
    ASSERT_LT(c.b, n);
    EXPECT_EQ(c.id_b, w.bodies()[static_cast<std::size_t>(c.b)].id);
    if (!is_wall(c.a)) {
      ASSERT_LT(c.a, n);
      EXPECT_EQ(c.id_a, w.bodies()[static_cast<std::size_t>(c.a)].id);
    } else {
      EXPECT_EQ(c.id_a, c.a);
    }
  }
}

// The set of (id_a, id_b) pairs in contact.
std::set<std::pair<std::int64_t, std::int64_t>> pairs_of(const World& w) {
  std::set<std::pair<std::int64_t, std::int64_t>> out;
  for (const Contact& c : w.contacts()) out.insert({c.id_a, c.id_b});
  return out;
}

// A column of three cubes on the plate after one step: plate-0, 0-1 and 1-2 in contact.
std::unique_ptr<Simulation> column() {
  auto sim = test::build_or_fail(test::cube_scene(3));
  if (sim) sim->step();
  return sim;
}

TEST(WorldBodyEdits, ColumnHasItsThreeContactPairs) {
  auto sim = column();
  ASSERT_TRUE(sim);
  const World& w = sim->world();
  ASSERT_EQ(w.bodies().size(), 3u);
  const auto id = [&](int i) { return w.bodies()[static_cast<std::size_t>(i)].id; };
  const auto p = pairs_of(w);
  EXPECT_EQ(p.size(), 3u);
  EXPECT_TRUE(p.count({kBottomPlate, id(0)}));
  EXPECT_TRUE(p.count({id(0), id(1)}) || p.count({id(1), id(0)}));
  EXPECT_TRUE(p.count({id(1), id(2)}) || p.count({id(2), id(1)}));
  expect_consistent(w);
}

TEST(WorldBodyEdits, RemoveBodyDropsItsContactsAndShiftsTheOthers) {
  auto sim = column();
  ASSERT_TRUE(sim);
  World& w = sim->mutable_world();
  const std::int64_t id1 = w.bodies()[1].id, id2 = w.bodies()[2].id;
  const std::size_t before = w.contacts().size();
  w.remove_body(0);
  ASSERT_EQ(w.bodies().size(), 2u);
  expect_consistent(w);
  // Only the 1-2 contact is left, now between indices 0 and 1.
  const auto p = pairs_of(w);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_TRUE(p.count({id1, id2}) || p.count({id2, id1}));
  EXPECT_LT(w.contacts().size(), before);
  // The last body too: no contact left, and the observers read a consistent world.
  w.remove_body(1);
  expect_consistent(w);
  EXPECT_TRUE(w.contacts().empty());
  const std::vector<int> z = coordination_numbers(w);
  ASSERT_EQ(z.size(), 1u);
  EXPECT_EQ(z[0], 0);
}

TEST(WorldBodyEdits, ReplaceWithPairDropsTheOldBodysContacts) {
  auto sim = column();
  ASSERT_TRUE(sim);
  World& w = sim->mutable_world();
  const std::int64_t id0 = w.bodies()[0].id;
  const Body a = w.bodies()[1], b = w.bodies()[1];
  const int second = w.replace_with_pair(1, a, b);
  ASSERT_EQ(second, 3);
  expect_consistent(w);
  // The plate-0 contact survives; 0-1 and 1-2 belonged to the replaced body.
  const auto p = pairs_of(w);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_TRUE(p.count({kBottomPlate, id0}));
  // The fragments have no contact until the next detection; coordination counts only what is left.
  const std::vector<int> z = coordination_numbers(w);
  ASSERT_EQ(z.size(), 4u);
  EXPECT_EQ(z[1], 0);
  EXPECT_EQ(z[3], 0);
  EXPECT_EQ(z[2], 0);
}

// Any number of children (a multi-fragment event): the first keeps the index, the others are appended in
// order, ids in that order after every existing one; the old body's contacts go, as with a pair.
TEST(WorldBodyEdits, ReplaceWithThreeChildren) {
  auto sim = column();
  ASSERT_TRUE(sim);
  World& w = sim->mutable_world();
  const std::int64_t id0 = w.bodies()[0].id, id2 = w.bodies()[2].id;
  std::int64_t top = 0;
  for (const Body& b : w.bodies()) top = std::max(top, b.id);
  const Body c = w.bodies()[1];
  const std::vector<int> idx = w.replace_with(1, {c, c, c});
  ASSERT_EQ(idx, (std::vector<int>{1, 3, 4}));
  ASSERT_EQ(w.bodies().size(), 5u);
  EXPECT_EQ(w.bodies()[0].id, id0);
  EXPECT_EQ(w.bodies()[2].id, id2);
  EXPECT_EQ(w.bodies()[1].id, top + 1);
  EXPECT_EQ(w.bodies()[3].id, top + 2);
  EXPECT_EQ(w.bodies()[4].id, top + 3);
  expect_consistent(w);
  const auto p = pairs_of(w);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_TRUE(p.count({kBottomPlate, id0}));
}

// replace_with of two children is replace_with_pair: same ids, same indices.
TEST(WorldBodyEdits, ReplaceWithTwoIsReplaceWithPair) {
  auto a = column(), b = column();
  ASSERT_TRUE(a && b);
  const Body x = a->world().bodies()[1], y = a->world().bodies()[2];
  const int second = a->mutable_world().replace_with_pair(1, x, y);
  const std::vector<int> idx = b->mutable_world().replace_with(1, {x, y});
  EXPECT_EQ(idx, (std::vector<int>{1, second}));
  ASSERT_EQ(a->world().bodies().size(), b->world().bodies().size());
  for (std::size_t i = 0; i < a->world().bodies().size(); ++i)
    EXPECT_EQ(a->world().bodies()[i].id, b->world().bodies()[i].id);
  EXPECT_EQ(a->world().contacts().size(), b->world().contacts().size());
}

TEST(WorldBodyEdits, RemovingAnUncontactedBodyKeepsEveryContact) {
  auto sim = column();
  ASSERT_TRUE(sim);
  World& w = sim->mutable_world();
  Body extra = w.bodies()[2];
  extra.pose.translation.z() += 1.0;  // far above the column
  w.add_body(extra);
  const auto p = pairs_of(w);
  w.remove_body(3);
  EXPECT_EQ(pairs_of(w), p);
  expect_consistent(w);
}

TEST(WorldBodyEdits, NextStepAfterEditsFindsTheContactsAgain) {
  auto sim = column();
  ASSERT_TRUE(sim);
  World& w = sim->mutable_world();
  w.remove_body(2);
  sim->step();
  expect_consistent(w);
  EXPECT_EQ(pairs_of(w).size(), 2u);  // plate-0 and 0-1
}

}  // namespace
}  // namespace crush

namespace crush {
namespace {

// The end-of-step normal velocity of a contact point (with its gap bias): u_N = n . (v_b + w_b x r_b -
// v_a - w_a x r_a) + e, from the bodies' velocities after the step.
double normal_velocity(const World& w, const Contact& c) {
  const Body& b = w.bodies()[static_cast<std::size_t>(c.b)];
  Vec3 v = b.velocity + b.angular_velocity.cross(c.r_b);
  if (!is_wall(c.a)) {
    const Body& a = w.bodies()[static_cast<std::size_t>(c.a)];
    v -= a.velocity + a.angular_velocity.cross(c.r_a);
  } else if (c.a == kTopPlate) {
    v -= Vec3(0, 0, w.top_velocity());
  }
  return c.normal().dot(v) + c.bias;
}

// 30 random 12-vertex grains of 1 cm falling into a 3.5 cm cylinder, no pour phase, mu = 0.4, dt 5e-4.
Scene falling_grains() {
  Scene s;
  s.grain.vertices = 12;
  s.grain.size_m = 0.01;
  s.grain.count = 30;
  s.grain.placement = Placement::kRandom;
  s.container.cylinder_radius_m = 0.035;
  s.deposition.enabled = false;
  s.time.dt = 5e-4;
  s.solver.friction = 0.4;
  return s;
}

// 30 random grains poured into a cylinder: after every step, each contact point within the margin obeys
// Signorini on the end-of-step velocities, including the points that did not enter the solve (no impulse,
// u_N >= 0, to rounding: 1e-12 of the step's largest |u|), and the solved problem meets the tolerance (1e-8 on
// the Siconos measure; the points that carry impulse then have |u_N| within 1e-6 of that scale), for both
// methods.
TEST(WorldSolve, EveryPointObeysSignoriniAfterTheStep) {
  for (double margin : {0.0, 1.0}) {
  for (FrictionMethod method : friction_methods()) {
    SCOPED_TRACE(std::string(to_string(method)) + " margin " + std::to_string(margin));
    Scene s = falling_grains();
    s.solver.gs_tolerance = 1e-8;
    s.solver.gs_max_iterations = 200000;
    auto sim = test::build_or_fail(s);
    ASSERT_TRUE(sim);
    sim->mutable_world().mutable_params().solver_method = method;
    sim->mutable_world().mutable_params().newton_max_iterations = 5000;
    // Margin 0: only the points the free motion closes enter at first, so that the join rounds are exercised.
    sim->mutable_world().mutable_params().selection_margin = margin;
    int excluded_seen = 0, rounds_over_one = 0;
    for (int step = 0; step < 250; ++step) {
      const SimulationStepInfo info = sim->step();
      const StepStats& st = info.stats;
      ASSERT_EQ(st.solver_status, FrictionSolveStatus::kConverged)
          << "step " << step << " " << to_string(st.solver_status) << " error " << st.residual << " sweeps " << st.iterations;
      EXPECT_LE(st.residual, 1e-8);
      EXPECT_LE(st.solved_contacts, st.contacts);
      excluded_seen += st.contacts - st.solved_contacts;
      rounds_over_one += st.solve_rounds > 1 ? 1 : 0;
      const World& w = sim->world();
      double scale = 0.0;
      for (const Contact& c : w.contacts()) scale = std::max(scale, std::abs(normal_velocity(w, c)) + std::abs(c.bias));
      for (const Contact& c : w.contacts()) {
        const double un = normal_velocity(w, c);
        if (c.impulse.squaredNorm() == 0.0) {
          EXPECT_GE(un, -1e-12 * scale) << "step " << step;
        }
        if (c.impulse.x() > 0.0 && c.bias == 0.0) {
          EXPECT_LE(std::abs(un), 1e-6 * scale) << "step " << step;
        }
      }
    }
    // The pour exercises the selection: points left out of the solve, and steps where one had to join.
    EXPECT_GT(excluded_seen, 100);
    if (margin == 0.0) {
      EXPECT_GT(rounds_over_one, 0);
    }
  }
  }
}

// The solve observer (crushbench solve-replay) sees each solve's problem, warm start and options before the
// world solves it: solving that copy gives the world's own result to the bit (same Newton iterations, same
// error), and a run with an observer takes the same steps as one without (positions equal to the bit).
TEST(WorldSolve, SolveObserverSeesWhatTheWorldSolves) {
  Scene s = falling_grains();
  s.solver.method = FrictionMethod::kProxNewton;
  s.solver.gs_tolerance = 1e-8;
  auto observed = test::build_or_fail(s);
  auto plain = test::build_or_fail(s);
  ASSERT_TRUE(observed && plain);
  std::vector<FrictionSolverResult> seen;
  int calls = 0;
  observed->mutable_world().set_solve_observer(
      [&](const FrictionContactProblem& p, const Eigen::VectorXd& r0, const FrictionSolverOptions& o) {
        ++calls;
        EXPECT_EQ(o.method, FrictionMethod::kProxNewton);
        EXPECT_TRUE(o.warm_start);
        EXPECT_EQ(r0.size(), 3 * p.contacts);
        Eigen::VectorXd r = r0, u;
        seen.push_back(solve_friction_contact(p, o, r, u));
      });
  int compared = 0, with_newton = 0;
  for (int step = 0; step < 250; ++step) {
    seen.clear();
    const StepStats st = observed->step().stats;
    plain->step();
    if (st.solve_rounds != 1 || seen.size() != 1) continue;   // several rounds: stats sum them
    ++compared;
    with_newton += st.newton_iterations > 0 ? 1 : 0;
    EXPECT_EQ(seen[0].newton_iterations, st.newton_iterations) << "step " << step;
    EXPECT_EQ(seen[0].sweeps, st.iterations) << "step " << step;
    EXPECT_EQ(seen[0].error, st.residual) << "step " << step;
    EXPECT_EQ(seen[0].status, st.solver_status) << "step " << step;
  }
  EXPECT_GT(calls, 50);
  EXPECT_GT(compared, 50);
  EXPECT_GT(with_newton, 5);   // the comparison covers Newton solves, not only warm-ups that converged
  const auto& a = observed->world().bodies();
  const auto& b = plain->world().bodies();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].pose.translation, b[i].pose.translation) << "body " << i;
    EXPECT_EQ(a[i].velocity, b[i].velocity) << "body " << i;
  }
}

}  // namespace
}  // namespace crush
