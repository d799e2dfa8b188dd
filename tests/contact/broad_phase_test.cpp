// Broad phase: exact equality of the pair set with the O(N^2) reference on random, clustered,
// touching and degenerate scenes; the stateful sweep against the stateless one over steps with
// motion, splits and removals; bad input.
#include "solver/contact/broad_phase.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "solver/common/rng.h"

namespace crush {
namespace {

using Pairs = std::vector<OverlapPair>;

Aabb box_at(const Vec3& centre, const Vec3& half) { return Aabb{centre - half, centre + half}; }

// Centres uniform in a cube of side `side`, cubes of edge uniform in [d_lo, d_hi].
std::vector<Aabb> uniform_scene(Rng& rng, int n, double side, double d_lo, double d_hi) {
  std::vector<Aabb> boxes;
  for (int i = 0; i < n; ++i) {
    const Vec3 c(rng.uniform(0.0, side), rng.uniform(0.0, side), rng.uniform(0.0, side));
    const double d = rng.uniform(d_lo, d_hi);
    // Slightly different extents per axis so that the boxes are not all cubes.
    boxes.push_back(box_at(c, 0.5 * d * Vec3(1.0, rng.uniform(0.7, 1.0), rng.uniform(0.7, 1.0))));
  }
  return boxes;
}

// Half whole grains (edge 0.8..1.2), half fragments of edge 0.01..1 skewed to the small end: 1:100.
std::vector<Aabb> mixed_scene(Rng& rng, int n, double side) {
  std::vector<Aabb> boxes;
  for (int i = 0; i < n; ++i) {
    const Vec3 c(rng.uniform(0.0, side), rng.uniform(0.0, side), rng.uniform(0.0, side));
    double d;
    if (rng.uniform() < 0.5) {
      d = rng.uniform(0.8, 1.2);
    } else {
      const double u = rng.uniform();
      d = 0.01 + 0.99 * u * u * u;
    }
    boxes.push_back(box_at(c, Vec3::Constant(0.5 * d)));
  }
  return boxes;
}

void expect_same_as_brute_force(const std::vector<Aabb>& boxes, const BroadPhaseOptions& options = {}) {
  Pairs expected, got;
  ASSERT_EQ(find_overlapping_pairs_brute_force(boxes, expected), BroadPhaseStatus::kOk);
  ASSERT_EQ(find_overlapping_pairs(boxes, got, options), BroadPhaseStatus::kOk);
  // Every scene used here is dense enough to have pairs; an empty list would make the check vacuous.
  EXPECT_GE(expected.size(), boxes.size() / 2);
  EXPECT_EQ(got, expected) << "n = " << boxes.size() << ", pairs expected " << expected.size()
                           << ", got " << got.size();
}

TEST(BroadPhase, BoxesOverlapIsInclusive) {
  const Aabb a{Vec3(0, 0, 0), Vec3(1, 1, 1)};
  EXPECT_TRUE(boxes_overlap(a, Aabb{Vec3(1, 0, 0), Vec3(2, 1, 1)}));          // shared face
  EXPECT_TRUE(boxes_overlap(a, Aabb{Vec3(1, 1, 1), Vec3(2, 2, 2)}));          // shared corner
  EXPECT_TRUE(boxes_overlap(a, Aabb{Vec3(0.5, 0.5, 0.5), Vec3(0.5, 0.5, 0.5)}));  // point inside
  EXPECT_FALSE(boxes_overlap(a, Aabb{Vec3(std::nextafter(1.0, 2.0), 0, 0), Vec3(2, 1, 1)}));
  EXPECT_FALSE(boxes_overlap(a, Aabb{Vec3(0, 0, -2), Vec3(1, 1, std::nextafter(0.0, -1.0))}));
}

TEST(BroadPhase, SweepAxisHasTheLargestSpread) {
  std::vector<Aabb> boxes;
  for (int i = 0; i < 10; ++i) boxes.push_back(box_at(Vec3(0.1 * i, 3.0 * i, -0.2 * i), Vec3::Constant(0.5)));
  Vec3 var;
  EXPECT_EQ(choose_sweep_axis(boxes, &var), 1);
  // Centres 3i, i = 0..9: population variance 9 * (99 / 12) = 74.25. The one-pass sums of ten
  // values round at ~1e-14 relative; allow 1e-12 absolute on a value of ~74.
  constexpr double kVarianceTolerance = 1e-12;
  EXPECT_NEAR(var[1], 74.25, kVarianceTolerance);
  EXPECT_EQ(choose_sweep_axis({}), 0);
}

TEST(BroadPhase, EmptyOneAndTwoBoxes) {
  Pairs out{{7, 8}};
  EXPECT_EQ(find_overlapping_pairs({}, out), BroadPhaseStatus::kOk);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(find_overlapping_pairs({box_at(Vec3::Zero(), Vec3::Ones())}, out), BroadPhaseStatus::kOk);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(find_overlapping_pairs({box_at(Vec3::Zero(), Vec3::Ones()), box_at(Vec3(1.5, 0, 0), Vec3::Ones())}, out),
            BroadPhaseStatus::kOk);
  EXPECT_EQ(out, (Pairs{{0, 1}}));
  EXPECT_EQ(find_overlapping_pairs({box_at(Vec3::Zero(), Vec3::Ones()), box_at(Vec3(2.5, 0, 0), Vec3::Ones())}, out),
            BroadPhaseStatus::kOk);
  EXPECT_TRUE(out.empty());
  SweepAndPrune sap;
  EXPECT_EQ(sap.update({}, out), BroadPhaseStatus::kOk);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(sap.update({box_at(Vec3::Zero(), Vec3::Ones())}, out), BroadPhaseStatus::kOk);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(sap.update({box_at(Vec3::Zero(), Vec3::Ones()), box_at(Vec3(0, 0, 2), Vec3::Ones())}, out),
            BroadPhaseStatus::kOk);
  EXPECT_EQ(out, (Pairs{{0, 1}}));  // touching faces at z = 1
  EXPECT_EQ(sap.update({}, out), BroadPhaseStatus::kOk);  // all removed
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(sap.update({box_at(Vec3::Zero(), Vec3::Ones()), box_at(Vec3(0, 1, 0), Vec3::Ones())}, out),
            BroadPhaseStatus::kOk);
  EXPECT_EQ(out, (Pairs{{0, 1}}));
}

TEST(BroadPhase, UniformSizesMatchBruteForce) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    Rng rng(seed);
    // ~ 3 pairs per box: dense enough that most boxes have neighbours.
    expect_same_as_brute_force(uniform_scene(rng, 2000, 14.0, 0.5, 1.5));
  }
}

TEST(BroadPhase, SizeMixOneToHundredMatchesBruteForce) {
  for (std::uint64_t seed : {11u, 12u, 13u}) {
    Rng rng(seed);
    expect_same_as_brute_force(mixed_scene(rng, 3000, 12.0));
  }
}

TEST(BroadPhase, ColumnLayoutsAndPlainSweepAgree) {
  Rng rng(21);
  const std::vector<Aabb> boxes = mixed_scene(rng, 1500, 9.0);
  for (double width : {0.05, 0.5, 1.0, 2.0, 8.0, 1e6}) {
    BroadPhaseOptions options;
    options.column_width_per_mean_extent = width;
    SCOPED_TRACE(width);
    expect_same_as_brute_force(boxes, options);
  }
  BroadPhaseOptions plain;
  plain.use_columns = false;
  expect_same_as_brute_force(boxes, plain);
}

TEST(BroadPhase, ColumnsCutTheCandidatesOfADenseScene) {
  Rng rng(22);
  const std::vector<Aabb> boxes = uniform_scene(rng, 4000, 16.0, 0.8, 1.2);
  Pairs with_columns, plain_pairs;
  BroadPhaseStats stats_columns, stats_plain;
  BroadPhaseOptions plain;
  plain.use_columns = false;
  ASSERT_EQ(find_overlapping_pairs(boxes, with_columns, {}, &stats_columns), BroadPhaseStatus::kOk);
  ASSERT_EQ(find_overlapping_pairs(boxes, plain_pairs, plain, &stats_plain), BroadPhaseStatus::kOk);
  EXPECT_EQ(with_columns, plain_pairs);
  EXPECT_GT(stats_columns.columns, 1);
  EXPECT_EQ(stats_plain.columns, 1);
  EXPECT_EQ(stats_plain.column_entries, 4000);
  // A slab of edge ~1 across a 16 x 16 section holds ~4000/16 = 250 boxes; a column of width ~2
  // holds ~4 per unit length. Expect at least a 10x cut (measured ~30x).
  EXPECT_LT(10 * stats_columns.candidate_tests, stats_plain.candidate_tests);
}

// Fragments flying off must not stretch the column grid over empty space: the grid follows the bulk.
TEST(BroadPhase, FarOutliersKeepTheColumnsTight) {
  Rng rng(23);
  std::vector<Aabb> boxes = uniform_scene(rng, 4000, 16.0, 0.8, 1.2);
  BroadPhaseStats bulk_stats;
  Pairs pairs;
  ASSERT_EQ(find_overlapping_pairs(boxes, pairs, {}, &bulk_stats), BroadPhaseStatus::kOk);
  boxes.push_back(box_at(Vec3(1e5, -1e5, 8.0), Vec3::Constant(0.5)));
  boxes.push_back(box_at(Vec3(-3e4, 8.0, 2e5), Vec3::Constant(0.01)));
  boxes.push_back(box_at(Vec3(-3e4, 8.0, 2e5), Vec3::Constant(0.02)));  // overlaps the previous one
  BroadPhaseStats stats;
  ASSERT_EQ(find_overlapping_pairs(boxes, pairs, {}, &stats), BroadPhaseStatus::kOk);
  EXPECT_EQ(pairs.back(), (OverlapPair{4001, 4002}));
  expect_same_as_brute_force(boxes);
  // Without the bulk bounds the 1e5-wide bounding box would leave the bulk in one column and the
  // candidates would grow ~30x (see ColumnsCutTheCandidatesOfADenseScene); allow 50% for the
  // edge columns.
  EXPECT_GE(stats.columns, bulk_stats.columns / 2);
  EXPECT_LT(stats.candidate_tests, bulk_stats.candidate_tests * 3 / 2);
}

TEST(BroadPhase, ClusteredBoxesMatchBruteForce) {
  Rng rng(31);
  std::vector<Aabb> boxes;
  std::vector<Vec3> centres;
  for (int c = 0; c < 6; ++c) centres.emplace_back(rng.uniform(0, 50), rng.uniform(0, 50), rng.uniform(0, 50));
  for (int i = 0; i < 2500; ++i) {
    const Vec3& c = centres[rng.below(centres.size())];
    const Vec3 p = c + 2.0 * Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    boxes.push_back(box_at(p, Vec3::Constant(rng.uniform(0.005, 0.5))));
  }
  // Coincident copies and a far outlier that stretches the domain.
  for (int i = 0; i < 20; ++i) boxes.push_back(boxes[static_cast<std::size_t>(i)]);
  boxes.push_back(box_at(Vec3(1e4, -1e4, 3e3), Vec3::Constant(1.0)));
  expect_same_as_brute_force(boxes);
}

// k^3 unit cubes on the integer lattice: every pair at max-norm distance 1 touches exactly.
TEST(BroadPhase, ExactlyTouchingLattice) {
  const int k = 5;
  std::vector<Aabb> boxes;
  for (int x = 0; x < k; ++x)
    for (int y = 0; y < k; ++y)
      for (int z = 0; z < k; ++z) boxes.push_back(Aabb{Vec3(x, y, z), Vec3(x + 1, y + 1, z + 1)});
  // 13 half-directions: 3 axes (k-1)k^2, 6 face diagonals (k-1)^2 k, 4 body diagonals (k-1)^3.
  const std::size_t expected_count = 3 * 4 * 25 + 6 * 16 * 5 + 4 * 64;  // 1036 for k = 5
  Pairs out;
  for (double width : {0.5, 1.0, 2.0, 3.0}) {
    BroadPhaseOptions options;
    options.column_width_per_mean_extent = width;
    ASSERT_EQ(find_overlapping_pairs(boxes, out, options), BroadPhaseStatus::kOk);
    EXPECT_EQ(out.size(), expected_count) << "width factor " << width;
    expect_same_as_brute_force(boxes, options);
  }
  // Shrink one cube by one ulp: it loses all its contacts with the 26 neighbours.
  const std::size_t centre = static_cast<std::size_t>((2 * k + 2) * k + 2);
  boxes[centre].lo = boxes[centre].lo.unaryExpr([](double v) { return std::nextafter(v, 10.0); });
  boxes[centre].hi = boxes[centre].hi.unaryExpr([](double v) { return std::nextafter(v, -10.0); });
  ASSERT_EQ(find_overlapping_pairs(boxes, out), BroadPhaseStatus::kOk);
  EXPECT_EQ(out.size(), expected_count - 26);
  expect_same_as_brute_force(boxes);
}

TEST(BroadPhase, DegenerateBoxesMatchBruteForce) {
  Rng rng(41);
  std::vector<Aabb> boxes;
  for (int i = 0; i < 800; ++i) {
    const Vec3 p(std::floor(rng.uniform(0, 8)), std::floor(rng.uniform(0, 8)), std::floor(rng.uniform(0, 8)));
    switch (rng.below(4)) {
      case 0: boxes.push_back(Aabb{p, p}); break;                                    // a point (on lattice)
      case 1: boxes.push_back(Aabb{p, p + Vec3(1, 1, 0)}); break;                    // flat square
      case 2: boxes.push_back(Aabb{p, p + Vec3(0, 0, 2)}); break;                    // segment
      default: boxes.push_back(Aabb{p, p + Vec3::Ones()}); break;                    // unit cube
    }
  }
  expect_same_as_brute_force(boxes);
  // All boxes degenerate and coincident.
  std::vector<Aabb> points(50, Aabb{Vec3(1, 2, 3), Vec3(1, 2, 3)});
  Pairs out;
  ASSERT_EQ(find_overlapping_pairs(points, out), BroadPhaseStatus::kOk);
  EXPECT_EQ(out.size(), 50u * 49u / 2u);
  expect_same_as_brute_force(points);
}

TEST(BroadPhase, BadInputGivesANamedStatus) {
  std::vector<Aabb> boxes(5, Aabb{Vec3::Zero(), Vec3::Ones()});
  Pairs out{{0, 1}};
  int bad = 0;
  EXPECT_EQ(validate_boxes(boxes, &bad), BroadPhaseStatus::kOk);
  EXPECT_EQ(bad, -1);

  boxes[3].lo.y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(validate_boxes(boxes, &bad), BroadPhaseStatus::kNonFiniteBox);
  EXPECT_EQ(bad, 3);
  EXPECT_EQ(find_overlapping_pairs(boxes, out), BroadPhaseStatus::kNonFiniteBox);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(find_overlapping_pairs_brute_force(boxes, out), BroadPhaseStatus::kNonFiniteBox);

  boxes[3] = Aabb{Vec3::Zero(), Vec3::Ones()};
  boxes[4].hi.z() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(validate_boxes(boxes, &bad), BroadPhaseStatus::kNonFiniteBox);
  EXPECT_EQ(bad, 4);

  boxes[4] = Aabb{Vec3::Zero(), Vec3::Ones()};
  boxes[1].lo.x() = 2.0;  // lo > hi
  EXPECT_EQ(validate_boxes(boxes, &bad), BroadPhaseStatus::kInvertedBox);
  EXPECT_EQ(bad, 1);
  out = {{0, 1}};
  EXPECT_EQ(find_overlapping_pairs(boxes, out), BroadPhaseStatus::kInvertedBox);
  EXPECT_TRUE(out.empty());

  SweepAndPrune sap;
  EXPECT_EQ(sap.update(boxes, out), BroadPhaseStatus::kInvertedBox);
  EXPECT_TRUE(out.empty());
  boxes[1].lo.x() = 0.0;
  EXPECT_EQ(sap.update(boxes, out), BroadPhaseStatus::kOk);
  EXPECT_EQ(out.size(), 10u);  // all 5 coincident boxes overlap
  EXPECT_STREQ(to_string(BroadPhaseStatus::kInvertedBox), "inverted_box");
  EXPECT_STREQ(to_string(BroadPhaseStatus::kNonFiniteBox), "non_finite_box");
}

TEST(BroadPhase, TooManyPairsIsANamedStatus) {
  const std::vector<Aabb> boxes(200, Aabb{Vec3::Zero(), Vec3::Ones()});  // 19900 pairs
  BroadPhaseOptions options;
  options.max_pairs = 19900;
  Pairs out;
  EXPECT_EQ(find_overlapping_pairs(boxes, out, options), BroadPhaseStatus::kOk);
  EXPECT_EQ(out.size(), 19900u);
  options.max_pairs = 19899;
  EXPECT_EQ(find_overlapping_pairs(boxes, out, options), BroadPhaseStatus::kTooManyPairs);
  EXPECT_TRUE(out.empty());
  SweepAndPrune sap(options);
  EXPECT_EQ(sap.update(boxes, out), BroadPhaseStatus::kTooManyPairs);
  EXPECT_TRUE(out.empty());
  EXPECT_STREQ(to_string(BroadPhaseStatus::kTooManyPairs), "too_many_pairs");
}

// A stepping loop: random motion every step, splits (parent replaced, new index appended) and
// removals (swap with the last, pop), checked against the stateless call every step.
TEST(BroadPhase, StatefulMatchesStatelessOverSteps) {
  Rng rng(51);
  std::vector<Aabb> boxes = mixed_scene(rng, 2000, 11.0);
  SweepAndPrune sap;
  Pairs incremental, fresh;
  int coherent_steps = 0;
  std::int64_t total_shifts = 0;
  for (int step = 0; step < 40; ++step) {
    for (Aabb& b : boxes) {
      const Vec3 move = 0.02 * Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
      b.lo += move;
      b.hi += move;
    }
    if (step % 3 == 1) {  // split three grains along x
      for (int s = 0; s < 3; ++s) {
        const std::size_t parent = rng.below(boxes.size());
        const Aabb whole = boxes[parent];
        const double mid = 0.5 * (whole.lo.x() + whole.hi.x());
        boxes[parent].hi.x() = mid;
        boxes.push_back(Aabb{Vec3(mid, whole.lo.y(), whole.lo.z()), whole.hi});
      }
    }
    if (step % 4 == 2) {  // remove two grains
      for (int r = 0; r < 2; ++r) {
        const std::size_t victim = rng.below(boxes.size());
        boxes[victim] = boxes.back();
        boxes.pop_back();
      }
    }
    ASSERT_EQ(sap.update(boxes, incremental), BroadPhaseStatus::kOk);
    ASSERT_EQ(find_overlapping_pairs(boxes, fresh), BroadPhaseStatus::kOk);
    ASSERT_EQ(incremental, fresh) << "step " << step;
    if (step == 0) {
      EXPECT_TRUE(sap.last_stats().full_sort);
    }
    if (!sap.last_stats().full_sort) ++coherent_steps;
    total_shifts += sap.last_stats().insertion_shifts;
  }
  // Small motions, a few splits and removals: every step after the first stays incremental.
  EXPECT_EQ(coherent_steps, 39);
  EXPECT_GT(total_shifts, 0);
  Pairs brute;
  ASSERT_EQ(find_overlapping_pairs_brute_force(boxes, brute), BroadPhaseStatus::kOk);
  EXPECT_EQ(incremental, brute);
}

TEST(BroadPhase, StatefulSurvivesReindexingAxisSwitchAndShrinking) {
  Rng rng(61);
  // Stretched along x: x is the sweep axis.
  std::vector<Aabb> boxes;
  for (int i = 0; i < 1000; ++i) {
    boxes.push_back(box_at(Vec3(rng.uniform(0, 60), rng.uniform(0, 6), rng.uniform(0, 6)), Vec3::Constant(0.5)));
  }
  SweepAndPrune sap;
  Pairs a, b;
  ASSERT_EQ(sap.update(boxes, a), BroadPhaseStatus::kOk);
  EXPECT_EQ(sap.axis(), 0);
  // Reverse the indexing completely: valid, but too many moves for the insertion sort budget.
  std::vector<Aabb> reversed(boxes.rbegin(), boxes.rend());
  ASSERT_EQ(sap.update(reversed, a), BroadPhaseStatus::kOk);
  ASSERT_EQ(find_overlapping_pairs(reversed, b), BroadPhaseStatus::kOk);
  EXPECT_EQ(a, b);
  EXPECT_TRUE(sap.last_stats().full_sort);
  // Rotate the scene so it stretches along z: the axis switches.
  for (Aabb& box : reversed) {
    box.lo = Vec3(box.lo.z(), box.lo.y(), box.lo.x());
    box.hi = Vec3(box.hi.z(), box.hi.y(), box.hi.x());
  }
  ASSERT_EQ(sap.update(reversed, a), BroadPhaseStatus::kOk);
  EXPECT_EQ(sap.axis(), 2);
  ASSERT_EQ(find_overlapping_pairs(reversed, b), BroadPhaseStatus::kOk);
  EXPECT_EQ(a, b);
  // Shrink to 10 boxes, grow back with new ones.
  reversed.resize(10);
  ASSERT_EQ(sap.update(reversed, a), BroadPhaseStatus::kOk);
  ASSERT_EQ(find_overlapping_pairs(reversed, b), BroadPhaseStatus::kOk);
  EXPECT_EQ(a, b);
  for (int i = 0; i < 500; ++i) {
    reversed.push_back(box_at(Vec3(rng.uniform(0, 6), rng.uniform(0, 6), rng.uniform(0, 60)), Vec3::Constant(0.4)));
  }
  ASSERT_EQ(sap.update(reversed, a), BroadPhaseStatus::kOk);
  EXPECT_FALSE(sap.last_stats().full_sort);  // new indices are merged in, not a full re-sort
  ASSERT_EQ(find_overlapping_pairs_brute_force(reversed, b), BroadPhaseStatus::kOk);
  EXPECT_EQ(a, b);
  sap.reset();
  ASSERT_EQ(sap.update(reversed, a), BroadPhaseStatus::kOk);
  EXPECT_TRUE(sap.last_stats().full_sort);
  EXPECT_EQ(a, b);
}

TEST(BroadPhase, OutputIndependentOfThreadCount) {
  Rng rng(71);
  const std::vector<Aabb> boxes = mixed_scene(rng, 20000, 24.0);
  Pairs serial, parallel;
  BroadPhaseOptions threaded;
  threaded.threads = 2;
  ASSERT_EQ(find_overlapping_pairs(boxes, serial), BroadPhaseStatus::kOk);
  ASSERT_EQ(find_overlapping_pairs(boxes, parallel, threaded), BroadPhaseStatus::kOk);
  EXPECT_GT(serial.size(), boxes.size());
  EXPECT_EQ(serial, parallel);
  // Too many boxes for brute force in a test: the plain one-axis sweep is the independent check here.
  BroadPhaseOptions plain;
  plain.use_columns = false;
  ASSERT_EQ(find_overlapping_pairs(boxes, parallel, plain), BroadPhaseStatus::kOk);
  EXPECT_EQ(serial, parallel);
  SweepAndPrune sap(threaded);
  ASSERT_EQ(sap.update(boxes, parallel), BroadPhaseStatus::kOk);
  EXPECT_EQ(serial, parallel);
  // Same input, same bits: a second call gives the same list.
  ASSERT_EQ(find_overlapping_pairs(boxes, parallel), BroadPhaseStatus::kOk);
  EXPECT_EQ(serial, parallel);
}

}  // namespace
}  // namespace crush
