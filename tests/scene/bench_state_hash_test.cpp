// The state hash of the scene benchmarks (benchmarks/scene/state_hash.h; FNV-1a itself is tested in
// tests/common/fnv1a_test.cpp): sensitivity to one bit, signed zero, order and count, and the property the
// benchmarks rely on: the same benchmark state, built and stepped twice, hashes the same
// (benchmarks/scene/scene_states.h).
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "benchmarks/scene/scene_states.h"
#include "benchmarks/scene/state_hash.h"

namespace {

using namespace crush;
using namespace crush::bench;

TEST(BenchStateHash, HexIsSixteenDigits) {
  EXPECT_EQ(hash_hex(0x0123456789abcdefULL), "0123456789abcdef");
  EXPECT_EQ(hash_hex(0), "0000000000000000");
  EXPECT_EQ(hash_hex(~0ULL), "ffffffffffffffff");
}

Body test_body(std::int64_t id) {
  Body b;
  b.id = id;
  b.pose.translation = Vec3(0.1, -0.2, 0.3);
  b.pose.rotation = Quat(0.5, 0.5, 0.5, 0.5);
  b.velocity = Vec3(1.0, 2.0, 3.0);
  b.angular_velocity = Vec3(-1.0, 0.0, 4.0);
  return b;
}

TEST(BenchStateHash, OneBitOfOneVelocityChangesTheHash) {
  std::vector<Body> bodies = {test_body(0), test_body(1)};
  const std::uint64_t h0 = hash_bodies(bodies);
  EXPECT_EQ(hash_bodies(bodies), h0);  // a pure function of the bits
  std::uint64_t bits = 0;
  std::memcpy(&bits, &bodies[1].velocity.z(), sizeof bits);
  bits ^= 1ULL;  // last bit of the mantissa
  std::memcpy(&bodies[1].velocity.z(), &bits, sizeof bits);
  EXPECT_NE(hash_bodies(bodies), h0);
}

TEST(BenchStateHash, SignedZeroOrderAndCountMatter) {
  std::vector<Body> a = {test_body(0)};
  std::vector<Body> b = a;
  a[0].angular_velocity.y() = 0.0;
  b[0].angular_velocity.y() = -0.0;
  EXPECT_NE(hash_bodies(a), hash_bodies(b));  // raw bits: a bit-identity check, not a numeric one

  const std::vector<Body> ab = {test_body(0), test_body(1)}, ba = {test_body(1), test_body(0)};
  EXPECT_NE(hash_bodies(ab), hash_bodies(ba));
  EXPECT_NE(hash_bodies({}), hash_bodies({test_body(0)}));
}

// The benchmarks' claim: the same state, built and stepped the same number of times, hashes the same,
// and the hash moves with the state. A small case of the single-grain benchmark (8 fragments).
TEST(BenchStateHash, SameBenchmarkStateTwiceGivesTheSameHash) {
  constexpr int kFragments = 8, kSettle = 2, kSteps = 10;
  BenchState a = make_bench_state(SceneKind::kSingleGrain, kFragments, kSettle);
  BenchState b = make_bench_state(SceneKind::kSingleGrain, kFragments, kSettle);
  ASSERT_TRUE(a.sim) << a.why;
  ASSERT_TRUE(b.sim) << b.why;
  ASSERT_EQ(a.sim->world().bodies().size(), static_cast<std::size_t>(kFragments));
  const std::uint64_t start = hash_world(a.sim->world());
  EXPECT_EQ(hash_world(b.sim->world()), start);
  for (int i = 0; i < kSteps; ++i) {
    a.sim->step();
    b.sim->step();
  }
  EXPECT_FALSE(is_stopped(a.sim->status())) << to_string(a.sim->status());
  EXPECT_EQ(hash_world(a.sim->world()), hash_world(b.sim->world()));
  EXPECT_NE(hash_world(a.sim->world()), start);  // the plate presses: the state moved
}

TEST(BenchStateHash, CellsTileTheWholeVolume) {
  // The cut conserves volume: the fragments of a compact fill exactly the compact (no gaps, no overlap).
  ConvexPolyhedron prism;
  ASSERT_TRUE(make_prism(0.05, 0.02, prism));
  std::vector<Cell> cells;
  std::string why;
  ASSERT_TRUE(cut_into_cells(prism, 50, 7, 1.0, cells, why)) << why;
  ASSERT_EQ(cells.size(), 50U);
  double sum = 0.0;
  for (const Cell& c : cells) sum += c.volume;
  const double whole = compute_mass_properties(prism).volume;
  // Rounding of 49 cuts: relative 1e-12 is far above double rounding (~1e-15) and far below a lost cell.
  EXPECT_NEAR(sum, whole, 1e-12 * whole);
}

}  // namespace
