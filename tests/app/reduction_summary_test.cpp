// The report's Reductions section: every kept sweep as a table of its statistics against the swept
// value, the failing entries marked, the cheapest passing value named, the PNG copied and linked; a
// broken sweep file is refused naming the file and the key.
#include "app/io/reduction_summary.h"

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace crush::io {
namespace {

namespace fs = std::filesystem;

std::string fresh_dir(const std::string& name) {
  const std::string d = std::string(CRUSHBENCH_BINARY_DIR) + "/io_test_tmp/reductions_" + name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

const char* kSweep = R"({"case": "strength_scaling", "key": "grain.vertices", "scene": "single", "tier": "ci",
  "values": ["10", "30"],
  "statistics": {"strength_scaling.force_exponent": {"measured": [1.057, 0.997], "ci95": [[1.0, 1.1], [0.9, 1.1]],
                                                     "published": 1, "tolerance": 0.1, "pass": [true, true]},
                 "strength_scaling.force_prefactor_kN_per_cm": {"measured": [1.93, 3.66], "ci95": [[1, 2], [3, 4]],
                                                     "published": 2, "tolerance": 1, "pass": [true, false]}},
  "wall_time_s": [14.4, 9.9], "cheapest_passing": "10", "measured_with": "commit abc; contact lever"})";

TEST(ReductionSection, TablesEverySweepWithFailuresMarked) {
  const std::string dir = fresh_dir("ok");
  write(dir + "/reductions_strength_scaling_grain.vertices.json", kSweep);
  write(dir + "/reductions_strength_scaling_grain.vertices.png", "png bytes");
  write(dir + "/unrelated.json", "not a sweep");  // ignored: not reductions_*.json
  const std::string out = fresh_dir("ok_out");
  const ReductionSection s = reduction_section(dir, out);
  ASSERT_EQ(s.sweeps.size(), 1u);
  EXPECT_NE(s.markdown.find("## Reductions"), std::string::npos);
  EXPECT_NE(s.markdown.find("### strength_scaling against `grain.vertices` (tier ci)"), std::string::npos) << s.markdown;
  EXPECT_NE(s.markdown.find("| strength_scaling.force_exponent | 1 | 0.1 | 1.057 | 0.997 |"), std::string::npos)
      << s.markdown;
  EXPECT_NE(s.markdown.find("| 1.93 | 3.66 **(fail)** |"), std::string::npos) << s.markdown;
  EXPECT_NE(s.markdown.find("Measured with: commit abc; contact lever."), std::string::npos) << s.markdown;
  EXPECT_NE(s.markdown.find("| case wall time (s) | | | 14.4 | 9.9 |"), std::string::npos) << s.markdown;
  EXPECT_NE(s.markdown.find("Cheapest value keeping every statistic within tolerance: 10."), std::string::npos);
  EXPECT_NE(s.markdown.find("(reductions/reductions_strength_scaling_grain.vertices.png)"), std::string::npos);
  EXPECT_TRUE(fs::exists(out + "/reductions/reductions_strength_scaling_grain.vertices.png"));
}

TEST(ReductionSection, NoFolderOrNoSweepGivesNoSection) {
  EXPECT_TRUE(reduction_section(std::string(CRUSHBENCH_BINARY_DIR) + "/io_test_tmp/no_such_dir", "").markdown.empty());
  const std::string dir = fresh_dir("empty");
  const ReductionSection s = reduction_section(dir, "");
  EXPECT_TRUE(s.markdown.empty());
  EXPECT_TRUE(s.sweeps.empty());
}

TEST(ReductionSection, NoneMeetingToleranceIsSaid) {
  const std::string dir = fresh_dir("none");
  std::string sweep = kSweep;
  sweep.replace(sweep.find("\"cheapest_passing\": \"10\""), 24, "\"cheapest_passing\": null");
  write(dir + "/reductions_a_b.json", sweep);
  EXPECT_NE(reduction_section(dir, "").markdown.find("within tolerance: none."), std::string::npos);
}

// A sweep written since the three outcomes: each entry marked by its outcome (reproduced unmarked), the
// entries that moved from the reference value marked, and the reference and the cheapest agreeing value named.
const char* kRateSweep = R"({"case": "packed_bed", "key": "loading.rate", "tier": "ci", "values": ["2e5", "2.5e4"],
  "statistics": {"packed_bed_psd.alpha": {"measured": [2.03, 2.8], "ci95": [[1.9, 2.1], [2.7, 2.9]],
                   "published": 2.45, "tolerance": 0.4, "pass": [false, true],
                   "outcome": ["not reproduced", "reproduced"], "agrees": [false, true]},
                 "packed_bed.quasi_static_inertial_number": {"measured": [0.023, 0.004], "ci95": [null, null],
                   "published": null, "tolerance": null, "pass": [false, false],
                   "outcome": ["not reproduced", "not reproduced"], "agrees": [true, true]},
                 "packed_bed_coordination.c_final": {"measured": [1.0, 1.6], "ci95": [[0.5, 1.5], [1.0, 2.2]],
                   "published": 2.1, "tolerance": 1.05, "pass": [false, false],
                   "outcome": ["inconclusive", "inconclusive"], "agrees": [true, true]}},
  "wall_time_s": [300, 2400], "cheapest_passing": null, "reference": "2.5e4", "cheapest_agreeing": "2.5e4"})";

TEST(ReductionSection, OutcomesAndMovesFromTheReferenceAreMarked) {
  const std::string dir = fresh_dir("rate");
  write(dir + "/reductions_packed_bed_loading.rate.json", kRateSweep);
  const std::string md = reduction_section(dir, "").markdown;
  EXPECT_NE(md.find("| packed_bed_psd.alpha | 2.45 | 0.4 | 2.03 **(not reproduced)** *moved* | 2.8 |"), std::string::npos)
      << md;
  EXPECT_NE(md.find("| 0.023 **(not reproduced)** | 0.004 **(not reproduced)** |"), std::string::npos) << md;
  EXPECT_NE(md.find("| 1 (inconclusive) | 1.6 (inconclusive) |"), std::string::npos) << md;
  EXPECT_EQ(md.find("(fail)"), std::string::npos) << md;   // outcomes replace the old pass/fail mark
  EXPECT_NE(md.find("Reference (the most accurate value): 2.5e4."), std::string::npos) << md;
  EXPECT_NE(md.find("Cheapest value whose statistics all agree with the reference: 2.5e4."), std::string::npos) << md;
  // The mark follows the data: the same entry agreeing is not marked.
  std::string agreeing = kRateSweep;
  agreeing.replace(agreeing.find("\"agrees\": [false, true]"), 23, "\"agrees\": [true, true] ");
  write(dir + "/reductions_packed_bed_loading.rate.json", agreeing);
  const std::string md2 = reduction_section(dir, "").markdown;
  EXPECT_NE(md2.find("| 2.03 **(not reproduced)** | 2.8 |"), std::string::npos) << md2;
  EXPECT_NE(md2.find("by more than the combined 95% intervals (by more"), std::string::npos) << md2;
  // A sweep judged with --bootstrap says that its intervals are over the realisations.
  std::string boot = kRateSweep;
  boot.replace(boot.find("\"reference\""), 0, "\"bootstrap\": 200, ");
  write(dir + "/reductions_packed_bed_loading.rate.json", boot);
  const std::string md3 = reduction_section(dir, "").markdown;
  EXPECT_NE(md3.find("combined 95% intervals over the realisations (their records resampled 200 times;"),
            std::string::npos)
      << md3;
}

void expect_refused(const std::string& text, const std::string& needle) {
  const std::string dir = fresh_dir("bad");
  write(dir + "/reductions_x_y.json", text);
  try {
    reduction_section(dir, "");
    FAIL() << "accepted: " << text;
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("reductions_x_y.json"), std::string::npos) << what;
    EXPECT_NE(what.find(needle), std::string::npos) << what;
  }
}

TEST(ReductionSection, BrokenSweepFilesAreRefusedByName) {
  expect_refused("{ not json", "not JSON");
  expect_refused(R"({"case": "c", "key": "k", "statistics": {}, "wall_time_s": [1]})", "'values'");
  expect_refused(R"({"case": "c", "key": "k", "values": ["1", "2"], "statistics": {}, "wall_time_s": [1]})",
                 "wall_time_s");
  expect_refused(R"({"case": "c", "key": "k", "values": ["1"], "wall_time_s": [1],
                     "statistics": {"s": {"measured": [1, 2], "pass": [true]}}})",
                 "statistic 's'");
  expect_refused(R"({"case": 3, "key": "k", "values": ["1"], "wall_time_s": [1], "statistics": {}})", "wrong type");
  expect_refused(R"({"case": "c", "key": "k", "values": ["1"], "wall_time_s": [1],
                     "statistics": {"s": {"measured": [1], "pass": [true], "outcome": ["reproduced", "inconclusive"]}}})",
                 "'outcome'");
}

}  // namespace
}  // namespace crush::io
