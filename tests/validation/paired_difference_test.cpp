// The paired difference of compare-rules (validation/compare.h) on synthetic records: a tiny case whose one
// statistic is the mean first-break force of its records.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "validation/compare.h"

namespace {

using namespace crush;
using namespace crush::validation;

class MeanForce final : public ValidationCase {
 public:
  std::string name() const override { return "mean_force"; }
  std::vector<std::string> scenes() const override { return {}; }
  std::vector<Scene> realisations(Tier, const TierScenes&) const override { return {}; }
  CaseResult evaluate(Tier, const std::vector<RunRecord>& records, const Published&) const override {
    CaseResult res;
    double sum = 0.0;
    for (const RunRecord& r : records) sum += r.first_break->top_force_N;
    Statistic s;
    s.name = "mean_force.value";
    s.measured = sum / static_cast<double>(records.size());
    res.statistics.push_back(s);
    return res;
  }
};

// n records with seeds 1..n and forces scattered widely between seeds (what the rules share), plus `shift` and a
// rule noise of scale `noise` that is exactly zero-mean over the records (+u, -u in pairs), so the true
// difference of the means is `shift` while the bootstrap still sees the noise.
std::vector<RunRecord> records(int n, double shift, double noise, std::uint64_t gen_seed) {
  std::mt19937_64 gen(7);  // the same grains for every call
  std::normal_distribution<double> grain(100.0, 30.0);
  std::mt19937_64 g2(gen_seed);
  std::normal_distribution<double> rule(0.0, noise);
  std::vector<RunRecord> out;
  double u = 0.0;
  for (int i = 0; i < n; ++i) {
    RunRecord r;
    r.seed = static_cast<std::uint64_t>(i + 1);
    BreakEvent b;
    if (i % 2 == 0) u = noise > 0.0 ? rule(g2) : 0.0;
    b.top_force_N = grain(gen) + shift + (i % 2 == 0 ? u : -u);
    r.first_break = b;
    out.push_back(r);
  }
  return out;
}

TEST(PairedDifference, IdenticalRulesGiveZero) {
  const auto a = records(12, 0.0, 0.0, 1);
  const auto d = paired_differences(MeanForce(), Tier::kSmoke, std::vector<int>(12, 0), a, a, {}, 200, 15);
  ASSERT_EQ(d.count("mean_force.value"), 1u);
  const PairedDifference& p = d.at("mean_force.value");
  EXPECT_EQ(p.value, 0.0);
  EXPECT_EQ(p.ci95_lo, 0.0);
  EXPECT_EQ(p.ci95_hi, 0.0);
  EXPECT_EQ(p.replicates, 200);
}

TEST(PairedDifference, AKnownShiftIsRecoveredWithAnIntervalNarrowerThanTheSeedScatter) {
  const auto a = records(20, 0.0, 0.0, 1);
  const auto b = records(20, 5.0, 1.0, 2);  // +5 N with 1 N of rule noise on 30 N of seed scatter
  const auto d = paired_differences(MeanForce(), Tier::kSmoke, std::vector<int>(20, 0), a, b, {}, 400, 15);
  const PairedDifference& p = d.at("mean_force.value");
  EXPECT_NEAR(p.value, 5.0, 1e-9);
  EXPECT_LT(p.ci95_lo, 5.0);
  EXPECT_GT(p.ci95_hi, 5.0);
  EXPECT_GT(p.ci95_lo, 0.0);  // paired: the 30 N seed scatter cancels (unpaired, the interval would span +-13 N)
  EXPECT_LT(p.ci95_hi - p.ci95_lo, 3.0);
}

TEST(PairedDifference, FixedSeedReproducesTheInterval) {
  const auto a = records(10, 0.0, 0.0, 1), b = records(10, 2.0, 3.0, 3);
  const std::vector<int> strata = {0, 0, 0, 0, 0, 1, 1, 1, 1, 1};
  const auto d1 = paired_differences(MeanForce(), Tier::kCi, strata, a, b, {}, 100, 99);
  const auto d2 = paired_differences(MeanForce(), Tier::kCi, strata, a, b, {}, 100, 99);
  EXPECT_EQ(d1.at("mean_force.value").ci95_lo, d2.at("mean_force.value").ci95_lo);
  EXPECT_EQ(d1.at("mean_force.value").ci95_hi, d2.at("mean_force.value").ci95_hi);
}

TEST(PairedDifference, RefusesRecordsThatDoNotShareTheirSeeds) {
  auto a = records(4, 0.0, 0.0, 1), b = records(4, 0.0, 0.0, 1);
  b[2].seed = 99;
  EXPECT_THROW(paired_differences(MeanForce(), Tier::kCi, std::vector<int>(4, 0), a, b, {}, 20, 1),
               std::invalid_argument);
}

}  // namespace
