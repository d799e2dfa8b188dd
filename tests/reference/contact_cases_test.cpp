// The test pairs of contact-check and contact-stability (reference/contact_cases.h): the case and sweep tables,
// determinism, the targets the pairs are placed at, and flat grains that cannot overlap as deeply as a case
// asks (placed shallower and counted instead of failing).
#include "reference/contact_cases.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace crush::ref {
namespace {

namespace tol = contact_case_tol;

TEST(ContactCases, NamesInOutputOrder) {
  EXPECT_EQ(contact_case_names(), (std::vector<std::string>{"separated", "shallow", "deep", "face_face", "touching",
                                                             "edge_edge", "edge_face", "sliver", "size_ratio", "far",
                                                             "warm"}));
  EXPECT_EQ(stability_sweep_names(), (std::vector<std::string>{"overlap_depth", "face_angle", "sliver_thickness",
                                                                "size_ratio", "origin_distance"}));
}

ContactCaseOptions small(const Vec3& half_axes, int vertices) {
  ContactCaseOptions o;
  o.pairs = 3;
  o.seed = 5;
  o.vertices = vertices;
  o.half_axes = half_axes;
  return o;
}

TEST(ContactCases, EveryCaseHasItsPairsAtItsTarget) {
  std::vector<ContactCaseSet> cases;
  std::string why;
  ASSERT_EQ(make_contact_cases(small(Vec3(1.0, 0.9, 0.85), 12), cases, why), CaseStatus::kOk) << why;
  ASSERT_EQ(cases.size(), contact_case_names().size());
  for (std::size_t k = 0; k < cases.size(); ++k) {
    EXPECT_EQ(cases[k].name, contact_case_names()[k]);
    EXPECT_EQ(cases[k].pairs.size(), 3u) << cases[k].name;
    EXPECT_EQ(cases[k].reduced_depth_pairs, 0) << cases[k].name;   // these grains reach every target
    for (const ContactPairCase& p : cases[k].pairs) EXPECT_EQ(p.oracle.status, ContactStatus::kOk);
  }
  // The random regimes at their target gap (the offset search stops within kTargetSlack of the length scale).
  const auto at_target = [&](const ContactCaseSet& set, double target) {
    for (const ContactPairCase& p : set.pairs) EXPECT_NEAR(p.oracle.gap / p.d, target, 1e-11) << set.name;
  };
  at_target(cases[0], tol::kSeparatedGap);
  at_target(cases[1], tol::kShallowGap);
  at_target(cases[2], tol::kDeepGap);
  EXPECT_TRUE(cases[4].absolute_gap_error);   // touching
  // warm: the shallow pairs one step later, with the previous poses kept.
  for (std::size_t i = 0; i < cases[10].pairs.size(); ++i) {
    const ContactPairCase& w = cases[10].pairs[i];
    EXPECT_TRUE(w.has_previous);
    EXPECT_EQ(w.prev_pose_b.translation, cases[1].pairs[i].pose_b.translation);
    EXPECT_NE(w.pose_b.translation, w.prev_pose_b.translation);
  }
}

TEST(ContactCases, SameSeedSamePairs) {
  std::vector<ContactCaseSet> a, b, c;
  std::string why;
  ASSERT_EQ(make_contact_cases(small(Vec3(1.0, 0.9, 0.85), 10), a, why), CaseStatus::kOk) << why;
  ASSERT_EQ(make_contact_cases(small(Vec3(1.0, 0.9, 0.85), 10), b, why), CaseStatus::kOk) << why;
  ContactCaseOptions other = small(Vec3(1.0, 0.9, 0.85), 10);
  other.seed = 6;
  ASSERT_EQ(make_contact_cases(other, c, why), CaseStatus::kOk) << why;
  EXPECT_EQ(pair_geometry_hash(a), pair_geometry_hash(b));
  EXPECT_NE(pair_geometry_hash(a), pair_geometry_hash(c));
}

// Flat 100-vertex grains (0.16 thick against d ~ 2) cannot overlap by 0.2 d along most directions: those deep
// pairs are placed at kReachableDepthFraction of their overlap at coincident centroids, counted, and every case
// still builds. A reduced pair overlaps, less deeply than the target.
TEST(ContactCases, FlatGrainsArePlacedAsDeepAsTheyCanBeAndCounted) {
  ContactCaseOptions o = small(Vec3(1.0, 1.0, 0.08), 100);
  o.pairs = 6;
  std::vector<ContactCaseSet> cases;
  std::string why;
  ASSERT_EQ(make_contact_cases(o, cases, why), CaseStatus::kOk) << why;
  const ContactCaseSet& deep = cases[2];
  ASSERT_EQ(deep.name, "deep");
  int reduced = 0;
  for (const ContactPairCase& p : deep.pairs) {
    if (p.depth_reduced) {
      ++reduced;
      EXPECT_LT(p.oracle.gap, 0.0);
      EXPECT_GT(p.oracle.gap / p.d, tol::kDeepGap);
    } else {
      EXPECT_NEAR(p.oracle.gap / p.d, tol::kDeepGap, 1e-11);
    }
  }
  EXPECT_EQ(reduced, deep.reduced_depth_pairs);
  EXPECT_GT(deep.reduced_depth_pairs, 0);
  // The separated pairs are never reduced (apart is always reachable).
  EXPECT_EQ(cases[0].reduced_depth_pairs, 0);
}

TEST(ContactCases, StabilitySweepsHaveEveryCell) {
  ContactCaseOptions o = small(Vec3(1.0, 0.9, 0.85), 10);
  o.pairs = 1;
  std::vector<StabilitySweep> sweeps;
  std::string why;
  ASSERT_EQ(make_stability_sweeps(o, sweeps, why), CaseStatus::kOk) << why;
  ASSERT_EQ(sweeps.size(), stability_sweep_names().size());
  for (const StabilitySweep& sw : sweeps) {
    EXPECT_FALSE(sw.unit.empty());
    EXPECT_FALSE(sw.setup.empty());
    ASSERT_EQ(sw.cells.size(), sw.values.size()) << sw.name;
    ASSERT_EQ(sw.overlap.size(), sw.values.size()) << sw.name;
    for (const ContactCaseSet& cell : sw.cells) EXPECT_EQ(cell.pairs.size(), 1u) << cell.name;
  }
  EXPECT_EQ(sweeps[0].overlap, sweeps[0].values);   // overlap_depth: the value is the overlap
}

}  // namespace
}  // namespace crush::ref
