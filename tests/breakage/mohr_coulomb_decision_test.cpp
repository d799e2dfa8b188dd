#include "solver/breakage/mohr_coulomb_decision.h"

#include <gtest/gtest.h>

#include "breakage_test_shapes.h"

namespace crush {
namespace {

class MohrCoulombDecision : public ::testing::Test {
 protected:
  GrainState grain = make_grain_state(test::make_box(1, 1, 3), 0);
  StrengthParams strength = test::table1_strength();
  double sT() const {
    return critical_stress(strength.sigma_T, grain.measures.circumscribed_diameter, strength.d0, strength.weibull_m,
                           strength.pf)
        .value;
  }
  StressState shear_state(double scale) const {
    const Mat3 R = Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()).toRotationMatrix();
    return test::stress_with_axes(Vec3(0.5, 0.0, -1.0) * scale * sT(), R);  // shear eff = 1.0 * scale sS*
  }
};

TEST_F(MohrCoulombDecision, FailingStateBreaksAlongTheSplitPlane) {
  const StressState s = shear_state(1.05);
  const BreakDecision d = decide_mohr_coulomb(grain, s, strength, 1.0);
  ASSERT_EQ(d.status, BreakageStatus::kOk);
  EXPECT_TRUE(d.breaks);
  EXPECT_EQ(d.mode, FailureMode::kShear);
  EXPECT_NEAR(d.ratio, 1.05, 1e-12);
  EXPECT_NEAR(d.sigma_critical, sT(), 1e-12 * sT());
  const SplitPlane p = split_plane_normal(s, grain.measures, 1.0);
  EXPECT_EQ(d.plane_normal, p.normal);
  EXPECT_EQ(d.lambda, p.lambda);
}

TEST_F(MohrCoulombDecision, BelowThresholdDoesNotBreak) {
  const BreakDecision d = decide_mohr_coulomb(grain, shear_state(0.95), strength, 1.0);
  EXPECT_EQ(d.status, BreakageStatus::kOk);
  EXPECT_FALSE(d.breaks);
  EXPECT_EQ(d.mode, FailureMode::kNone);
  EXPECT_EQ(d.governing, FailureMode::kShear);
  EXPECT_NEAR(d.ratio, 0.95, 1e-12);
}

TEST_F(MohrCoulombDecision, TheChosenDiameterSetsTheStrength) {
  // With m = 3, sigma_c ~ 1/d: a 1.5x larger centroid measure gives a 1.5x weaker grain, so a state at
  // 0.8 of the circumscribed threshold fails at 1.2 of the centroid one.
  GrainState g = grain;
  g.measures.centroid_diameter = 1.5 * g.measures.circumscribed_diameter;
  const BreakDecision by_circle = decide_mohr_coulomb(g, shear_state(0.8), strength, 1.0);
  EXPECT_FALSE(by_circle.breaks);
  EXPECT_NEAR(by_circle.ratio, 0.8, 1e-12);
  const BreakDecision by_centroid =
      decide_mohr_coulomb(g, shear_state(0.8), strength, 1.0, DiameterMeasure::kCentroid);
  EXPECT_TRUE(by_centroid.breaks);
  EXPECT_NEAR(by_centroid.ratio, 1.2, 1e-12);
  EXPECT_STREQ(to_string(DiameterMeasure::kCentroid), "centroid");
}

TEST_F(MohrCoulombDecision, StatusesArePassedOn) {
  StressState bad = shear_state(2.0);
  bad.status = BreakageStatus::kInvalidVolume;
  EXPECT_EQ(decide_mohr_coulomb(grain, bad, strength, 1.0).status, BreakageStatus::kInvalidVolume);
  GrainState no_size = grain;
  no_size.measures.circumscribed_diameter = 0.0;
  EXPECT_EQ(decide_mohr_coulomb(no_size, shear_state(2.0), strength, 1.0).status, BreakageStatus::kInvalidDiameter);
  // Fails, but the plane cannot be made (no extents): reported, not broken; the mode is still named.
  GrainState flat = grain;
  flat.measures.extents = Vec3::Zero();
  const BreakDecision d = decide_mohr_coulomb(flat, shear_state(2.0), strength, 1.0);
  EXPECT_EQ(d.status, BreakageStatus::kInvalidShape);
  EXPECT_FALSE(d.breaks);
  EXPECT_EQ(d.mode, FailureMode::kShear);
}

}  // namespace
}  // namespace crush
