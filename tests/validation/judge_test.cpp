// The three outcomes of a statistic (validation/cases/case.h, judge): reproduced when the value and its whole
// 95% interval lie in the band, not reproduced when the interval lies outside or the data are missing,
// inconclusive otherwise with the realisations that would decide it.
#include <gtest/gtest.h>

#include <cmath>

#include "validation/cases/case.h"

namespace crush::validation {
namespace {

Statistic stat(double m, double lo, double hi, double pub = 1.0, double tol = 0.1, int n = 10) {
  Statistic s;
  s.name = "x";
  s.measured = m;
  s.ci95_lo = lo;
  s.ci95_hi = hi;
  s.published = pub;
  s.tolerance = tol;
  s.realisations = n;
  judge(s);
  return s;
}

TEST(Judge, IntervalInsideTheBandIsReproduced) {
  const Statistic s = stat(1.02, 0.95, 1.09);
  EXPECT_EQ(s.outcome, Outcome::kReproduced);
  EXPECT_TRUE(s.pass);
}

// The old rule passed |measured - published| <= tolerance whatever the interval.
TEST(Judge, IntervalWiderThanTheBandIsInconclusiveWithACount) {
  const Statistic s = stat(1.0, 0.5, 1.5);
  EXPECT_EQ(s.outcome, Outcome::kInconclusive);
  EXPECT_FALSE(s.pass);
  EXPECT_NEAR(s.realisations_needed, 250, 1);  // 10 (0.5 / 0.1)^2, rounded up
}

TEST(Judge, IntervalExcludingTheBandIsNotReproduced) {
  const Statistic s = stat(1.5, 1.3, 1.7);
  EXPECT_EQ(s.outcome, Outcome::kNotReproduced);
  EXPECT_NE(s.reason.find("outside the band"), std::string::npos) << s.reason;
}

TEST(Judge, MissingDataIsNotReproducedWithTheReason) {
  Statistic s = stat(std::nan(""), std::nan(""), std::nan(""));
  EXPECT_EQ(s.outcome, Outcome::kNotReproduced);
  s.measured = 1.0;
  s.missing = "window never reached";
  judge(s);
  EXPECT_EQ(s.outcome, Outcome::kNotReproduced);
  EXPECT_EQ(s.reason, "missing data: window never reached");
}

TEST(Judge, OneSidedOpenBand) {
  Statistic s;
  s.measured = 0.3;
  s.ci95_lo = 0.1;
  s.ci95_hi = 0.5;
  s.band_lo = 0.0;
  s.band_hi = HUGE_VAL;
  s.band_lo_open = true;
  s.realisations = 4;
  judge(s);
  EXPECT_EQ(s.outcome, Outcome::kReproduced);
  s.ci95_lo = -0.1;
  judge(s);
  EXPECT_EQ(s.outcome, Outcome::kInconclusive);
  s.measured = -0.3;
  s.ci95_lo = -0.5;
  s.ci95_hi = 0.0;  // touches the open edge: still outside
  judge(s);
  EXPECT_EQ(s.outcome, Outcome::kNotReproduced);
}

TEST(Judge, NoIntervalIsJudgedOnTheValue) {
  EXPECT_EQ(stat(1.05, std::nan(""), std::nan("")).outcome, Outcome::kReproduced);
  EXPECT_EQ(stat(1.2, std::nan(""), std::nan("")).outcome, Outcome::kNotReproduced);
}

TEST(Judge, ObservationsAreNotCounted) {
  Statistic s = stat(1.0, 0.9, 1.1);
  s.observation = true;
  judge(s);
  EXPECT_EQ(s.outcome, Outcome::kObservation);
  EXPECT_FALSE(s.pass);
}

TEST(Judge, ANewToleranceResetsTheBand) {
  Statistic s = stat(1.0, 0.7, 1.3);
  EXPECT_EQ(s.outcome, Outcome::kInconclusive);
  s.tolerance = 0.5;
  judge(s, true);
  EXPECT_EQ(s.outcome, Outcome::kReproduced);
}

TEST(RealisationFailure, LimitsAreFailures) {
  RunRecord r;
  r.ok = true;
  for (const char* st : {"stop_height", "stop_force", "stop_first_break"}) {
    r.status = st;
    EXPECT_EQ(realisation_failure(r), "") << st;
  }
  for (const char* st : {"max_time", "max_steps", "no_grains", "stop_kinetic_energy"}) {
    r.status = st;
    EXPECT_NE(realisation_failure(r), "") << st;
  }
  r.ok = false;
  r.status = "non_finite_state";
  EXPECT_EQ(realisation_failure(r), "non_finite_state");
}

// The bed's first fracture over F_c(d) of this run's single grains: 18 kN over 2.0 x 5 cm is 1.8.
TEST(CrossCase, FirstFractureOverCriticalForce) {
  std::vector<Statistic> all(3);
  all[0] = stat(18.0, 17.0, 19.0, 18.0, 3.6);
  all[0].name = "packed_bed_mechanics.first_fracture_kN";
  all[1] = stat(2.0, 1.95, 2.05, 2.0, 1.0);
  all[1].name = "strength_scaling.force_prefactor_kN_per_cm";
  all[2] = stat(1.0, 0.99, 1.01, 1.0, 0.1);
  all[2].name = "strength_scaling.force_exponent";
  const Published pub = {{"packed_bed_mechanics.first_fracture_force_kN", 18.0},
                         {"strength_scaling.force_prefactor_kN_per_cm", 2.0},
                         {"strength_scaling.force_exponent", 1.0}};
  std::vector<Statistic> out = cross_case_statistics(all, pub, 5.0);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0].measured, 1.8, 1e-12);
  EXPECT_NEAR(out[0].published, 1.8, 1e-12);
  EXPECT_EQ(out[0].outcome, Outcome::kReproduced) << out[0].reason;
  all[0].measured = 30.0;  // a bed that breaks its first grain at 3 F_c
  all[0].ci95_lo = 29.0;
  all[0].ci95_hi = 31.0;
  EXPECT_EQ(cross_case_statistics(all, pub, 5.0)[0].outcome, Outcome::kNotReproduced);
  all[0].measured = std::nan("");
  all[0].missing = "no fracture";
  EXPECT_EQ(cross_case_statistics(all, pub, 5.0)[0].outcome, Outcome::kNotReproduced);
  EXPECT_TRUE(cross_case_statistics({all[0]}, pub, 5.0).empty());  // strength_scaling not run
}

// A bed pressed at 1 MPa, d = 5 cm, rho = 2500: I = (u'/h) d sqrt(rho/P) = (u'/h) 0.05 x 0.05. A strain rate
// of 0.1/s gives I = 2.5e-4 (quasi-static), 10/s gives 2.5e-2 (not).
TEST(QuasiStatic, InertialNumberAgainstTheGdrMidiBound) {
  Scene scene;
  scene.grain.size_m = 0.025;
  scene.grain.density = 2500.0;
  scene.container.cylinder_radius_m = 0.1;
  const double area = M_PI * 0.01;
  for (const double strain_rate : {0.1, 10.0}) {
    RunRecord r;
    r.ok = true;
    r.status = "stop_force";
    for (int i = 0; i <= 100; ++i) {
      TimeRow row;
      row.t_s = 0.001 * i;
      row.h_m = 0.2;
      row.u_z_m = strain_rate * 0.2 * row.t_s;
      row.top_force_N = 1e6 * area;
      r.series.push_back(row);
    }
    const Statistic s = quasi_static_statistic("bed", {r, r}, scene, false);
    EXPECT_NEAR(s.measured, strain_rate * 0.05 * 0.05, 1e-9 * strain_rate);
    EXPECT_EQ(s.outcome, strain_rate < 1.0 ? Outcome::kReproduced : Outcome::kNotReproduced) << s.reason;
  }
  EXPECT_EQ(quasi_static_statistic("bed", {}, scene, false).outcome, Outcome::kNotReproduced);
}

}  // namespace
}  // namespace crush::validation
