// fragment_grain: the binary path is split_grain bit for bit; cells tile the grain into any number of
// fragments; bad cells are refused by name (sliver, empty cell, cells that do not tile).
#include "solver/breakage/fragmentation.h"

#include <cmath>

#include <gtest/gtest.h>

#include "breakage_test_shapes.h"
#include "solver/breakage/breakage_tolerances.h"

namespace crush {
namespace {

TEST(Fragmentation, BinaryPathIsSplitGrainBitForBit) {
  const ConvexPolyhedron g = test::make_random_grain(20, 3, Vec3(1.0, 0.9, 0.85));
  const Mat3 R = Eigen::AngleAxisd(0.7, Vec3(0, 1, 1).normalized()).toRotationMatrix();
  BreakDecision d;
  d.breaks = true;
  d.plane_normal = Vec3(0.3, 0.4, 0.866).normalized();
  const Vec3 v(1, 2, 3), w(0.1, -0.2, 0.3);
  const GrainSplit s = split_grain(g, v, w, 1, R * d.plane_normal, 0.0, VelocityInheritance::kRigidConsistent, 2.0);
  const GrainFragments f = fragment_grain(g, v, w, 1, d, R, 0.0, VelocityInheritance::kRigidConsistent, 2.0);
  ASSERT_EQ(s.status, BreakageStatus::kOk);
  ASSERT_EQ(f.status, BreakageStatus::kOk);
  ASSERT_EQ(f.children.size(), 2u);
  EXPECT_EQ(f.cut_area, s.cut_area);
  for (int k = 0; k < 2; ++k) {
    const ChildGrain& a = s.children[static_cast<std::size_t>(k)];
    const ChildGrain& b = f.children[static_cast<std::size_t>(k)];
    EXPECT_EQ(a.shape.vertices(), b.shape.vertices());
    EXPECT_EQ(a.shape.face_lists(), b.shape.face_lists());
    EXPECT_EQ(a.velocity, b.velocity);
    EXPECT_EQ(a.mass.volume, b.mass.volume);
  }
}

// Four octant-like cells from two planes through the centroid: four fragments, volumes adding up, new
// surface = the two full cuts.
TEST(Fragmentation, CellsOfTwoPlanesGiveFourFragments) {
  const ConvexPolyhedron box = test::make_box(2.0, 2.0, 2.0);
  BreakDecision d;
  d.breaks = true;
  const Vec3 x = Vec3::UnitX(), y = Vec3::UnitY();
  d.cells = {{{x, 0.0}, {y, 0.0}}, {{-x, 0.0}, {y, 0.0}}, {{x, 0.0}, {-y, 0.0}}, {{-x, 0.0}, {-y, 0.0}}};
  const GrainFragments f = fragment_grain(box, Vec3::Zero(), Vec3::Zero(), 0, d, Mat3::Identity(), 0.0);
  ASSERT_EQ(f.status, BreakageStatus::kOk);
  ASSERT_EQ(f.children.size(), 4u);
  for (const ChildGrain& c : f.children) {
    EXPECT_NEAR(c.mass.volume, 2.0, 1e-12);
    EXPECT_EQ(c.generation, 1);
  }
  EXPECT_NEAR(f.cut_area, 8.0, 1e-12);  // two 2 x 2 sections
}

// A bound that misses the grain on its kept side leaves the piece whole.
TEST(Fragmentation, BoundOutsideTheGrainKeepsThePiece) {
  const ConvexPolyhedron box = test::make_box(2.0, 2.0, 2.0);
  BreakDecision d;
  d.cells = {{{Vec3::UnitX(), 0.0}, {Vec3::UnitZ(), 5.0}}, {{-Vec3::UnitX(), 0.0}}};
  const GrainFragments f = fragment_grain(box, Vec3::Zero(), Vec3::Zero(), 0, d, Mat3::Identity(), 0.0);
  ASSERT_EQ(f.status, BreakageStatus::kOk);
  EXPECT_NEAR(f.children[0].mass.volume, 4.0, 1e-12);
}

TEST(Fragmentation, BadCellsAreRefusedByName) {
  const ConvexPolyhedron box = test::make_box(2.0, 2.0, 2.0);
  const Vec3 x = Vec3::UnitX();
  BreakDecision d;
  // A sliver: a cut 1e-8 from the face (volume 4e-8 of 8, below tol::kSliverVolumeRel).
  d.cells = {{{x, 1.0 - 1e-8}}, {{-x, -(1.0 - 1e-8)}}};
  EXPECT_EQ(fragment_grain(box, Vec3::Zero(), Vec3::Zero(), 0, d, Mat3::Identity(), 0.0).status,
            BreakageStatus::kSliverFragment);
  // A cell beyond the grain.
  d.cells = {{{-x, -5.0}}, {{x, 0.0}}};
  EXPECT_EQ(fragment_grain(box, Vec3::Zero(), Vec3::Zero(), 0, d, Mat3::Identity(), 0.0).status,
            BreakageStatus::kEmptyFragmentCell);
  // Overlapping cells: the volumes add up to more than the grain.
  d.cells = {{{x, 0.5}}, {{-x, 0.0}}};
  const GrainFragments over = fragment_grain(box, Vec3::Zero(), Vec3::Zero(), 0, d, Mat3::Identity(), 0.0);
  EXPECT_EQ(over.status, BreakageStatus::kCellsDoNotTile);
  EXPECT_TRUE(over.children.empty());
  // A single cell is no event.
  d.cells = {{{x, 0.0}}};
  EXPECT_EQ(fragment_grain(box, Vec3::Zero(), Vec3::Zero(), 0, d, Mat3::Identity(), 0.0).status,
            BreakageStatus::kCellsDoNotTile);
  // A zero normal.
  d.cells = {{{Vec3::Zero(), 0.0}}, {{x, 0.0}}};
  const GrainFragments z = fragment_grain(box, Vec3::Zero(), Vec3::Zero(), 0, d, Mat3::Identity(), 0.0);
  EXPECT_EQ(z.status, BreakageStatus::kSplitRefused);
  EXPECT_EQ(z.split_status, SplitStatus::kInvalidPlane);
  // Non-finite velocity, negative generation.
  d.cells = {{{x, 0.0}}, {{-x, 0.0}}};
  EXPECT_EQ(fragment_grain(box, Vec3(NAN, 0, 0), Vec3::Zero(), 0, d, Mat3::Identity(), 0.0).status,
            BreakageStatus::kNonFiniteInput);
  EXPECT_EQ(fragment_grain(box, Vec3::Zero(), Vec3::Zero(), -1, d, Mat3::Identity(), 0.0).status,
            BreakageStatus::kInvalidGeneration);
  // min_volume above a half.
  const GrainFragments mv = fragment_grain(box, Vec3::Zero(), Vec3::Zero(), 0, d, Mat3::Identity(), 4.5);
  EXPECT_EQ(mv.status, BreakageStatus::kSplitRefused);
  EXPECT_EQ(mv.split_status, SplitStatus::kPartBelowMinVolume);
}

TEST(Fragmentation, SurfaceAreaOfABox) {
  EXPECT_NEAR(surface_area(test::make_box(1.0, 2.0, 3.0)), 22.0, 1e-12);
}

}  // namespace
}  // namespace crush
