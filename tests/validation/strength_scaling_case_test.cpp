// The strength-scaling case (Fig. 3) evaluated on synthetic RunRecords: first breaks drawn with F_c = 2.0 d
// kN/cm and sigma_zz_c = -98 / d MPa cm (15% log-normal scatter, as random grains give) must pass every
// statistic and recover the laws; F_c ~ d^2 or a weaker criterion must fail the statistic that tests it.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "validation/cases/case.h"
#include "validation/published_values.h"
#include "validation/gsl_samples.h"

namespace crush::validation {

std::unique_ptr<ValidationCase> make_strength_scaling_case();

namespace {

using stats::testing::GslRng;

using test_data::published;

struct Law {
  double force_exponent = 1.0, force_kN = 2.0;      // F_c = force_kN (d / cm)^force_exponent
  double stress_exponent = -1.0, stress_MPa = 98.0;  // |sigma_zz_c| = stress_MPa (d / cm)^stress_exponent
};

// Records in the order of the case's realisations(): for each scene, a first break on the law, with the
// diameter the scene's generating sphere.
std::vector<RunRecord> records_for(const ValidationCase& c, const Law& law, unsigned long seed = 5) {
  GslRng rng(seed);
  std::vector<RunRecord> out;
  for (const Scene& s : c.realisations(Tier::kCi, TierScenes{{"single_grain", Scene{}}})) {
    const double d_cm = 2.0 * s.grain.size_m * 100.0;
    RunRecord r;
    r.seed = s.seed;
    r.ok = true;
    r.status = "stop_first_break";
    BreakEvent b;
    b.top_force_N = 1e3 * law.force_kN * std::pow(d_cm, law.force_exponent) * gsl_ran_lognormal(rng.get(), 0.0, 0.15);
    b.sigma_zz_Pa = -1e6 * law.stress_MPa * std::pow(d_cm, law.stress_exponent) * gsl_ran_lognormal(rng.get(), 0.0, 0.15);
    b.diameter_m = d_cm / 100.0;
    r.first_break = b;
    out.push_back(r);
  }
  return out;
}

std::map<std::string, Statistic> by_name(const CaseResult& res) {
  std::map<std::string, Statistic> m;
  for (const Statistic& s : res.statistics) m[s.name] = s;
  return m;
}

TEST(StrengthScalingCase, FiveSizesOverADecadeTenEach) {
  const auto c = make_strength_scaling_case();
  const auto scenes = c->realisations(Tier::kCi, TierScenes{{"single_grain", Scene{}}});
  ASSERT_EQ(scenes.size(), 50u);
  std::map<double, int> per_size;
  for (const Scene& s : scenes) {
    ++per_size[s.grain.size_m];
    EXPECT_TRUE(s.stop.first_break);
    EXPECT_EQ(s.grain.half_axes, Vec3(1.0, 1.0, 1.0));  // sphere-generated
  }
  ASSERT_EQ(per_size.size(), 5u);
  for (const auto& [r, n] : per_size) EXPECT_EQ(n, 10) << r;
  EXPECT_NEAR(per_size.rbegin()->first / per_size.begin()->first, 10.0, 1e-12);  // a decade of d
}

TEST(StrengthScalingCase, PaperLawsPassAndAreRecovered) {
  const auto c = make_strength_scaling_case();
  const auto s = by_name(c->evaluate(Tier::kCi, records_for(*c, Law{}), published()));
  ASSERT_EQ(s.size(), 4u);
  // At 15% scatter and 50 grains the stress prefactor's interval (about +-7%) can reach the +-10% band's
  // edge: inconclusive is an honest outcome for it, never "not reproduced".
  for (const auto& [name, st] : s) {
    if (name == "strength_scaling.stress_prefactor_MPa_cm") EXPECT_NE(st.outcome, Outcome::kNotReproduced) << st.reason;
    else EXPECT_EQ(st.outcome, Outcome::kReproduced) << name << " = " << st.measured << ": " << st.reason;
  }
  // 50 points, 15% scatter over a decade: the slope's standard error is ~0.03, the prefactor's ~4%.
  EXPECT_NEAR(s.at("strength_scaling.force_exponent").measured, 1.0, 0.1);
  EXPECT_NEAR(s.at("strength_scaling.stress_exponent").measured, -1.0, 0.1);
  EXPECT_NEAR(s.at("strength_scaling.force_prefactor_kN_per_cm").measured, 2.0, 0.2);
  EXPECT_NEAR(s.at("strength_scaling.stress_prefactor_MPa_cm").measured, 98.0, 10.0);
  const Statistic& fe = s.at("strength_scaling.force_exponent");
  EXPECT_LT(fe.ci95_lo, fe.measured);
  EXPECT_GT(fe.ci95_hi, fe.measured);
}

TEST(StrengthScalingCase, ForceGrowingWithTheAreaFailsTheExponent) {
  const auto c = make_strength_scaling_case();
  Law law;
  law.force_exponent = 2.0;  // what a size-independent strength would give
  law.stress_exponent = 0.0;
  const auto s = by_name(c->evaluate(Tier::kCi, records_for(*c, law), published()));
  EXPECT_EQ(s.at("strength_scaling.force_exponent").outcome, Outcome::kNotReproduced);
  EXPECT_EQ(s.at("strength_scaling.stress_exponent").outcome, Outcome::kNotReproduced);
}

TEST(StrengthScalingCase, WeakCriterionFailsTheStressPrefactor) {
  const auto c = make_strength_scaling_case();
  Law law;
  law.stress_MPa = 75.0;  // 23% below the paper: its interval (about +-7%) outside the +-10% band
  const auto s = by_name(c->evaluate(Tier::kCi, records_for(*c, law), published()));
  EXPECT_EQ(s.at("strength_scaling.stress_prefactor_MPa_cm").outcome, Outcome::kNotReproduced)
      << s.at("strength_scaling.stress_prefactor_MPa_cm").reason;
  EXPECT_TRUE(s.at("strength_scaling.stress_exponent").pass);
}

TEST(StrengthScalingCase, RunsWithoutABreakAreCountedAsFailed) {
  const auto c = make_strength_scaling_case();
  auto records = records_for(*c, Law{});
  records[0].first_break.reset();
  records[1].ok = false;
  const auto res = c->evaluate(Tier::kCi, records, published());
  EXPECT_EQ(res.realisations, 50);
  EXPECT_EQ(res.failed_realisations, 2);
  for (const Statistic& st : res.statistics) EXPECT_TRUE(std::isfinite(st.measured)) << st.name;
  records[2].status = "max_steps";  // ended by time.max_steps, not by the first break
  EXPECT_EQ(c->evaluate(Tier::kCi, records, published()).failed_realisations, 3);
}

TEST(StrengthScalingCase, SameRecordsSameBits) {
  const auto c = make_strength_scaling_case();
  const auto a = c->evaluate(Tier::kCi, records_for(*c, Law{}), published());
  const auto b = c->evaluate(Tier::kCi, records_for(*c, Law{}), published());
  ASSERT_EQ(a.statistics.size(), b.statistics.size());
  for (std::size_t i = 0; i < a.statistics.size(); ++i)
    EXPECT_EQ(a.statistics[i].measured, b.statistics[i].measured) << a.statistics[i].name;
}

}  // namespace
}  // namespace crush::validation
