// World's body edits keep the last step's contacts consistent with the body list. Observers read
// contacts() after the breakage that follows a step; before this was kept, a removed grain left contacts
// whose body index ran past the end of bodies() (an out-of-bounds write in coordination_numbers, which
// hung a nightly packed-bed realisation in a corrupted std::set) and a replaced grain's contacts were
// counted for its fragment.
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
