// Rule "random_pf": P_f drawn once per grain; the critical stresses of equal-size grains then follow the
// Weibull CDF Eq. (3).
#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "breakage_test_shapes.h"
#include "solver/breakage/breakage_rule.h"

namespace crush {
namespace {

// A pure tension state: sigma3 > 0, so tension governs (its ratio sigma1/sigma_T* exceeds the shear
// ratio (sigma1 - sigma_TC sigma3)/sigma_S* when sigma_S = sigma_T) and the decision's sigma_critical
// is the grain's sigma_T*.
StressState tension() { return test::stress_with_axes(Vec3(1000.0, 500.0, 200.0), Mat3::Identity()); }

// Kolmogorov-Smirnov distance between the sample and the Weibull CDF Eq. (3) with sigma0, d, d0, m.
double ks_distance(std::vector<double> x, double sigma0, double d, double d0, double m) {
  std::sort(x.begin(), x.end());
  const double n = static_cast<double>(x.size());
  double D = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double F = failure_probability(x[i], sigma0, d, d0, m).value;
    D = std::max({D, static_cast<double>(i + 1) / n - F, F - static_cast<double>(i) / n});
  }
  return D;
}

std::vector<double> critical_stresses(const BreakageRule& rule, const GrainState& proto, int n, Rng& rng) {
  std::vector<double> out;
  for (int i = 0; i < n; ++i) {
    GrainState g = proto;
    rule.init_grain(g, rng);
    const BreakDecision d = rule.decide(g, tension(), rng);
    EXPECT_EQ(d.status, BreakageStatus::kOk);
    EXPECT_EQ(d.governing, FailureMode::kTension);
    out.push_back(d.sigma_critical);
  }
  return out;
}

// N = 2000 grains of one size. For N i.i.d. samples of the true CDF, P(D_N > 1.949 / sqrt(N)) ~ 0.001
// (Kolmogorov distribution); the bound is 0.0436. With a fixed seed the test is deterministic: a
// correct implementation fails it for about 1 seed in 1000. Checked for m = 3 and m = 6, and the test's
// power is checked too: the same sample against a wrong modulus, and the fixed-P_f rule's sample, fail.
TEST(RandomPfRule, CriticalStressesFollowWeibullCdf) {
  const int n = 2000;
  const double bound = 1.949 / std::sqrt(static_cast<double>(n));
  const GrainState proto = make_grain_state(test::make_random_grain(20, 4, Vec3(1, 0.9, 0.85)), 0);
  const double d = proto.measures.circumscribed_diameter;
  for (double m : {3.0, 6.0}) {
    BreakageParams p = test::table1_params();
    p.strength.weibull_m = m;
    const MadeRule r = make_breakage_rule("random_pf", p);
    ASSERT_EQ(r.status, BreakageStatus::kOk);
    Rng rng(20260101);
    const std::vector<double> x = critical_stresses(*r.rule, proto, n, rng);
    const double D = ks_distance(x, p.strength.sigma_T, d, p.strength.d0, m);
    EXPECT_LT(D, bound) << "m = " << m;
    EXPECT_GT(ks_distance(x, p.strength.sigma_T, d, p.strength.d0, 2.0 * m), 3.0 * bound) << "m = " << m;
    // The fixed-P_f rule gives one strength for all grains of one size: not Weibull-distributed.
    const MadeRule fixed = make_breakage_rule("paper", p);
    Rng rng2(20260101);
    EXPECT_GT(ks_distance(critical_stresses(*fixed.rule, proto, n, rng2), p.strength.sigma_T, d, p.strength.d0, m),
              0.3);
  }
}

// The draw is made once per grain (in init_grain) and kept: deciding again does not redraw.
TEST(RandomPfRule, DrawnOncePerGrainAndKept) {
  const MadeRule r = make_breakage_rule("random_pf", test::table1_params());
  GrainState g = make_grain_state(test::make_box(1, 1, 1), 0);
  Rng rng(77);
  r.rule->init_grain(g, rng);
  ASSERT_TRUE(g.pf_sample.has_value());
  const double pf = *g.pf_sample;
  EXPECT_GT(pf, 0.0);
  EXPECT_LT(pf, 1.0);
  const double s0 = r.rule->decide(g, tension(), rng).sigma_critical;
  for (int i = 0; i < 10; ++i) EXPECT_EQ(r.rule->decide(g, tension(), rng).sigma_critical, s0);
  EXPECT_EQ(*g.pf_sample, pf);
  EXPECT_EQ(s0, critical_stress(16000.0, g.measures.circumscribed_diameter, 2.0, 3.0, pf).value);
  // A new grain (e.g. a child) draws afresh.
  GrainState child = g;
  r.rule->init_grain(child, rng);
  EXPECT_NE(*child.pf_sample, pf);
}

TEST(RandomPfRule, UnsampledGrainIsRefusedByName) {
  const MadeRule r = make_breakage_rule("random_pf", test::table1_params());
  const GrainState g = make_grain_state(test::make_box(1, 1, 1), 0);
  Rng rng(1);
  const BreakDecision d = r.rule->decide(g, test::stress_with_axes(Vec3(1e9, 1e9, 1e9), Mat3::Identity()), rng);
  EXPECT_EQ(d.status, BreakageStatus::kStrengthNotSampled);
  EXPECT_FALSE(d.breaks);
}

TEST(RandomPfRule, SameSeedSameBitsOtherSeedOtherDraws) {
  const MadeRule r = make_breakage_rule("random_pf", test::table1_params());
  const GrainState proto = make_grain_state(test::make_box(1, 1, 1), 0);
  auto draws = [&](std::uint64_t seed) {
    Rng rng(seed);
    std::vector<double> v;
    for (int i = 0; i < 50; ++i) {
      GrainState g = proto;
      r.rule->init_grain(g, rng);
      v.push_back(*g.pf_sample);
    }
    return v;
  };
  EXPECT_EQ(draws(123), draws(123));
  EXPECT_NE(draws(123), draws(124));
}

}  // namespace
}  // namespace crush
