// Checkpoints: write -> read gives the same bits, damaged files are refused with a named status, and
// a simulation restored from a checkpoint continues exactly as the original (warm start off, see the
// note in the last test).
#include "app/io/checkpoint.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>

#include "app/io/scene_file.h"
#include "solver/common/fnv1a.h"
#include "solver/geometry/plane_split.h"

namespace crush::io {
namespace {

namespace fs = std::filesystem;

bool same(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool same(const Vec3& a, const Vec3& b) { return same(a.x(), b.x()) && same(a.y(), b.y()) && same(a.z(), b.z()); }

Checkpoint sample() {
  Checkpoint c;
  c.scene_toml = scene_to_toml(Scene{});
  c.sim.phase = Phase::kLoading;
  c.sim.status = RunStatus::kRunning;
  c.sim.fracture_area = 1.0 / 3.0;
  c.sim.load_start_time = 0.1 + 0.2;
  c.sim.plate_start_height = 0.05;
  c.sim.last_top_force = -0.0;
  // In range for the state check on load (loading steps at most world.steps, draws at most 64 per body
  // id and step), with bits in every byte of the draw count.
  c.sim.loading_steps = 345;
  c.sim.settled_steps = 17;
  c.sim.rng_state_draws = 0x6543dULL;
  c.world.time = 0.7;
  c.world.steps = 777;
  c.world.top_z = 0.049;
  c.world.top_v = -2.5e-4;
  c.world.top_target_z = 0.048;
  c.world.next_id = 9;
  for (int i = 0; i < 3; ++i) {
    Body b;
    b.id = 3 + i;
    b.shape = std::make_shared<const ConvexPolyhedron>(make_box(Vec3(0.01, 0.02 + 1e-3 * i, 0.03)));
    b.volume = 1.0 / (7.0 + i);
    b.mass = 2.5 * b.volume;
    b.inertia = Vec3(1e-7, 2e-7, std::nextafter(3e-7, 1.0));
    b.diameter = 0.07;
    b.radius = 0.035;
    b.pose.rotation = Quat(0.5, 0.5, -0.5, 0.5);
    b.pose.translation = Vec3(0.1 * i, -0.2, 1.0 / 9.0);
    b.velocity = Vec3(1e-300, -1e-10, 3.0);
    b.angular_velocity = Vec3(0.0, -0.0, 5.5);
    b.generation = i;
    if (i == 1) b.pf_sample = 0.123456789;
    c.bodies.push_back(b);
  }
  BreakEvent e;
  e.time_s = 0.6;
  e.step = 600;
  e.parent_id = 2;
  e.generation = 0;
  e.mode = FailureMode::kTension;
  e.sigma_eff_Pa = 1.1e7;
  e.sigma_critical_Pa = 1.0e7;
  e.sigma_zz_Pa = -3e6;
  e.diameter_m = 0.05;
  e.top_force_N = 123.0;
  e.cut_area_m2 = 4e-4;
  e.split_done = true;
  c.events = {e, e};
  c.events[1].split_done = false;
  c.events[1].split_status = SplitStatus::kPartBelowMinVolume;
  c.runner.timeseries_rows = 42;
  c.runner.loop.last_row_step = 700;
  c.runner.loop.height_done = {1, 0};
  c.runner.loop.load_done = {0};
  c.runner.vtk_frames = {{100, 0.1}, {200, 0.2}};
  c.runner.loop.counters = {777, 5000, 40, 3, 1e-9, 9000, 2, 1, 2, 1, 0, 321};
  c.runner.wall_time_s = 12.5;
  return c;
}

TEST(Checkpoint, RoundTripIsBitExact) {
  const Checkpoint a = sample();
  const std::string bytes = encode_checkpoint(a);
  Checkpoint b;
  std::string why;
  ASSERT_EQ(decode_checkpoint(bytes, b, why), CheckpointStatus::kOk) << why;
  EXPECT_EQ(encode_checkpoint(b), bytes);  // every byte again
  EXPECT_EQ(b.scene_toml, a.scene_toml);
  EXPECT_EQ(b.sim.phase, a.sim.phase);
  EXPECT_TRUE(same(b.sim.load_start_time, a.sim.load_start_time));
  EXPECT_TRUE(same(b.sim.last_top_force, -0.0));
  EXPECT_EQ(b.sim.rng_state_draws, a.sim.rng_state_draws);
  EXPECT_EQ(b.world.steps, 777);
  EXPECT_EQ(b.world.next_id, 9);
  EXPECT_EQ(b.world.top_target_z, 0.048);
  ASSERT_EQ(b.bodies.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    const Body &x = a.bodies[i], &y = b.bodies[i];
    EXPECT_EQ(y.id, x.id);
    EXPECT_EQ(y.generation, x.generation);
    EXPECT_TRUE(same(y.volume, x.volume));
    EXPECT_TRUE(same(y.inertia, x.inertia));
    EXPECT_TRUE(same(y.pose.translation, x.pose.translation));
    EXPECT_TRUE(same(y.pose.rotation.w(), x.pose.rotation.w()));
    EXPECT_TRUE(same(y.velocity, x.velocity));
    EXPECT_TRUE(same(y.angular_velocity, x.angular_velocity));
    EXPECT_EQ(y.pf_sample.has_value(), x.pf_sample.has_value());
    EXPECT_EQ(y.shape->face_lists(), x.shape->face_lists());
    for (int v = 0; v < x.shape->vertex_count(); ++v) EXPECT_TRUE(same(y.shape->vertex(v), x.shape->vertex(v)));
    EXPECT_TRUE(b.planes_exact[i]);  // built by from_faces: the planes rebuild exactly
  }
  EXPECT_EQ(*b.bodies[1].pf_sample, 0.123456789);
  ASSERT_EQ(b.events.size(), 2u);
  EXPECT_EQ(b.events[0].mode, FailureMode::kTension);
  EXPECT_FALSE(b.events[1].split_done);
  EXPECT_EQ(b.events[1].split_status, SplitStatus::kPartBelowMinVolume);
  EXPECT_EQ(b.runner.loop.height_done, a.runner.loop.height_done);
  EXPECT_EQ(b.runner.loop.load_done, a.runner.loop.load_done);
  EXPECT_EQ(b.runner.loop.last_row_step, 700);
  EXPECT_EQ(b.runner.vtk_frames.size(), 2u);
  EXPECT_EQ(b.runner.loop.counters.total_gs_iterations, 5000);
  EXPECT_EQ(b.runner.loop.counters.capped_steps, 2);
  EXPECT_EQ(b.runner.loop.counters.stalled_steps, 1);
  EXPECT_EQ(b.runner.loop.counters.total_newton_iterations, 321);
  EXPECT_EQ(b.runner.wall_time_s, 12.5);
  EXPECT_EQ(b.runner.timeseries_rows, 42);
}

TEST(Checkpoint, FileRoundTrip) {
  const fs::path dir = fs::path(CRUSHBENCH_BINARY_DIR) / "io_test_tmp" / "checkpoint_file";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string path = (dir / "checkpoint.bin").string();
  ASSERT_EQ(write_checkpoint(path, sample()), CheckpointStatus::kOk);
  Checkpoint b;
  std::string why;
  ASSERT_EQ(read_checkpoint(path, b, why), CheckpointStatus::kOk) << why;
  EXPECT_EQ(encode_checkpoint(b), encode_checkpoint(sample()));
  EXPECT_EQ(read_checkpoint((dir / "none.bin").string(), b, why), CheckpointStatus::kNotFound);
}

TEST(Checkpoint, DamagedFilesAreRefused) {
  const std::string good = encode_checkpoint(sample());
  Checkpoint out;
  std::string why;
  std::string bad = good;
  bad[0] = 'X';
  EXPECT_EQ(decode_checkpoint(bad, out, why), CheckpointStatus::kBadMagic);
  bad = good;
  bad[8] = 99;  // version
  EXPECT_EQ(decode_checkpoint(bad, out, why), CheckpointStatus::kBadVersion);
  bad = good;
  std::swap(bad[12], bad[15]);  // endianness marker
  EXPECT_EQ(decode_checkpoint(bad, out, why), CheckpointStatus::kForeignEndian);
  bad = good;
  bad[good.size() / 2] ^= 0x10;  // a flipped bit inside
  EXPECT_EQ(decode_checkpoint(bad, out, why), CheckpointStatus::kChecksum);
  EXPECT_NE(decode_checkpoint(good.substr(0, good.size() - 9), out, why), CheckpointStatus::kOk);
  EXPECT_EQ(decode_checkpoint("", out, why), CheckpointStatus::kBadMagic);
  EXPECT_EQ(decode_checkpoint(good.substr(0, 10), out, why), CheckpointStatus::kTruncated);
}

std::unique_ptr<Simulation> build_ok(const Scene& s) {
  BuildResult built = Simulation::build(s);
  EXPECT_EQ(built.status, BuildStatus::kOk) << built.message;
  return std::move(built.simulation);
}

// The code of CommonPlaneCache::feature_kind is stored as its int32 value (0-3). Every value reads back as
// itself; a code outside the enum (here 7, with the payload's FNV-1a recomputed so that only the code is
// wrong) is refused as corrupt.
TEST(Checkpoint, CommonPlaneFeatureCodesRoundTripAndBadCodeIsCorrupt) {
  Checkpoint c = sample();
  World::WarmStartState::Plane plane;
  plane.id_a = 3;
  plane.id_b = 4;
  plane.cache.valid = true;
  c.warm.planes = {plane};
  const auto encoded_with = [&](CommonPlaneFeature kind) {
    c.warm.planes[0].cache.feature_kind = kind;
    return encode_checkpoint(c);
  };
  for (int code = 0; code <= static_cast<int>(kLastCommonPlaneFeature); ++code) {
    Checkpoint back;
    std::string why;
    ASSERT_EQ(decode_checkpoint(encoded_with(static_cast<CommonPlaneFeature>(code)), back, why), CheckpointStatus::kOk)
        << why;
    ASSERT_EQ(back.warm.planes.size(), 1u);
    EXPECT_EQ(static_cast<int>(back.warm.planes[0].cache.feature_kind), code);
  }
  // The field's position: the only bytes in which the encodings of codes 0 and 2 differ (the trailer aside).
  const std::string zero = encoded_with(CommonPlaneFeature::kNone);
  const std::string two = encoded_with(CommonPlaneFeature::kOverlapping);
  ASSERT_EQ(zero.size(), two.size());
  const std::size_t trailer = zero.size() - sizeof(std::uint64_t);
  std::vector<std::size_t> at;
  for (std::size_t k = 0; k < trailer; ++k)
    if (zero[k] != two[k]) at.push_back(k);
  ASSERT_EQ(at.size(), 1u);
  std::string bad = zero;
  const std::int32_t seven = 7;
  std::memcpy(&bad[at[0]], &seven, sizeof seven);
  const std::size_t header = 8 + 4 + 4;   // magic, version, byte-order marker
  const std::uint64_t sum = fnv1a(bad.data() + header, trailer - header);
  std::memcpy(&bad[trailer], &sum, sizeof sum);
  Checkpoint out;
  std::string why;
  EXPECT_EQ(decode_checkpoint(bad, out, why), CheckpointStatus::kCorrupt);
  EXPECT_NE(why.find("feature_kind"), std::string::npos) << why;
}

// The checkpoint the runner would write for `sim` (Run::checkpoint without the runner state).
Checkpoint checkpoint_of(const Simulation& sim, const Scene& scene) {
  Checkpoint ck;
  ck.scene_toml = scene_to_toml(scene);
  ck.sim = sim.state();
  ck.world = sim.world().state();
  ck.bodies = sim.world().bodies();
  ck.events = sim.breaks();
  ck.warm = sim.world().warm_start_state();
  return ck;
}

// Same steps, time, and every body's position and velocities to the bit.
bool same_world_bits(const World& a, const World& b) {
  if (a.bodies().size() != b.bodies().size() || a.step_count() != b.step_count() || !same(a.time(), b.time()))
    return false;
  for (std::size_t i = 0; i < a.bodies().size(); ++i) {
    const Body &x = a.bodies()[i], &y = b.bodies()[i];
    if (!same(x.pose.translation, y.pose.translation) || !same(x.velocity, y.velocity) ||
        !same(x.angular_velocity, y.angular_velocity))
      return false;
  }
  return true;
}

// Restoring a Simulation from a decoded checkpoint and stepping on gives the same bits as never
// stopping, with warm start off and on (then the checkpoint carries the warm-start impulses and the
// common-plane caches). With warm start on, a restore that drops that memory must differ: the check that
// the test exercises it.
bool continue_from_checkpoint(bool warm, bool restore_warm) {
  Scene s;
  s.grain.shape = GrainShape::kCube;
  s.grain.size_m = 0.01;
  s.grain.count = 3;
  s.grain.placement = Placement::kStack;
  s.container.cylinder = false;
  s.deposition.enabled = false;
  s.time.dt = 1e-4;
  s.solver.brute_force_pairs = true;
  s.solver.warm_start = warm;
  std::unique_ptr<Simulation> a = build_ok(s), b;
  std::string why;
  for (int i = 0; i < 30; ++i) a->step();  // the stack settles on the plate
  EXPECT_GT(a->world().contacts().size(), 0u);  // so the continuation exercises the contact solver
  const Checkpoint ck = checkpoint_of(*a, s);
  if (warm) {
    EXPECT_FALSE(ck.warm.impulses.empty());
    EXPECT_FALSE(ck.warm.planes.empty());
  }
  Checkpoint back;
  EXPECT_EQ(decode_checkpoint(encode_checkpoint(ck), back, why), CheckpointStatus::kOk) << why;
  EXPECT_EQ(back.warm.impulses.size(), ck.warm.impulses.size());
  EXPECT_EQ(back.warm.planes.size(), ck.warm.planes.size());
  Scene s2;
  apply_scene_toml(s2, back.scene_toml, "checkpoint", "", false);
  b = build_ok(s2);
  // The shapes made by make_body carry rotated planes; the fresh build has the same objects.
  for (std::size_t i = 0; i < back.bodies.size(); ++i)
    if (!back.planes_exact[i]) back.bodies[i].shape = b->world().bodies()[i].shape;
  b->restore(back.sim, back.world, back.bodies, back.events);
  if (restore_warm) b->mutable_world().restore_warm_start(back.warm);
  for (int i = 0; i < 30; ++i) {
    a->step();
    b->step();
  }
  return same_world_bits(a->world(), b->world());
}

TEST(Checkpoint, RestoredSimulationContinuesBitIdentically) { EXPECT_TRUE(continue_from_checkpoint(false, true)); }

TEST(Checkpoint, RestoredSimulationWithWarmStartContinuesBitIdentically) {
  EXPECT_TRUE(continue_from_checkpoint(true, true));
}

TEST(Checkpoint, DroppingTheWarmStartMemoryChangesTheContinuation) {
  EXPECT_FALSE(continue_from_checkpoint(true, false));
}

// Fragments: after a split (make_body halves of a plane split) and with warm start on, every body comes
// back with its stored planes bit for bit and the continuation is bit-identical. (Here from_faces already
// reproduces the halves' planes; the reader's adopt_face_planes covers shapes where it does not, tested in
// tests/geometry/polyhedron_test.cpp.)
TEST(Checkpoint, ContinuationAfterASplitIsBitIdentical) {
  Scene s;
  s.grain.vertices = 20;
  s.grain.size_m = 0.01;
  s.grain.count = 1;
  s.container.cylinder = false;
  s.deposition.enabled = false;
  s.time.dt = 1e-4;
  s.solver.brute_force_pairs = true;
  s.solver.warm_start = true;
  std::unique_ptr<Simulation> a = build_ok(s), b;
  ASSERT_TRUE(a);
  std::string why;
  for (int i = 0; i < 20; ++i) a->step();
  // Split the grain through its centroid by a tilted plane; both halves keep its velocities.
  const Body parent = a->world().bodies()[0];
  const ConvexPolyhedron world_shape = parent.shape->transformed(parent.pose);
  const SplitResult sr = split_by_plane(world_shape, Vec3(0.3, 0.2, 1.0), parent.pose.translation);
  ASSERT_EQ(sr.status, SplitStatus::kOk);
  Body lo, hi;
  ASSERT_TRUE(make_body(sr.below, 2500.0, lo));
  ASSERT_TRUE(make_body(sr.above, 2500.0, hi));
  lo.velocity = hi.velocity = parent.velocity;
  a->mutable_world().replace_with_pair(0, lo, hi);
  for (int i = 0; i < 20; ++i) a->step();
  ASSERT_GT(a->world().contacts().size(), 0u);
  const Checkpoint ck = checkpoint_of(*a, s);
  Checkpoint back;
  ASSERT_EQ(decode_checkpoint(encode_checkpoint(ck), back, why), CheckpointStatus::kOk) << why;
  for (std::size_t i = 0; i < back.bodies.size(); ++i) {
    EXPECT_TRUE(back.planes_exact[i]) << "body " << i;
    for (int f = 0; f < back.bodies[i].shape->face_count(); ++f) {
      EXPECT_TRUE(same(back.bodies[i].shape->face_normal(f), ck.bodies[i].shape->face_normal(f)));
      EXPECT_TRUE(same(back.bodies[i].shape->face_offset(f), ck.bodies[i].shape->face_offset(f)));
    }
  }
  Scene s2;
  apply_scene_toml(s2, back.scene_toml, "checkpoint", "", false);
  b = build_ok(s2);
  ASSERT_TRUE(b);
  b->restore(back.sim, back.world, back.bodies, back.events);
  b->mutable_world().restore_warm_start(back.warm);
  for (int i = 0; i < 40; ++i) {
    a->step();
    b->step();
  }
  EXPECT_TRUE(same_world_bits(a->world(), b->world()));
}

}  // namespace
}  // namespace crush::io
