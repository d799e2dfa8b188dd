#include "solver/breakage/failure_criterion.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "breakage_test_shapes.h"

namespace crush {
namespace {

// Eq. (4) is a handful of pow/log calls: ~1e-15 relative rounding. 1e-13 relative still catches any
// wrong exponent or factor (those are O(1) relative).
constexpr double kRel = 1e-13;

// Hand value, m = 3, d = d0 = 2, P_f = 0.6, sigma0 = sigma_C = 32000:
//   -ln(1 - 0.6) = -ln 0.4 = 0.916290731874155
//   (0.916290731874155)^(1/3) = 0.971279966797926   (check: 0.9712799668^3 = 0.91629073)
//   sigma_c = 32000 * 0.971279966797926 = 31080.9589375336
TEST(CriticalStress, HandValueWeibullModulus3) {
  const WeibullValue v = critical_stress(32000.0, 2.0, 2.0, 3.0, 0.6);
  ASSERT_EQ(v.status, BreakageStatus::kOk);
  EXPECT_NEAR(v.value, 31080.9589375336, kRel * 31080.96);
}

// Hand value, m = 6, d = 1, d0 = 2, P_f = 0.6, sigma0 = sigma_T = 16000:
//   (d0/d)^3 = 8;  8 * 0.916290731874155 = 7.33032585499324
//   7.33032585499324^(1/6) = 1.39375748736853   (check: 1.39375748737^2 = 1.94255993, ^3 of that = 7.3303259)
//   sigma_c = 16000 * 1.39375748736853 = 22300.1197978966
TEST(CriticalStress, HandValueWeibullModulus6) {
  const WeibullValue v = critical_stress(16000.0, 1.0, 2.0, 6.0, 0.6);
  ASSERT_EQ(v.status, BreakageStatus::kOk);
  EXPECT_NEAR(v.value, 22300.1197978966, kRel * 22300.12);
  // m = 6 at d = d0: 0.916290731874155^(1/6) = 0.985535370647815.
  EXPECT_NEAR(critical_stress(1.0, 2.0, 2.0, 6.0, 0.6).value, 0.985535370647815, kRel);
}

// sigma_c ~ d^(-3/m): the log-log slope between any two sizes is exactly -3/m for every m.
TEST(CriticalStress, SizeScalingExponentIsMinusThreeOverM) {
  for (double m : {3.0, 6.0, 12.0}) {
    for (double d : {0.1, 1.0, 7.5}) {
      const double d2 = 3.7 * d;
      const double s1 = critical_stress(1e4, d, 2.0, m, 0.6).value;
      const double s2 = critical_stress(1e4, d2, 2.0, m, 0.6).value;
      const double slope = std::log(s2 / s1) / std::log(d2 / d);
      EXPECT_NEAR(slope, -3.0 / m, 1e-12) << "m = " << m << " d = " << d;
    }
  }
}

// Eq. (3) inverts Eq. (4): P_f(sigma_c(P_f)) = P_f.
TEST(CriticalStress, FailureProbabilityInvertsCriticalStress) {
  for (double m : {1.5, 3.0, 6.0, 12.0})
    for (double pf : {1e-6, 0.1, 0.6, 0.999}) {
      const WeibullValue s = critical_stress(100.0, 1.3, 2.0, m, pf);
      ASSERT_EQ(s.status, BreakageStatus::kOk);
      const WeibullValue p = failure_probability(s.value, 100.0, 1.3, 2.0, m);
      ASSERT_EQ(p.status, BreakageStatus::kOk);
      EXPECT_NEAR(p.value, pf, 1e-12 * std::max(pf, 1e-3)) << m << " " << pf;
    }
  EXPECT_EQ(failure_probability(0.0, 100.0, 1.0, 2.0, 3.0).value, 0.0);
}

TEST(CriticalStress, InvalidInputIsNamed) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (double pf : {0.0, 1.0, -0.1, 1.5, nan})
    EXPECT_EQ(critical_stress(1.0, 1.0, 2.0, 3.0, pf).status, BreakageStatus::kInvalidProbability) << pf;
  for (double d : {0.0, -1.0, nan}) EXPECT_EQ(critical_stress(1.0, d, 2.0, 3.0, 0.5).status, BreakageStatus::kInvalidDiameter);
  for (double m : {0.0, -2.0, nan}) EXPECT_EQ(critical_stress(1.0, 1.0, 2.0, m, 0.5).status, BreakageStatus::kInvalidModulus);
  EXPECT_EQ(critical_stress(1.0, 1.0, 0.0, 3.0, 0.5).status, BreakageStatus::kInvalidReferenceDiameter);
  EXPECT_EQ(critical_stress(0.0, 1.0, 2.0, 3.0, 0.5).status, BreakageStatus::kInvalidStrength);
  EXPECT_EQ(critical_stress(1.0, 1.0, 2.0, 3.0, 0.0).value, 0.0);  // no silent number on failure
  EXPECT_EQ(failure_probability(-1.0, 1.0, 1.0, 2.0, 3.0).status, BreakageStatus::kInvalidStrength);
  EXPECT_EQ(failure_probability(1.0, 1.0, 1.0, 2.0, -3.0).status, BreakageStatus::kInvalidModulus);
}

TEST(StrengthParams, Validate) {
  StrengthParams p = test::table1_strength();
  EXPECT_EQ(validate(p), BreakageStatus::kOk);
  p.sigma_S = 0.0;
  EXPECT_EQ(validate(p), BreakageStatus::kInvalidStrength);
  p = test::table1_strength();
  p.sigma_C = -1.0;
  EXPECT_EQ(validate(p), BreakageStatus::kInvalidStrength);
  p = test::table1_strength();
  p.d0 = 0.0;
  EXPECT_EQ(validate(p), BreakageStatus::kInvalidReferenceDiameter);
  p = test::table1_strength();
  p.weibull_m = 0.0;
  EXPECT_EQ(validate(p), BreakageStatus::kInvalidModulus);
  p = test::table1_strength();
  p.pf = 1.0;
  EXPECT_EQ(validate(p), BreakageStatus::kInvalidProbability);
  EXPECT_EQ(validate(p, /*check_pf=*/false), BreakageStatus::kOk);
}

// No defaults of its own: the scene holds them, so an unset struct is refused instead of running with
// numbers nobody chose (one unset field is enough).
TEST(StrengthParams, UnsetIsRefused) {
  EXPECT_EQ(validate(StrengthParams{}), BreakageStatus::kInvalidStrength);
  EXPECT_EQ(validate(StrengthParams{}, /*check_pf=*/false), BreakageStatus::kInvalidStrength);
  StrengthParams p = test::table1_strength();
  p.weibull_m = kUnset;
  EXPECT_EQ(validate(p), BreakageStatus::kInvalidModulus);
  p = test::table1_strength();
  p.pf = kUnset;
  EXPECT_EQ(validate(p), BreakageStatus::kInvalidProbability);
}

// The failure modes on constructed principal stresses. d = d0 = 2 and the Table I defaults, so that
// the starred strengths are sigma_C* = 32000 f, sigma_T* = sigma_S* = 16000 f, f = 0.9712799667979.
class FailureModes : public ::testing::Test {
 protected:
  StrengthParams p = test::table1_strength();
  const double d = 2.0;
  double f = critical_stress(1.0, 2.0, 2.0, 3.0, 0.6).value;
  double sC() const { return p.sigma_C * f; }
  double sT() const { return p.sigma_T * f; }
};

TEST_F(FailureModes, Compression) {
  // sigma1 < 0, -sigma3 = 1.01 sigma_C*; shear: |-0.1 + 0.5 * 1.01| sC* = 0.405 sC* = 0.81 sS*.
  const FailureResult r = evaluate_failure(Vec3(-0.1, -0.2, -1.01) * sC(), d, p);
  ASSERT_EQ(r.status, BreakageStatus::kOk);
  EXPECT_EQ(r.mode, FailureMode::kCompression);
  EXPECT_NEAR(r.sigma_eff, 1.01 * sC(), kRel * sC());
  EXPECT_NEAR(r.sigma_critical, sC(), kRel * sC());
  EXPECT_NEAR(r.ratio, 1.01, kRel);
  // Just below: none, and compression is still the governing (closest) mode.
  const FailureResult below = evaluate_failure(Vec3(-0.1, -0.2, -0.99) * sC(), d, p);
  EXPECT_EQ(below.mode, FailureMode::kNone);
  EXPECT_EQ(below.governing, FailureMode::kCompression);
  EXPECT_NEAR(below.ratio, 0.99, kRel);
}

TEST_F(FailureModes, Tension) {
  // sigma3 > 0, sigma1 = 1.01 sigma_T*; shear: 1.01 - 0.5 * 0.1 = 0.96 sS*.
  const FailureResult r = evaluate_failure(Vec3(1.01, 0.5, 0.1) * sT(), d, p);
  EXPECT_EQ(r.mode, FailureMode::kTension);
  EXPECT_NEAR(r.sigma_eff, 1.01 * sT(), kRel * sT());
  EXPECT_NEAR(r.sigma_critical, sT(), kRel * sT());
  const FailureResult below = evaluate_failure(Vec3(0.99, 0.5, 0.1) * sT(), d, p);
  EXPECT_EQ(below.mode, FailureMode::kNone);
  EXPECT_EQ(below.governing, FailureMode::kTension);
}

TEST_F(FailureModes, Shear) {
  // sigma1 > 0 > sigma3 (no cutoff applies): |0.5 - 0.5 (-1.2)| sT* = 1.1 sS*.
  const FailureResult r = evaluate_failure(Vec3(0.5, 0.0, -1.2) * sT(), d, p);
  EXPECT_EQ(r.mode, FailureMode::kShear);
  EXPECT_NEAR(r.sigma_eff, 1.1 * sT(), kRel * sT());
  EXPECT_NEAR(r.sigma_critical, p.sigma_S * f, kRel * sT());
  // Just below: |0.5 + 0.5 * 0.98| = 0.99.
  const FailureResult below = evaluate_failure(Vec3(0.5, 0.0, -0.98) * sT(), d, p);
  EXPECT_EQ(below.mode, FailureMode::kNone);
  EXPECT_EQ(below.governing, FailureMode::kShear);
  EXPECT_NEAR(below.ratio, 0.99, kRel);
  // sigma_S is its own parameter: a weaker sigma_S makes the same state fail.
  StrengthParams weak = p;
  weak.sigma_S = 0.9 * p.sigma_T;
  EXPECT_EQ(evaluate_failure(Vec3(0.5, 0.0, -0.98) * sT(), d, weak).mode, FailureMode::kShear);
}

TEST_F(FailureModes, ZeroStressDoesNotFail) {
  const FailureResult r = evaluate_failure(Vec3::Zero(), d, p);
  EXPECT_EQ(r.status, BreakageStatus::kOk);
  EXPECT_EQ(r.mode, FailureMode::kNone);
  EXPECT_EQ(r.ratio, 0.0);
}

// Several conditions at once: the largest ratio wins.
TEST_F(FailureModes, LargestRatioWinsWhenSeveralHold) {
  // Compression 1.2 vs shear |-0.5 + 0.6| / 0.5 = 0.2: compression.
  EXPECT_EQ(evaluate_failure(Vec3(-0.5, -0.6, -1.2) * sC(), d, p).mode, FailureMode::kCompression);
  // sigma_T < sigma_C / 2 (here 1/4): the |.| branch of the shear line cuts quadrant III before the
  // compression cutoff. (-1.05, -1.05, -1.1) sC*: compression 1.1; shear |-1.05 + 0.25 * 1.1| sC* /
  // (0.25 sC*) = 3.1: shear.
  StrengthParams q = p;
  q.sigma_T = q.sigma_S = 8000.0;
  const FailureResult r = evaluate_failure(Vec3(-1.05, -1.05, -1.1) * sC(), d, q);
  EXPECT_EQ(r.mode, FailureMode::kShear);
  EXPECT_NEAR(r.ratio, 3.1, 1e-12);
  // Tension 1.2 vs shear (1.2 - 0.05) / 0.5 = 2.3 with sigma_S = sigma_T / 2: shear.
  StrengthParams w = p;
  w.sigma_S = 0.5 * p.sigma_T;
  EXPECT_EQ(evaluate_failure(Vec3(1.2, 0.5, 0.1) * sT(), d, w).mode, FailureMode::kShear);
  EXPECT_EQ(evaluate_failure(Vec3(1.2, 0.5, 0.1) * sT(), d, p).mode, FailureMode::kTension);
}

// Exact tie (hydrostatic p = 1.5 sC* at sigma_T = sigma_C / 2: compression p / sC* = 1.5, shear
// (p - p/2) / (sC*/2) = 1.5, bit-identical since the factors are powers of two): the paper's order,
// compression first.
TEST_F(FailureModes, ExactTieGoesToPaperOrder) {
  const FailureResult r = evaluate_failure(Vec3(-1.5, -1.5, -1.5) * sC(), d, p);
  EXPECT_EQ(r.mode, FailureMode::kCompression);
  EXPECT_EQ(r.ratio, 1.5);
}

// Weibull size effect inside the criterion: the same stress breaks a large grain, not a small one
// (sigma_c ~ d^(-3/m)); and nothing assumes m = 3.
TEST_F(FailureModes, SizeEffectAndGeneralModulus) {
  const Vec3 s = Vec3(0.5, 0.0, -1.2) * sT();  // shear ratio 1.1 at d = d0
  EXPECT_EQ(evaluate_failure(s, 2.0 * 0.9, p).mode, FailureMode::kNone);   // ratio 1.1 * 0.9 = 0.99
  EXPECT_EQ(evaluate_failure(s, 2.0 * 1.1, p).mode, FailureMode::kShear);
  StrengthParams m6 = p;
  m6.weibull_m = 6.0;
  const FailureResult r = evaluate_failure(s, 1.0, m6);
  EXPECT_NEAR(r.sigma_critical, critical_stress(m6.sigma_S, 1.0, m6.d0, 6.0, m6.pf).value, kRel * sT());
  EXPECT_NEAR(r.sigma_critical, 22300.1197978966, kRel * 22300.12);  // hand value above
}

TEST_F(FailureModes, BadInputIsNamed) {
  EXPECT_EQ(evaluate_failure(Vec3(-1, 0, 1), d, p).status, BreakageStatus::kUnsortedPrincipalStresses);
  EXPECT_EQ(evaluate_failure(Vec3(std::numeric_limits<double>::quiet_NaN(), 0, 0), d, p).status,
            BreakageStatus::kNonFiniteInput);
  EXPECT_EQ(evaluate_failure(Vec3(1, 0, -1), 0.0, p).status, BreakageStatus::kInvalidDiameter);
  StrengthParams bad = p;
  bad.pf = 0.0;
  const FailureResult r = evaluate_failure(Vec3(1e9, 0, -1e9), d, bad);
  EXPECT_EQ(r.status, BreakageStatus::kInvalidProbability);
  EXPECT_EQ(r.mode, FailureMode::kNone);
}

TEST(FailureMode, Names) {
  EXPECT_STREQ(to_string(FailureMode::kNone), "none");
  EXPECT_STREQ(to_string(FailureMode::kCompression), "compression");
  EXPECT_STREQ(to_string(FailureMode::kTension), "tension");
  EXPECT_STREQ(to_string(FailureMode::kShear), "shear");
}

}  // namespace
}  // namespace crush
