// The packed-bed case evaluated on synthetic RunRecords: one ensemble built to show what the paper reports
// (power law 2.45, c(F) on the published line, vertical anisotropy fading for all contacts, spanning
// chains until the final load, first fracture at 18/102 of the final load, final strain 0.25) must pass,
// and one that contradicts each finding must fail it. The published values are read from the real
// data/published/iliev2019.toml, flattened as `crushbench validate` does.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>

#include <nlohmann/json.hpp>

#include "solver/dynamics/world.h"
#include "validation/cases/case.h"
#include "validation/published_values.h"
#include "validation/gsl_samples.h"
#include "validation/packed_bed_stats.h"

namespace crush::validation {

std::unique_ptr<ValidationCase> make_packed_bed_case();

namespace {

using stats::testing::GslRng;

using test_data::published;

constexpr double kLoadsKN[] = {30.0, 54.0, 66.0, 78.0, 90.0, 102.0};
constexpr double kFinalN = 20e3;  // the CI scene's final load
constexpr double kRate = 2e5;     // N/s
constexpr double kH0 = 0.3;       // m
constexpr double kDmax = 0.05;    // m

// What a synthetic ensemble shows, per paper load k.
struct Truth {
  double alpha = 2.45;
  std::vector<double> unbroken;  // fraction of fragments still near d_max (the PSD converges as it falls)
  std::vector<double> c;         // <z> = z_amplitude exp(c x) [1 + v_shape (x - 0.65)^2]
  double z_amplitude = 3.1;      // 3.1 exp(2.1) ~ 25: the paper's "<z> up to 25" for the largest grains
  double fragments_per_grain = 60.0;  // the paper's 30 000 from 500 grains
  double v_shape = 0.0;          // > 0: not an exponential in x
  std::vector<double> a_all;     // a_n of the contacts with small fragments
  std::vector<double> a_big;     // a_n of the contacts between grains of < 4 generations
  std::vector<bool> spans;
  double first_fracture_fraction = 18.0 / 102.0;
  double first_fracture_strain = 2.6 / 30.4;
  double final_strain = 0.25;
};

Truth paper_like() {
  Truth t;
  for (double f : kLoadsKN) {
    const double s = 1.0 - f / 102.0;
    t.unbroken.push_back(0.5 * s * s);
    t.c.push_back(1.0 + (f - 54.0) * 0.275 / 12.0);
    t.a_all.push_back(0.8 - 0.9 * (f - 30.0) / 72.0);  // 0.8 at 30 kN to -0.1 at 102 kN
    t.a_big.push_back(0.9 - 0.4 * (f - 30.0) / 72.0);  // 0.9 to 0.5: still vertical
    t.spans.push_back(f < 100.0);
  }
  return t;
}

Truth contrary() {
  Truth t = paper_like();
  t.alpha = 1.3;
  for (std::size_t k = 0; k < t.c.size(); ++k) {
    t.unbroken[k] = 0.3 * std::pow(static_cast<double>(k) / 5.0, 3.0);  // the size distribution drifts away faster
    t.c[k] = 0.3 - 0.2 * static_cast<double>(k);                          // falling with the load
    t.a_all[k] = -0.3 + 0.2 * static_cast<double>(k);      // more vertical with load
    t.a_big[k] = -0.5;                                     // big grains loaded sideways
    t.spans[k] = k == 5;                                   // spans only at the end
  }
  t.v_shape = 30.0;
  t.z_amplitude = 1.0;
  t.fragments_per_grain = 3.0;
  t.first_fracture_fraction = 0.7;
  t.first_fracture_strain = 0.3;
  t.final_strain = 0.05;
  return t;
}

double truncated_power_law(gsl_rng* r, double alpha, double lo, double hi) {
  const double u = gsl_rng_uniform(r);
  const double a = std::pow(lo, 1.0 - alpha), b = std::pow(hi, 1.0 - alpha);
  return std::pow(a + u * (b - a), 1.0 / (1.0 - alpha));
}

ContactPairRecord pair(std::int64_t a, std::int64_t b, double f, const Vec3& n, int ga, int gb) {
  ContactPairRecord c;
  c.id_a = a;
  c.id_b = b;
  c.normal_force_N = f;
  c.normal = n;
  c.generation_a = a < 0 ? -1 : ga;
  c.generation_b = gb;
  return c;
}

Snapshot snapshot(const GslRng& rng, const Truth& t, std::size_t k) {
  Snapshot s;
  const double load = kLoadsKN[k] / 102.0 * kFinalN;
  s.tag = load_tag(load);
  s.load_N = load;
  gsl_rng* r = rng.get();
  // Fragments: ids 1.. ; generation 0 for x > 0.5 ("big"), 6 below; one at d_max exactly.
  std::vector<std::int64_t> big, small;
  auto add = [&](double x) {
    FragmentRecord f;
    f.id = static_cast<std::int64_t>(s.fragments.size()) + 1;
    f.diameter_m = x * kDmax;
    f.volume_m3 = 0.3 * std::pow(f.diameter_m, 3.0);
    f.generation = x > 0.5 ? 0 : 6;
    const double z = t.z_amplitude * std::exp(t.c[k] * x) * (1.0 + t.v_shape * (x - 0.65) * (x - 0.65));
    f.coordination = static_cast<int>(std::lround(z));
    (x > 0.5 ? big : small).push_back(f.id);
    s.fragments.push_back(f);
  };
  add(1.0);
  for (int i = 0; i < 3000; ++i) {
    const double x = gsl_rng_uniform(r) < t.unbroken[k] ? 0.8 + 0.2 * gsl_rng_uniform(r)
                                                        : truncated_power_law(r, t.alpha, 0.2, 1.0);
    add(x);
  }
  for (int i = 0; i < 1000; ++i) add(0.02 + 0.18 * gsl_rng_uniform(r));  // below the cut
  // Contacts. The first 5 big grains form the chain; the others meet at random.
  const std::vector<std::int64_t> chain(big.begin(), big.begin() + 5);
  auto random_of = [&](const std::vector<std::int64_t>& v, std::size_t skip) {
    return v[skip + gsl_rng_uniform_int(r, v.size() - skip)];
  };
  auto dir = [&]() {
    double x, y, z;
    gsl_ran_dir_3d(r, &x, &y, &z);
    return Vec3(x, y, z);
  };
  const double f0 = 100.0;
  for (int i = 0; i < 3000; ++i) {
    const Vec3 n = dir();
    const double f = f0 * (1.0 + t.a_big[k] * packed_bed::legendre_p2(n.z()));
    s.contacts.push_back(pair(random_of(big, 5), random_of(big, 5), f, n, 0, 0));
  }
  for (int i = 0; i < 3000; ++i) {
    const Vec3 n = dir();
    // Mixed with N2 in equal numbers, so N1's a_n is the mean of a_all and a_big.
    const double a = 2.0 * t.a_all[k] - t.a_big[k];
    const double f = f0 * std::max(0.0, 1.0 + a * packed_bed::legendre_p2(n.z()));
    s.contacts.push_back(pair(random_of(big, 0), random_of(small, 0), f, n, 0, 6));
  }
  // Strong vertical chain between the plates, cut in the middle when it should not span.
  // 3 f0: above the mean (~f0), and few enough not to move the a_n of N2 by more than ~0.015.
  const double strong = 3.0 * f0;
  s.contacts.push_back(pair(kBottomPlate, chain[0], strong, Vec3::UnitZ(), -1, 0));
  for (std::size_t i = 0; i + 1 < chain.size(); ++i)
    s.contacts.push_back(pair(chain[i], chain[i + 1], (t.spans[k] || i != 2) ? strong : 0.01 * f0, Vec3::UnitZ(), 0, 0));
  s.contacts.push_back(pair(kTopPlate, chain.back(), strong, -Vec3::UnitZ(), -1, 0));
  return s;
}

RunRecord record(std::uint64_t seed, const Truth& t) {
  const GslRng rng(seed);
  RunRecord r;
  r.seed = seed;
  r.ok = true;
  r.status = "stop_force";
  r.plate_start_height_m = kH0;
  const double t_end = kFinalN / kRate;
  const double t_break = t.first_fracture_fraction * t_end;
  for (int i = 0; i <= 200; ++i) {
    TimeRow row;
    row.t_s = t_end * i / 200.0;
    row.load_N = kRate * row.t_s;
    // u_z: compaction to the first-fracture strain, then linear to the final strain.
    const double e = row.t_s <= t_break ? t.first_fracture_strain * row.t_s / t_break
                                        : t.first_fracture_strain + (t.final_strain - t.first_fracture_strain) *
                                                                        (row.t_s - t_break) / (t_end - t_break);
    row.u_z_m = e * kH0;
    row.h_m = kH0 - row.u_z_m;
    row.fracture_area_m2 = row.t_s > t_break ? 1e-3 * (row.t_s - t_break) : 0.0;
    r.series.push_back(row);
  }
  BreakEvent b;
  b.time_s = t_break;
  b.top_force_N = kRate * t_break;
  r.first_break = b;
  r.final_u_z_m = r.series.back().u_z_m;
  for (std::size_t k = 0; k < 6; ++k) r.snapshots.push_back(snapshot(rng, t, k));
  Snapshot fin = r.snapshots.back();
  fin.tag = "final";
  r.snapshots.push_back(fin);
  // The grains when loading began: as many as give the truth's fragments per grain at the end.
  const int g0 = std::max(1, static_cast<int>(std::lround(static_cast<double>(fin.fragments.size()) / t.fragments_per_grain)));
  for (TimeRow& row : r.series) row.grains = g0;
  return r;
}

std::map<std::string, Statistic> by_name(const CaseResult& res) {
  std::map<std::string, Statistic> m;
  // CRUSHBENCH_PRINT_STATISTICS=1 shows the table (for people reading the synthetic cases).
  const bool print = std::getenv("CRUSHBENCH_PRINT_STATISTICS") != nullptr;
  for (const Statistic& s : res.statistics) {
    m[s.name] = s;
    if (print)
      std::printf("%-50s measured %-10.4g [%.4g, %.4g] published %-8.4g tol %-8.4g %s\n    %s\n", s.name.c_str(),
                  s.measured, s.ci95_lo, s.ci95_hi, s.published, s.tolerance, s.pass ? "pass" : "FAIL", s.note.c_str());
  }
  return m;
}

const std::vector<std::string> kNames = {
    "packed_bed_psd.alpha",
    "packed_bed_psd.alpha_mle",
    "packed_bed_psd.alpha_increase",
    "packed_bed_psd.steady_state_ks",
    "packed_bed_coordination.c_final",
    "packed_bed_coordination.c_slope_per_kN",
    "packed_bed_coordination.exponential_r2",
    "packed_bed_anisotropy.a_n_all_first",
    "packed_bed_anisotropy.a_n_all_change",
    "packed_bed_anisotropy.a_n_big_final",
    "packed_bed_anisotropy.a_n_big_minus_all_final",
    "packed_bed_force_chains.spans_30kN",
    "packed_bed_force_chains.spans_54kN",
    "packed_bed_force_chains.spans_78kN",
    "packed_bed_force_chains.spans_102kN",
    "packed_bed_mechanics.first_fracture_load_fraction",
    "packed_bed_mechanics.first_fracture_strain",
    "packed_bed_mechanics.final_strain",
    "packed_bed_coordination.top_bin_mean_z",
    "packed_bed_mechanics.first_fracture_kN",
    "packed_bed_mechanics.fragments_per_grain",
};
// Observations: shown, never counted (a_n > 0 under a vertical load cannot fail).
const std::vector<std::string> kObservations = {"packed_bed_anisotropy.a_n_all_first",
                                                "packed_bed_anisotropy.a_n_big_final"};
bool is_observation(const std::string& n) {
  return std::find(kObservations.begin(), kObservations.end(), n) != kObservations.end();
}
// The synthetic beds end at kFinalN (20 kN), so their first fracture in kN (18/102 of it) is not the paper's
// 18 kN whatever the truth: that statistic is tested on its own below.
const std::string kAbsoluteLoad = "packed_bed_mechanics.first_fracture_kN";

TEST(PackedBedCase, PublishedValuesAreReadFromTheToml) {
  const Published& p = published();
  EXPECT_DOUBLE_EQ(published_value(p, "packed_bed_psd.alpha"), 2.45);
  EXPECT_DOUBLE_EQ(published_value(p, "packed_bed_coordination.by_load.c_102kN"), 2.1);
  EXPECT_DOUBLE_EQ(published_value(p, "packed_bed_coordination.by_load.c_66kN"), 1.275);
  EXPECT_DOUBLE_EQ(published_value(p, "packed_bed_force_chains.by_load.spans_102kN"), 0.0);
  EXPECT_DOUBLE_EQ(published_value(p, "packed_bed_force_chains.by_load.spans_30kN"), 1.0);
  EXPECT_DOUBLE_EQ(published_value(p, "packed_bed_mechanics.first_fracture_force_kN"), 18.0);
}

TEST(PackedBedCase, RealisationsScaleTheSnapshotLoadsToTheScene) {
  const auto c = make_packed_bed_case();
  EXPECT_EQ(c->name(), "packed_bed");
  TierScenes scenes;
  Scene& bed = scenes["packed_bed"];
  bed.name = "packed_bed_ci";
  bed.stop.force_N = kFinalN;
  bed.output.snapshot_force_N = {5e3};
  const std::vector<Scene> ci = c->realisations(Tier::kCi, scenes);
  ASSERT_EQ(ci.size(), 2u);
  EXPECT_EQ(c->realisations(Tier::kNightly, scenes).size(), 5u);
  EXPECT_EQ(c->realisations(Tier::kFull, scenes).size(), 10u);
  EXPECT_NE(ci[0].seed, ci[1].seed);
  ASSERT_EQ(ci[0].output.snapshot_force_N.size(), 6u);
  EXPECT_NEAR(ci[0].output.snapshot_force_N[0], 30.0 / 102.0 * kFinalN, 1e-9);
  EXPECT_DOUBLE_EQ(ci[0].output.snapshot_force_N[5], kFinalN);
}

TEST(PackedBedCase, PaperLikeEnsemblePassesEveryStatistic) {
  const Truth t = paper_like();
  // Six realisations: with two, a proportion's Wilson interval cannot leave (0.5, 1] and the t intervals
  // of one degree of freedom are wide (the CI tier's statistics are inconclusive, not reproduced).
  std::vector<RunRecord> records;
  for (std::uint64_t s = 101; s <= 106; ++s) records.push_back(record(s, t));
  const CaseResult res = make_packed_bed_case()->evaluate(Tier::kCi, records, published());
  EXPECT_EQ(res.realisations, 6);
  EXPECT_EQ(res.failed_realisations, 0);
  const auto m = by_name(res);
  for (const std::string& n : kNames) {
    ASSERT_TRUE(m.count(n)) << n;
    if (n == kAbsoluteLoad) continue;
    const Outcome want = is_observation(n) ? Outcome::kObservation : Outcome::kReproduced;
    EXPECT_EQ(m.at(n).outcome, want) << n << ": measured " << m.at(n).measured << " -- " << m.at(n).reason << " -- "
                                     << m.at(n).note;
  }
  EXPECT_EQ(res.statistics.size(), kNames.size());
  // The numbers themselves, against the truth the records were drawn from.
  EXPECT_NEAR(m.at("packed_bed_psd.alpha").measured, 2.45, 0.15);
  EXPECT_NEAR(m.at("packed_bed_psd.alpha_mle").measured, 2.45, 0.1);
  EXPECT_NEAR(m.at("packed_bed_coordination.c_final").measured, 2.1, 0.15);  // rounding z to integers
  EXPECT_NEAR(m.at("packed_bed_coordination.c_slope_per_kN").measured, 0.275 / 12.0, 0.005);
  EXPECT_NEAR(m.at("packed_bed_anisotropy.a_n_big_final").measured, 0.5, 0.05);
  EXPECT_NEAR(m.at("packed_bed_mechanics.first_fracture_load_fraction").measured, 18.0 / 102.0, 1e-6);
  EXPECT_NEAR(m.at("packed_bed_mechanics.final_strain").measured, 0.25, 1e-9);
  EXPECT_DOUBLE_EQ(m.at("packed_bed_force_chains.spans_102kN").measured, 0.0);
  EXPECT_DOUBLE_EQ(m.at("packed_bed_force_chains.spans_30kN").measured, 1.0);
  // Figures for 8 (two), 9, 10, 11 (two) and 12 (two), each with data.
  std::map<std::string, const FigureData*> figs;
  for (const FigureData& f : res.figures) figs[f.file] = &f;
  for (const char* f : {"fig8_load_displacement.png", "fig8_fracture_area.png", "fig9_force_chains.png",
                        "fig10_anisotropy.png", "fig11_psd_density.png", "fig11_psd_cvf.png",
                        "fig12_coordination.png", "fig12_c_against_load.png"}) {
    ASSERT_TRUE(figs.count(f)) << f;
    EXPECT_FALSE(figs[f]->series.empty()) << f;
  }
  bool has_published = false;
  for (const FigureSeries& s : figs["fig12_c_against_load.png"]->series) has_published |= s.style == "published";
  EXPECT_TRUE(has_published);
}

TEST(PackedBedCase, ContraryEnsembleFailsEachFinding) {
  const Truth t = contrary();
  std::vector<RunRecord> records;
  for (std::uint64_t s = 201; s <= 206; ++s) records.push_back(record(s, t));
  const auto m = by_name(make_packed_bed_case()->evaluate(Tier::kCi, records, published()));
  for (const std::string& n : kNames) {
    ASSERT_TRUE(m.count(n)) << n;
    // c_final: the contrary <z> is not an exponential (v_shape), so its c is too noisy to exclude the band;
    // it is tested on a clean exponential below.
    if (n == "packed_bed_coordination.c_final") continue;
    const Outcome want = is_observation(n) ? Outcome::kObservation : Outcome::kNotReproduced;
    EXPECT_EQ(m.at(n).outcome, want) << n << ": measured " << m.at(n).measured << " -- " << m.at(n).reason << " -- "
                                     << m.at(n).note;
  }
  Truth clean = contrary();
  clean.v_shape = 0.0;
  std::vector<RunRecord> rc;
  for (std::uint64_t s = 211; s <= 216; ++s) rc.push_back(record(s, clean));
  const auto mc = by_name(make_packed_bed_case()->evaluate(Tier::kCi, rc, published()));
  EXPECT_EQ(mc.at("packed_bed_coordination.c_final").outcome, Outcome::kNotReproduced)
      << mc.at("packed_bed_coordination.c_final").reason;
}

// Two realisations of the paper-like bed: nothing is reproduced by luck, the spanning fractions 2 of 2 are
// inconclusive (Wilson [0.34, 1]) with the count that would decide them, and 1 of 2 is never a majority.
TEST(PackedBedCase, TwoRealisationsAreInconclusiveNotReproduced) {
  const Truth t = paper_like();
  const auto m = by_name(make_packed_bed_case()->evaluate(Tier::kCi, {record(101, t), record(102, t)}, published()));
  const Statistic& s30 = m.at("packed_bed_force_chains.spans_30kN");
  EXPECT_EQ(s30.outcome, Outcome::kInconclusive) << s30.reason;
  EXPECT_EQ(s30.realisations_needed, 4) << s30.reason;  // 4/(4 + 1.96^2) > 0.5
  EXPECT_EQ(m.at("packed_bed_force_chains.spans_102kN").outcome, Outcome::kInconclusive);
}

TEST(PackedBedCase, HalfSpanningIsNotAMajority) {
  Truth t = paper_like();
  Truth u = paper_like();
  u.spans[0] = false;  // the second realisation does not span at 30 kN
  const auto m = by_name(make_packed_bed_case()->evaluate(Tier::kCi, {record(101, t), record(102, u)}, published()));
  const Statistic& s = m.at("packed_bed_force_chains.spans_30kN");
  EXPECT_DOUBLE_EQ(s.measured, 0.5);
  EXPECT_FALSE(s.pass);
  EXPECT_NE(s.outcome, Outcome::kReproduced) << s.reason;
}

// A realisation ended by time.max_time (not by its stop force) is a failed realisation, left out and counted.
TEST(PackedBedCase, RunStoppedByALimitIsAFailedRealisation) {
  const Truth t = paper_like();
  RunRecord limited = record(102, t);
  limited.status = "max_time";
  const CaseResult res = make_packed_bed_case()->evaluate(Tier::kCi, {record(101, t), limited}, published());
  EXPECT_EQ(res.failed_realisations, 1);
  EXPECT_EQ(realisation_failure(limited), "max_time (ended by a limit, not by the scene's stop)");
  EXPECT_EQ(realisation_failure(record(101, t)), "");
}

// The absolute first-fracture load: a bed whose first grain breaks at 18 kN is reproduced; one at 30 kN is not.
TEST(PackedBedCase, FirstFractureInKiloNewton) {
  for (const double kn : {18.0, 10.0}) {
    Truth t = paper_like();
    t.first_fracture_fraction = kn * 1e3 / kFinalN;
    std::vector<RunRecord> records;
    for (std::uint64_t s = 1; s <= 3; ++s) records.push_back(record(s, t));
    const auto m = by_name(make_packed_bed_case()->evaluate(Tier::kFull, records, published()));
    const Statistic& s = m.at(kAbsoluteLoad);
    EXPECT_NEAR(s.measured, kn, 0.2);
    EXPECT_EQ(s.outcome, kn == 18.0 ? Outcome::kReproduced : Outcome::kNotReproduced) << s.reason;
  }
}

TEST(PackedBedCase, FailedAndEmptyRecordsFailHonestly) {
  RunRecord bad;
  bad.ok = false;
  bad.status = "non_finite_state";
  const CaseResult res = make_packed_bed_case()->evaluate(Tier::kCi, {bad, RunRecord{}}, published());
  EXPECT_EQ(res.realisations, 2);
  EXPECT_EQ(res.failed_realisations, 2);
  for (const Statistic& s : res.statistics) {
    EXPECT_FALSE(s.pass) << s.name;
    if (!is_observation(s.name)) EXPECT_EQ(s.outcome, Outcome::kNotReproduced) << s.name << ": " << s.reason;
  }
  EXPECT_EQ(res.statistics.size(), kNames.size());
}

// The figures go through scripts/plot_report.py (the generic plotter of `crushbench validate`).
TEST(PackedBedCase, FiguresAreDrawnByThePlotScript) {
  const std::string python = CRUSHBENCH_PYTHON;
  if (python.empty() || !std::filesystem::exists(python)) GTEST_SKIP() << "no python";
  const Truth t = paper_like();
  const CaseResult res = make_packed_bed_case()->evaluate(Tier::kCi, {record(301, t)}, published());
  nlohmann::json figures = nlohmann::json::array();
  for (const FigureData& f : res.figures) {
    nlohmann::json jf = {{"file", f.file}, {"title", f.title}, {"xlabel", f.xlabel}, {"ylabel", f.ylabel},
                         {"logx", f.logx}, {"logy", f.logy}, {"series", nlohmann::json::array()}};
    for (const FigureSeries& s : f.series)
      jf["series"].push_back({{"label", s.label}, {"x", s.x}, {"y", s.y}, {"yerr", s.yerr}, {"style", s.style}});
    figures.push_back(jf);
  }
  const std::filesystem::path dir = std::filesystem::path(CRUSHBENCH_BINARY_DIR) / "packed_bed_case_test_figures";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "figures.json") << figures.dump();
  const std::string cmd = python + " " CRUSHBENCH_SOURCE_DIR "/scripts/plot_report.py " + (dir / "figures.json").string() +
                          " " + dir.string() + " > /dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  for (const FigureData& f : res.figures) EXPECT_TRUE(std::filesystem::exists(dir / f.file)) << f.file;
}

}  // namespace
}  // namespace crush::validation

namespace crush::validation {
namespace {

// A real, tiny packed bed (4 grains of 10 vertices in a 4 cm cylinder, a fast force ramp to 20 kN) run
// through the case's own scene schedule: the records must carry what the statistics read (snapshots at
// the six scaled loads, plate contacts as negative ids, a first break), whatever the numbers are.
TEST(PackedBedCase, TinyRealBedFeedsEveryStatistic) {
  Scene base;
  base.name = "packed_bed_tiny";
  base.grain.vertices = 10;
  base.grain.count = 4;
  base.grain.placement = Placement::kRandom;
  base.container.cylinder = true;
  base.container.cylinder_radius_m = 0.04;
  base.loading.mode = LoadingMode::kForce;
  base.loading.rate = 2e6;
  base.loading.plate_mass_kg = 1.0;
  base.time.dt = 2e-4;
  // Short: the test is about what the records carry, and it also runs under AddressSanitizer.
  base.deposition.max_time = 0.1;
  base.deposition.kinetic_energy_per_grain = 1e-6;
  base.breakage.enabled = true;
  base.breakage.max_generation = 10;
  base.stop.force_N = 20e3;
  base.solver.friction = 0.4;
  base.solver.gs_tolerance = 1e-5;
  base.solver.gs_max_iterations = 300;
  TierScenes scenes;
  scenes["packed_bed"] = base;
  const auto c = make_packed_bed_case();
  std::vector<Scene> todo = c->realisations(Tier::kCi, scenes);
  ASSERT_EQ(todo.size(), 2u);
  std::vector<RunRecord> records = {run_realisation(todo[0])};
  const RunRecord& r = records[0];
  ASSERT_TRUE(r.ok) << r.status << " " << r.error;
  EXPECT_EQ(r.status, "stop_force");
  EXPECT_EQ(r.snapshots.size(), 7u);  // six loads and "final"
  bool bottom = false, top = false;
  for (const ContactPairRecord& p : r.snapshots.back().contacts) {
    bottom |= p.id_a == kBottomPlate;
    top |= p.id_a == kTopPlate;
    EXPECT_GE(p.id_b, 0);  // walls only ever as id_a
  }
  EXPECT_TRUE(bottom);
  EXPECT_TRUE(top);
  const CaseResult res = c->evaluate(Tier::kCi, records, published());
  EXPECT_EQ(res.failed_realisations, 0);
  EXPECT_EQ(res.statistics.size(), kNames.size());
  const auto m = by_name(res);  // printed with CRUSHBENCH_PRINT_STATISTICS=1
  EXPECT_TRUE(std::isfinite(m.at("packed_bed_mechanics.final_strain").measured));
  EXPECT_TRUE(std::isfinite(m.at("packed_bed_force_chains.spans_102kN").measured));  // the compacted end has grain contacts
}

}  // namespace
}  // namespace crush::validation
