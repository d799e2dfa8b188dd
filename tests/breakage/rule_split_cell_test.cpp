// Rule "split_cell" (Gladkyy & Kuna 2017 as YADE's SplitPolyMohrCoulomb, rule_split_cell.cpp): the plane is
// the maximum-shear plane n1 + n3 through the centre of mass, the strength the paper's criterion at the
// volume-based Weibull size d_V = d0 (V / V0)^(1/3). Analytic cases with explicit tolerances, the places
// where it differs from paper and stress_plane (and only those), and YADE's own three-regime failure test
// (written out below from the facts in the rule's header) against the criterion used.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "breakage_test_shapes.h"
#include "solver/breakage/breakage_rule.h"
#include "solver/breakage/failure_criterion.h"
#include "solver/breakage/grain_split.h"
#include "solver/common/constants.h"

namespace crush {
namespace {

BreakageParams split_cell_params(double v0_sphere_fraction = 1.0) {
  BreakageParams p = test::table1_params();
  p.own["v0_sphere_fraction"] = v0_sphere_fraction;
  return p;
}

const BreakageRule& split_cell() {
  static const MadeRule r = make_breakage_rule("split_cell", test::table1_params());
  EXPECT_EQ(r.status, BreakageStatus::kOk);
  return *r.rule;
}

// Principal stresses s (descending) along the columns of a rotation about (1, 2, 3) by 0.7 rad.
Mat3 test_axes() { return Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix(); }

// The Weibull factor of the rule written out: (-(V0 / V) ln(1 - P_f))^(1/m), V0 = f pi d0^3 / 6.
double volume_weibull_factor(double volume, const StrengthParams& s, double f = 1.0) {
  const double v0 = f * kPi / 6.0 * std::pow(s.d0, 3);
  return std::pow(-(v0 / volume) * std::log(1.0 - s.pf), 1.0 / s.weibull_m);
}

// YADE's SplitPolyMohrCoulomb test with Weibull on (Polyhedra_splitter.cpp l. 276-305 of cosurgi/trunk
// 62fd55d): one mode by the signs of S1, S3; compression -S3 vs sigmaCD*, tension S1 vs sigmaCZ*, shear
// |S1 - (sigmaCZ/sigmaCD) S3| vs sigmaCZ*; strict (P_f > P). *: times the same Weibull factor.
bool yade_breaks(double s1, double s3, double sigma_cd, double sigma_cz, double factor) {
  if (s1 <= 0.0 && s3 <= 0.0) return -s3 > sigma_cd * factor;
  if (s1 > 0.0 && s3 > 0.0) return s1 > sigma_cz * factor;
  return std::abs(s1 - sigma_cz / sigma_cd * s3) > sigma_cz * factor;
}
// Distance of (s1, s3) to the nearest of YADE's decision surfaces, in units of sigma_cz * factor (grid points
// closer than a rounding error to a surface are not compared).
double yade_margin(double s1, double s3, double sigma_cd, double sigma_cz, double factor) {
  const double c = sigma_cd * factor, t = sigma_cz * factor;
  const double m = std::min({std::abs(-s3 - c), std::abs(s1 - t), std::abs(std::abs(s1 - sigma_cz / sigma_cd * s3) - t),
                             std::abs(s1), std::abs(s3)});
  return m / t;
}

TEST(SplitCellRule, RegisteredWithItsParameter) {
  const std::vector<std::string> names = breakage_rule_names();
  EXPECT_NE(std::find(names.begin(), names.end(), "split_cell"), names.end());
  const std::vector<RuleParameter>* params = breakage_rule_parameters("split_cell");
  ASSERT_NE(params, nullptr);
  ASSERT_EQ(params->size(), 1u);
  EXPECT_STREQ((*params)[0].name, "v0_sphere_fraction");
  EXPECT_EQ((*params)[0].default_value, 1.0);
  EXPECT_NE(check_rule_parameter((*params)[0], 0.0), "");
  EXPECT_NE(check_rule_parameter((*params)[0], -1.0), "");
  EXPECT_EQ(check_rule_parameter((*params)[0], 1e-6), "");
  EXPECT_EQ(check_rule_parameter((*params)[0], 3.0), "");
  EXPECT_EQ(make_breakage_rule("split_cell", split_cell_params(0.0)).status, BreakageStatus::kInvalidRuleParameter);
  EXPECT_EQ(make_breakage_rule("split_cell", BreakageParams{}).status, BreakageStatus::kInvalidStrength);
}

// For a known stress tensor the normal is (n1 + n3)/sqrt(2) of the tensor's axes (to 1e-12), not n1 (the
// normal of SplitPolyTauMax's normal-stress branch): 45 degrees from each of n1 and n3, orthogonal to n2.
TEST(SplitCellRule, NormalIsTheMaximumShearDirectionOfTheStress) {
  const Mat3 R = test_axes();
  const Vec3 principal(2e3, -5e3, -9e4);  // mixed quadrant: shear mode
  const StressState s = test::stress_with_axes(principal, R);
  const GrainState grain = make_grain_state(test::make_random_grain(30, 5, Vec3(1.0, 0.9, 0.85)), 0);
  Rng rng(1);
  const BreakDecision d = split_cell().decide(grain, s, rng);
  ASSERT_TRUE(d.breaks) << to_string(d.status) << " ratio " << d.ratio;
  EXPECT_EQ(d.mode, FailureMode::kShear);
  EXPECT_TRUE(d.cells.empty()) << "a binary split";
  // The stress's axes are R's columns up to sign (principal_frame's convention picks the signs, and so which
  // of the conjugate planes n1 + n3, n1 - n3 of R is cut).
  for (int k = 0; k < 3; ++k) EXPECT_LT(s.axes.col(k).cross(R.col(k)).norm(), 1e-12) << k;
  const Vec3 expected = (s.axes.col(0) + s.axes.col(2)) / std::sqrt(2.0);
  EXPECT_NEAR(d.plane_normal.norm(), 1.0, 1e-15);
  EXPECT_LT(d.plane_normal.cross(expected).norm(), 1e-12) << d.plane_normal.transpose();
  EXPECT_NEAR(std::abs(d.plane_normal.dot(R.col(1))), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(d.plane_normal.dot(R.col(0))), std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(std::abs(d.plane_normal.dot(R.col(2))), std::sqrt(0.5), 1e-12);
  EXPECT_EQ(d.plane_source, PlaneSource::kBlended);
}

// The same plane as stress_plane, bit for bit, for every test grain and load (stress_plane is n_sigma too);
// paper's differs on an elongated grain (its shape term) and equals it on a cube (lambda = 1, weight 1).
TEST(SplitCellRule, PlaneIsStressPlanesAndDiffersFromPaperOnlyByTheShapeTerm) {
  const MadeRule sp = make_breakage_rule("stress_plane", test::table1_params());
  const MadeRule paper = make_breakage_rule("paper", test::table1_params());
  Rng rng(4);
  const std::vector<ConvexPolyhedron> shapes = {test::make_random_grain(30, 1, Vec3(1.0, 0.9, 0.85)),
                                                test::make_random_grain(12, 2, Vec3(1.0, 0.6, 0.3)),
                                                test::make_box(0.6, 0.7, 2.5)};
  for (const ConvexPolyhedron& shape : shapes) {
    const GrainState g = make_grain_state(shape, 0);
    for (const double tilt : {0.2, 0.9, 1.4}) {
      const StressState s = test::stress_with_axes(
          Vec3(-0.05, -0.1, -1.0) * 1e7,
          (Eigen::AngleAxisd(tilt, Vec3::UnitY()) * Eigen::AngleAxisd(0.3, Vec3::UnitZ())).toRotationMatrix());
      const BreakDecision a = split_cell().decide(g, s, rng);
      const BreakDecision b = sp.rule->decide(g, s, rng);
      ASSERT_TRUE(a.breaks && b.breaks);
      EXPECT_EQ(a.plane_normal, b.plane_normal) << "bitwise the stress_plane normal";
      EXPECT_EQ(a.mode, b.mode);
    }
  }
  const GrainState rod = make_grain_state(test::make_box(0.6, 0.7, 2.5), 0);
  const GrainState cube = make_grain_state(test::make_box(1.0, 1.0, 1.0), 0);
  const StressState s = test::stress_with_axes(Vec3(-0.05, -0.1, -1.0) * 1e7, test_axes());
  const BreakDecision rod_sc = split_cell().decide(rod, s, rng), rod_p = paper.rule->decide(rod, s, rng);
  EXPECT_GT(test::angle_between_lines(rod_sc.plane_normal, rod_p.plane_normal), 0.05) << "the shape term moves it";
  const BreakDecision cube_sc = split_cell().decide(cube, s, rng), cube_p = paper.rule->decide(cube, s, rng);
  EXPECT_LT(cube_sc.plane_normal.cross(cube_p.plane_normal).norm(), 1e-12) << "lambda = 1: no shape term";
}

// The plane passes through the centre of mass: the cut of an off-centre grain (its centroid away from the
// origin of its frame) leaves every vertex of child [0] on n . (x - c) <= 0 and every cut-polygon vertex
// on n . (x - c) = 0 (to 1e-12 of the grain size); the two children have the parent's volume.
TEST(SplitCellRule, PlaneThroughTheCentroid) {
  const ConvexPolyhedron shape =
      test::make_box(1.4, 1.0, 0.8, Vec3(3.0, -2.0, 5.0), Quat(Eigen::AngleAxisd(0.4, Vec3(1, 1, 0).normalized())));
  const GrainState g = make_grain_state(shape, 0);
  const Vec3 c = g.measures.mass.centroid;
  ASSERT_GT(c.norm(), 5.0);
  Rng rng(2);
  const BreakDecision d = split_cell().decide(g, test::stress_with_axes(Vec3(-1e3, -2e3, -1e6), test_axes()), rng);
  ASSERT_TRUE(d.breaks);
  const GrainSplit split = split_grain(shape, Vec3::Zero(), Vec3::Zero(), 0, d.plane_normal, 0.0);
  ASSERT_EQ(split.status, BreakageStatus::kOk);
  EXPECT_LT((split.plane_point - c).norm(), 1e-12);
  ASSERT_GE(split.cut_polygon.size(), 3u);
  for (const Vec3& v : split.cut_polygon) EXPECT_NEAR(d.plane_normal.dot(v - c), 0.0, 1e-12);
  for (const Vec3& v : split.children[0].shape.vertices()) EXPECT_LE(d.plane_normal.dot(v - c), 1e-12);
  EXPECT_NEAR(split.children[0].mass.volume + split.children[1].mass.volume, g.measures.mass.volume,
              1e-12 * g.measures.mass.volume);
}

TEST(SplitCellRule, UnloadedGrainIsNotSplit) {
  const GrainState g = make_grain_state(test::make_random_grain(30, 3, Vec3(1.0, 0.9, 0.85)), 0);
  Rng rng(1);
  const BreakDecision zero = split_cell().decide(g, stress_state_from_tensor(Mat3::Zero()), rng);
  EXPECT_FALSE(zero.breaks);
  EXPECT_EQ(zero.mode, FailureMode::kNone);
  EXPECT_EQ(zero.status, BreakageStatus::kOk);
  EXPECT_EQ(zero.ratio, 0.0);
  // Just below and just above the compressive strength (near-uniaxial compression, all principal stresses
  // negative: compression mode).
  const double crit =
      test::table1_strength().sigma_C * volume_weibull_factor(g.measures.mass.volume, test::table1_strength());
  const Vec3 shape_of_load(-1e-3, -2e-3, -1.0);
  const BreakDecision below =
      split_cell().decide(g, test::stress_with_axes((1 - 1e-9) * crit * shape_of_load, test_axes()), rng);
  const BreakDecision above =
      split_cell().decide(g, test::stress_with_axes((1 + 1e-9) * crit * shape_of_load, test_axes()), rng);
  EXPECT_FALSE(below.breaks) << below.ratio;
  EXPECT_TRUE(above.breaks) << above.ratio;
  EXPECT_EQ(above.mode, FailureMode::kCompression);
}

// The strength: sigma_c = sigma_0 (-(V0/V) ln(1 - P_f))^(1/m), V0 = f pi d0^3 / 6 (to 1e-12), i.e.
// YADE's P_f(sigma_c) = 1 - exp(-(V/V0)(sigma_c/sigma_0)^m) = P; a grain scaled by s has s^(-3/m) of the
// strength (m = 3 and m = 5: nothing assumes m = 3); V0 x 2 multiplies it by 2^(1/m).
TEST(SplitCellRule, WeibullStrengthByVolume) {
  for (const double m : {3.0, 5.0}) {
    BreakageParams p = split_cell_params();
    p.strength.weibull_m = m;
    const MadeRule r = make_breakage_rule("split_cell", p);
    ASSERT_EQ(r.status, BreakageStatus::kOk);
    p.own["v0_sphere_fraction"] = 2.0;
    const MadeRule r2 = make_breakage_rule("split_cell", p);
    ASSERT_EQ(r2.status, BreakageStatus::kOk);
    const ConvexPolyhedron shape = test::make_random_grain(30, 7, Vec3(1.0, 0.9, 0.85));
    const double s = 0.37;
    std::vector<Vec3> small;
    for (const Vec3& v : shape.vertices()) small.push_back(s * v);
    const ConvexPolyhedron scaled = convex_hull(small).polyhedron;
    const GrainState g = make_grain_state(shape, 0), gs = make_grain_state(scaled, 0);
    const StressState uniaxial = test::stress_with_axes(Vec3(-1e-3, -2e-3, -1.0), test_axes());  // no break
    Rng rng(1);
    const BreakDecision d = r.rule->decide(g, uniaxial, rng);
    ASSERT_EQ(d.status, BreakageStatus::kOk);
    ASSERT_EQ(d.governing, FailureMode::kCompression);
    const double V = g.measures.mass.volume;
    const double expected = p.strength.sigma_C * volume_weibull_factor(V, p.strength);
    EXPECT_NEAR(d.sigma_critical / expected, 1.0, 1e-12) << "m " << m;
    const double v0 = kPi / 6.0 * std::pow(p.strength.d0, 3);
    const double pf = -std::expm1(-(V / v0) * std::pow(d.sigma_critical / p.strength.sigma_C, m));
    EXPECT_NEAR(pf, p.strength.pf, 1e-12) << "YADE's Eq. (6) of Gladkyy & Kuna at sigma_c gives P";
    const BreakDecision ds = r.rule->decide(gs, uniaxial, rng);
    EXPECT_NEAR(ds.sigma_critical / d.sigma_critical, std::pow(s, -3.0 / m), 1e-12) << "m " << m;
    const BreakDecision d2 = r2.rule->decide(g, uniaxial, rng);
    EXPECT_NEAR(d2.sigma_critical / d.sigma_critical, std::pow(2.0, 1.0 / m), 1e-12) << "m " << m;
  }
}

// Against paper and stress_plane the failure decision differs only through the Weibull size: the ratio
// sigma_eff / sigma_c of split_cell is theirs times (d_V / d)^(3/m) (d the circumscribed diameter), the
// failing mode is the same; with v0_sphere_fraction = V / (pi d^3 / 6) of a grain the ratios are equal
// (to 1e-12), so the same stress breaks it under all three.
TEST(SplitCellRule, SameFailureDecisionAsPaperUpToTheWeibullSize) {
  const MadeRule paper = make_breakage_rule("paper", test::table1_params());
  const MadeRule sp = make_breakage_rule("stress_plane", test::table1_params());
  Rng rng(9);
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const GrainState g = make_grain_state(test::make_random_grain(30, seed, Vec3(1.0, 0.9, 0.85)), 0);
    const double d = g.measures.circumscribed_diameter, V = g.measures.mass.volume;
    const double kappa = V / (kPi / 6.0 * d * d * d);  // the grain's volume over its circumscribed sphere's
    EXPECT_GT(kappa, 0.3);
    EXPECT_LT(kappa, 0.8);
    const MadeRule calibrated = make_breakage_rule("split_cell", split_cell_params(kappa));
    for (const Vec3& s : {Vec3(-1e3, -2e3, -4e4), Vec3(1e3, -2e3, -4e4), Vec3(3e4, 2e4, 1e4), Vec3(2e4, 1e3, -1e3)}) {
      const StressState st = test::stress_with_axes(s, test_axes());
      const BreakDecision a = split_cell().decide(g, st, rng);
      const BreakDecision b = paper.rule->decide(g, st, rng);
      const BreakDecision c = sp.rule->decide(g, st, rng);
      const BreakDecision k = calibrated.rule->decide(g, st, rng);
      EXPECT_EQ(a.governing, b.governing);
      EXPECT_NEAR(a.ratio / b.ratio, std::pow(g.measures.volume_equivalent_diameter / d, 3.0 / 3.0), 1e-12);
      EXPECT_NEAR(k.ratio / b.ratio, 1.0, 1e-12);
      EXPECT_EQ(b.ratio, c.ratio);
      EXPECT_EQ(k.ratio > 1.0, b.breaks) << "calibrated: the paper's decision";
      EXPECT_EQ(a.breaks, a.ratio > 1.0);
    }
  }
}

// YADE's three-regime test (one mode by the signs of S1, S3) and the paper's criterion used here (modes by
// their sign preconditions, shear always tested) make the same break decision on a grid of principal
// stress states in every quadrant, at Table I (sigma_S = sigma_T = sigma_C / 2) and at sigma_T / sigma_C =
// 0.7; at sigma_T / sigma_C = 0.3 they differ in near-hydrostatic compression (the documented exception:
// ours fails it in shear, YADE not).
TEST(SplitCellRule, YadeFailureRegimesAgreeAtTableOneStrengths) {
  const GrainState g = make_grain_state(test::make_random_grain(30, 11, Vec3(1.0, 0.9, 0.85)), 0);
  for (const double tc : {0.5, 0.7}) {
    BreakageParams p = split_cell_params();
    p.strength.sigma_T = p.strength.sigma_S = tc * p.strength.sigma_C;
    const MadeRule r = make_breakage_rule("split_cell", p);
    ASSERT_EQ(r.status, BreakageStatus::kOk);
    const double factor = volume_weibull_factor(g.measures.mass.volume, p.strength);
    const double C = p.strength.sigma_C, T = p.strength.sigma_T;
    Rng rng(1);
    int compared = 0, broken = 0;
    const int n = 41;
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j <= i; ++j) {
        // s1 >= s3 over [-1.6, 0.9] sigma_C*, off the surfaces by a grid offset; s2 halfway.
        const double s1 = C * factor * (0.9 - 2.5 * j / (n - 1) + 1.3e-3);
        const double s3 = C * factor * (0.9 - 2.5 * i / (n - 1) + 0.7e-3);
        if (s1 < s3 || yade_margin(s1, s3, C, T, factor) < 1e-9) continue;
        const StressState st = test::stress_with_axes(Vec3(s1, 0.5 * (s1 + s3), s3), Mat3::Identity());
        const BreakDecision d = r.rule->decide(g, st, rng);
        ASSERT_EQ(d.status, BreakageStatus::kOk);
        EXPECT_EQ(d.breaks, yade_breaks(s1, s3, C, T, factor))
            << "tc " << tc << " s1 " << s1 / (C * factor) << " s3 " << s3 / (C * factor);
        ++compared;
        broken += d.breaks;
      }
    }
    EXPECT_GT(compared, 700);
    EXPECT_GT(broken, 100);
    EXPECT_LT(broken, compared - 100);
  }
  // sigma_T = 0.3 sigma_C: (-0.85, -0.875, -0.9) sigma_C* is inside YADE's compression cutoff, but
  // |s1 - 0.3 s3| = 0.58 sigma_C* > sigma_T* = 0.3 sigma_C*: ours breaks in shear.
  BreakageParams p = split_cell_params();
  p.strength.sigma_T = p.strength.sigma_S = 0.3 * p.strength.sigma_C;
  const MadeRule r = make_breakage_rule("split_cell", p);
  const double cs = p.strength.sigma_C * volume_weibull_factor(g.measures.mass.volume, p.strength);
  Rng rng(1);
  const BreakDecision d = r.rule->decide(g, test::stress_with_axes(Vec3(-0.85, -0.875, -0.9) * cs, test_axes()), rng);
  EXPECT_TRUE(d.breaks);
  EXPECT_EQ(d.mode, FailureMode::kShear);
  EXPECT_FALSE(yade_breaks(-0.85 * cs, -0.9 * cs, p.strength.sigma_C, p.strength.sigma_T, cs / p.strength.sigma_C));
}

// Same inputs, same bits; the rule draws nothing (the caller's generator is left as it was).
TEST(SplitCellRule, Deterministic) {
  const GrainState g = make_grain_state(test::make_random_grain(30, 13, Vec3(1.0, 0.9, 0.85)), 2);
  const StressState s = test::stress_with_axes(Vec3(2e3, -5e3, -9e4), test_axes());
  Rng r1(42), r2(42);
  const BreakDecision a = split_cell().decide(g, s, r1);
  const BreakDecision b = make_breakage_rule("split_cell", test::table1_params()).rule->decide(g, s, r2);
  ASSERT_TRUE(a.breaks);
  EXPECT_EQ(a.plane_normal, b.plane_normal);
  EXPECT_EQ(a.sigma_critical, b.sigma_critical);
  EXPECT_EQ(a.ratio, b.ratio);
  EXPECT_EQ(a.mode, b.mode);
  Rng fresh(42);
  EXPECT_EQ(r1.next_u64(), fresh.next_u64());
}

// Bad input is refused by name and does not break: a bad stress, a grain without volume.
TEST(SplitCellRule, BadInputNamedAndNotBroken) {
  GrainState g = make_grain_state(test::make_random_grain(30, 1, Vec3(1.0, 0.9, 0.85)), 0);
  Rng rng(1);
  StressState bad = test::stress_with_axes(Vec3(0, 0, -1e9), test_axes());
  bad.status = BreakageStatus::kNonFiniteInput;
  EXPECT_EQ(split_cell().decide(g, bad, rng).status, BreakageStatus::kNonFiniteInput);
  EXPECT_FALSE(split_cell().decide(g, bad, rng).breaks);
  g.measures.mass.volume = 0.0;
  const BreakDecision d = split_cell().decide(g, test::stress_with_axes(Vec3(0, 0, -1e9), test_axes()), rng);
  EXPECT_EQ(d.status, BreakageStatus::kInvalidDiameter);
  EXPECT_FALSE(d.breaks);
}

}  // namespace
}  // namespace crush
