// The single-grain case (Figs. 5 and 6) evaluated on synthetic RunRecords. An ensemble built to show what
// the paper reports (fracture area exponential in u_z on [2.5, 4] cm; log-normal fragment sizes whose
// scale follows h^0.7) must pass every statistic, and ensembles that contradict each finding (a linear
// A(u_z), power-law fragment sizes) must fail the statistic that tests it. The published values are read
// from the real data/published/iliev2019.toml, flattened as `crushbench validate` does.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "validation/cases/case.h"
#include "validation/published_values.h"
#include "validation/gsl_samples.h"

namespace crush::validation {

std::unique_ptr<ValidationCase> make_single_grain_case();

namespace {

using stats::testing::GslRng;

using test_data::published;

constexpr double kD0 = 0.05;                               // m, the initial grain's circumscribed d
constexpr double kHeightsCm[] = {3.0, 2.0, 1.5, 1.0};      // the CI scene's snapshot heights
constexpr double kGamma = 0.7;                             // the scale of d/d_max follows h^gamma

enum class Area { kExponential, kLinear };
enum class Sizes { kLogNormal, kPowerLaw, kTwoSizes };

// One realisation: A(u_z) sampled every 0.1 mm of plate travel to 4.2 cm, and fragments at every height.
RunRecord make_record(std::uint64_t seed, Area area, Sizes sizes) {
  GslRng rng(seed);
  RunRecord r;
  r.seed = seed;
  r.ok = true;
  r.status = "stop_height";
  r.initial_diameter_m = kD0;
  const double jitter = 1.0 + 0.1 * (gsl_rng_uniform(rng.get()) - 0.5);  // realisations differ a little
  for (int i = 0; i <= 420; ++i) {
    TimeRow row;
    row.u_z_m = i * 1e-4;
    const double u_cm = row.u_z_m * 100.0;
    double a_cm2 = 0.0;  // no fracture before the first break at 1.5 cm
    if (u_cm >= 1.5)
      a_cm2 = area == Area::kExponential ? 5.0 * jitter * std::exp(1.3 * (u_cm - 1.5))
                                         : 40.0 * jitter * (u_cm - 1.4);
    row.fracture_area_m2 = a_cm2 * 1e-4;
    r.series.push_back(row);
  }
  for (double h_cm : kHeightsCm) {
    Snapshot s;
    s.h_m = h_cm / 100.0;
    s.tag = height_tag(s.h_m);
    // Median d/d_max at this height: small enough that the volume-weighted distribution (median
    // e^{3 sigma^2} = 2.1x larger) is not cut by d <= d_max.
    const double scale = 0.08 * std::pow(h_cm / 3.0, kGamma);
    std::vector<double> x;
    if (sizes == Sizes::kLogNormal) x = rng.lognormal(150, std::log(scale), 0.5);
    if (sizes == Sizes::kPowerLaw) x = rng.power_law(400, 2.45, 0.01);
    if (sizes == Sizes::kTwoSizes)  // two sieve classes, 2% scatter: equal volume in each, far from log-normal
      for (int i = 0; i < 200; ++i)
        x.push_back((i < 160 ? 0.05 : 0.1) * (1.0 + 0.02 * (gsl_rng_uniform(rng.get()) - 0.5)));
    std::int64_t id = 0;
    for (double xi : x) {
      if (!(xi < 1.0)) continue;  // no fragment exceeds the initial grain
      FragmentRecord f;
      f.id = ++id;
      f.generation = 3;
      f.diameter_m = xi * kD0;
      f.volume_m3 = std::pow(f.diameter_m, 3);
      s.fragments.push_back(f);
    }
    r.snapshots.push_back(s);
  }
  return r;
}

std::vector<RunRecord> ensemble(Area area, Sizes sizes, int n = 4) {
  std::vector<RunRecord> out;
  for (int i = 0; i < n; ++i) out.push_back(make_record(2000 + static_cast<std::uint64_t>(i), area, sizes));
  return out;
}

std::map<std::string, Statistic> by_name(const CaseResult& res) {
  std::map<std::string, Statistic> m;
  for (const Statistic& s : res.statistics) m[s.name] = s;
  return m;
}

TEST(SingleGrainCase, PaperLikeEnsemblePassesEveryStatistic) {
  const auto c = make_single_grain_case();
  const auto res = c->evaluate(Tier::kCi, ensemble(Area::kExponential, Sizes::kLogNormal), published());
  const auto s = by_name(res);
  ASSERT_EQ(s.size(), 4u);
  for (const auto& [name, st] : s)
    EXPECT_EQ(st.outcome, Outcome::kReproduced) << name << " = " << st.measured << " (" << st.reason << "; " << st.note << ")";
  // A pure exponential on the grid: far better than a line on the same response A.
  EXPECT_GT(s.at("single_grain_fracture_area.exp_vs_linear_aic").measured, 10.0);
  EXPECT_NE(s.at("single_grain_fracture_area.exp_vs_linear_aic").note.find("4 of 4 prefer the exponential"), std::string::npos)
      << s.at("single_grain_fracture_area.exp_vs_linear_aic").note;
  // gamma is recovered from 4 x 150 fragments per height within 0.1 (the CI tolerance is 0.35).
  EXPECT_NEAR(s.at("single_grain_psd.collapse_gamma").measured, kGamma, 0.1);
  EXPECT_GT(s.at("single_grain_psd.vuong_z").measured, 0.0);
  EXPECT_EQ(res.realisations, 4);
  EXPECT_EQ(res.failed_realisations, 0);
}

TEST(SingleGrainCase, LinearFractureAreaFailsTheExponentialTest) {
  const auto c = make_single_grain_case();
  const auto s = by_name(c->evaluate(Tier::kCi, ensemble(Area::kLinear, Sizes::kLogNormal), published()));
  const Statistic& a = s.at("single_grain_fracture_area.exp_vs_linear_aic");
  EXPECT_EQ(a.outcome, Outcome::kNotReproduced) << a.measured << " " << a.reason;
  EXPECT_NE(a.note.find("0 of 4 prefer the exponential"), std::string::npos) << a.note;
  EXPECT_TRUE(s.at("single_grain_psd.lognormal_ks_p").pass);  // the sizes are still log-normal
}

// A plate that stopped at 3 cm never reached the end of the [2.5, 4] cm window: the statistic is missing
// (not reproduced, with the reason), not fitted on the last A carried across the window.
TEST(SingleGrainCase, WindowNeverReachedIsMissingNotFlat) {
  const auto c = make_single_grain_case();
  auto records = ensemble(Area::kExponential, Sizes::kLogNormal);
  for (RunRecord& r : records)
    while (!r.series.empty() && r.series.back().u_z_m > 0.03) r.series.pop_back();
  const Statistic a = by_name(c->evaluate(Tier::kCi, records, published())).at("single_grain_fracture_area.exp_vs_linear_aic");
  EXPECT_EQ(a.outcome, Outcome::kNotReproduced);
  EXPECT_NE(a.reason.find("missing data: window [2.5, 4] cm not reached"), std::string::npos) << a.reason;
}

// A realisation without the lowest snapshot: the PSD statistics are missing, not computed without it.
TEST(SingleGrainCase, SnapshotNeverTakenIsMissing) {
  const auto c = make_single_grain_case();
  auto records = ensemble(Area::kExponential, Sizes::kLogNormal);
  records[1].snapshots.pop_back();
  const auto s = by_name(c->evaluate(Tier::kCi, records, published()));
  for (const char* n : {"single_grain_psd.collapse_gamma", "single_grain_psd.lognormal_ks_p", "single_grain_psd.vuong_z"}) {
    EXPECT_EQ(s.at(n).outcome, Outcome::kNotReproduced) << n;
    EXPECT_NE(s.at(n).reason.find("snapshot never taken"), std::string::npos) << n << ": " << s.at(n).reason;
  }
}

// time.max_time ended the run, not the scene's stop height: a failed realisation.
TEST(SingleGrainCase, RunStoppedByALimitIsFailed) {
  const auto c = make_single_grain_case();
  auto records = ensemble(Area::kExponential, Sizes::kLogNormal);
  records[0].status = "max_time";
  const auto res = c->evaluate(Tier::kCi, records, published());
  EXPECT_EQ(res.failed_realisations, 1);
}

TEST(SingleGrainCase, PowerLawFragmentsFailVuong) {
  // Vuong's test compares the two laws on the fragment counts: a power-law sample must prefer the power
  // law. (The volume-weighted KS test is not asked to reject it: weighted by d^3, a power law of exponent
  // 2.45 < 4 puts its volume in the few largest fragments, so the KS test has almost no effective sample.)
  const auto c = make_single_grain_case();
  const auto s = by_name(c->evaluate(Tier::kCi, ensemble(Area::kExponential, Sizes::kPowerLaw), published()));
  EXPECT_EQ(s.at("single_grain_psd.vuong_z").outcome, Outcome::kNotReproduced) << s.at("single_grain_psd.vuong_z").measured;
  EXPECT_TRUE(s.at("single_grain_fracture_area.exp_vs_linear_aic").pass);
}

TEST(SingleGrainCase, TwoSizeFragmentsFailTheLogNormalKs) {
  const auto c = make_single_grain_case();
  const auto s = by_name(c->evaluate(Tier::kCi, ensemble(Area::kExponential, Sizes::kTwoSizes), published()));
  const Statistic& ks = s.at("single_grain_psd.lognormal_ks_p");
  EXPECT_EQ(ks.outcome, Outcome::kNotReproduced) << ks.measured << " " << ks.note;
  EXPECT_LE(ks.measured, 1.0 / 1000.0);  // no bootstrap replicate is as far: the smallest p of 999
}

TEST(SingleGrainCase, FailedRealisationsAreCountedAndLeftOut) {
  const auto c = make_single_grain_case();
  auto records = ensemble(Area::kExponential, Sizes::kLogNormal);
  const auto clean = by_name(c->evaluate(Tier::kCi, records, published()));
  RunRecord bad;
  bad.seed = 9999;
  bad.ok = false;
  bad.status = "nan";
  records.push_back(bad);
  const auto res = c->evaluate(Tier::kCi, records, published());
  EXPECT_EQ(res.realisations, 5);
  EXPECT_EQ(res.failed_realisations, 1);
  const auto s = by_name(res);
  for (const auto& [name, st] : clean) EXPECT_EQ(s.at(name).measured, st.measured) << name;
}

TEST(SingleGrainCase, NoRecordsGiveFailuresNotNumbers) {
  const auto c = make_single_grain_case();
  const auto res = c->evaluate(Tier::kCi, {}, published());
  EXPECT_EQ(res.statistics.size(), 4u);  // shown as missing, not left out
  for (const Statistic& st : res.statistics) {
    EXPECT_FALSE(st.pass) << st.name;
    EXPECT_EQ(st.outcome, Outcome::kNotReproduced) << st.name;
    EXPECT_NE(st.reason.find("missing data"), std::string::npos) << st.name << ": " << st.reason;
    EXPECT_FALSE(std::isfinite(st.measured)) << st.name << " = " << st.measured;
  }
}

TEST(SingleGrainCase, SameRecordsSameBits) {
  const auto c = make_single_grain_case();
  const auto a = c->evaluate(Tier::kCi, ensemble(Area::kExponential, Sizes::kLogNormal), published());
  const auto b = c->evaluate(Tier::kCi, ensemble(Area::kExponential, Sizes::kLogNormal), published());
  ASSERT_EQ(a.statistics.size(), b.statistics.size());
  for (std::size_t i = 0; i < a.statistics.size(); ++i) {
    EXPECT_EQ(a.statistics[i].measured, b.statistics[i].measured) << a.statistics[i].name;
    EXPECT_EQ(a.statistics[i].note, b.statistics[i].note) << a.statistics[i].name;
  }
}

TEST(SingleGrainCase, RealisationsUseTheTierCountsAndDistinctSeeds) {
  const auto c = make_single_grain_case();
  const TierScenes scenes = {{"single_grain", Scene{}}};
  EXPECT_EQ(c->scenes(), (std::vector<std::string>{"single_grain"}));
  EXPECT_THROW(c->realisations(Tier::kCi, TierScenes{}), std::out_of_range);  // a scene it names, not loaded
  const auto ci = c->realisations(Tier::kCi, scenes);
  const auto nightly = c->realisations(Tier::kNightly, scenes);
  EXPECT_EQ(ci.size(), 4u);
  EXPECT_EQ(nightly.size(), 20u);
  for (std::size_t i = 0; i < nightly.size(); ++i) {
    EXPECT_EQ(nightly[i].seed, 2000u + i);
    EXPECT_FALSE(nightly[i].stop.first_break);
  }
}

}  // namespace
}  // namespace crush::validation
