// scripts/compare-validation, the regression check of the validation_ci test: a report whose outcomes and
// values match data/published/expected_ci.toml passes; flipping one outcome, moving one value by more than
// its interval, or losing a statistic fails it and names the statistic. And the kept expected file covers
// exactly the statistics the CI report has (checked against the expected file itself: every entry has an
// outcome of the four, a baseline and a reason).
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include "tests/app/cli_test_util.h"

namespace crush::test {
namespace {

const std::string kScript = std::string(CRUSHBENCH_SOURCE_DIR) + "/scripts/compare-validation";

std::string dir_for(const std::string& name) {
  const std::string d = std::string(CRUSHBENCH_BINARY_DIR) + "/io_test_tmp/check_validation_" + name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

nlohmann::json report() {
  return nlohmann::json::parse(R"({"tier": "ci", "cases": {
    "a.reproduced": {"outcome": "reproduced", "measured": 1.0, "ci95": [0.9, 1.1], "reason": "r", "tolerance_reason": "t"},
    "b.not_reproduced": {"outcome": "not reproduced", "measured": 5.0, "ci95": [4.0, 6.0], "reason": "gap", "tolerance_reason": "t"},
    "c.missing": {"outcome": "not reproduced", "measured": null, "ci95": [null, null], "reason": "missing data: x", "tolerance_reason": "t"},
    "d.no_interval": {"outcome": "reproduced", "measured": 0.5, "ci95": [null, null], "reason": "r", "tolerance_reason": "t"}}})");
}

void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// Writes the expected file from `base`, then compares `now` against it.
CliResult compare(const std::string& name, const nlohmann::json& base, const nlohmann::json& now) {
  const std::string d = dir_for(name);
  write(d + "/base.json", base.dump());
  write(d + "/now.json", now.dump());
  const CliResult w = run_command(kScript + " --write-expected " + d + "/base.json");
  EXPECT_EQ(w.exit_code, 0) << w.err;
  write(d + "/expected.toml", w.out);
  return run_command(kScript + " " + d + "/now.json " + d + "/expected.toml");
}

TEST(CompareValidation, UnchangedReportPassesWithNotReproducedExpected) {
  const CliResult r = compare("same", report(), report());
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("4 statistics as expected"), std::string::npos) << r.out;
}

TEST(CompareValidation, FlippedOutcomeFailsAndIsNamed) {
  nlohmann::json now = report();
  now["cases"]["a.reproduced"]["outcome"] = "inconclusive";
  const CliResult r = compare("flip", report(), now);
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("a.reproduced: outcome changed: expected reproduced, got inconclusive"), std::string::npos) << r.out;
  // A not-reproduced statistic that becomes reproduced is a change too (the file must be updated with it).
  nlohmann::json better = report();
  better["cases"]["b.not_reproduced"]["outcome"] = "reproduced";
  EXPECT_EQ(compare("flip_better", report(), better).exit_code, 1);
}

TEST(CompareValidation, ValueMovedBeyondItsIntervalFails) {
  nlohmann::json now = report();
  now["cases"]["a.reproduced"]["measured"] = 1.08;  // within the half-width 0.1
  EXPECT_EQ(compare("small_move", report(), now).exit_code, 0);
  now["cases"]["a.reproduced"]["measured"] = 1.12;
  const CliResult r = compare("big_move", report(), now);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("a.reproduced: measured value moved by +0.12"), std::string::npos) << r.out;
  now = report();
  now["cases"]["d.no_interval"]["measured"] = 0.6;  // 20% > the 5% allowed without an interval
  EXPECT_EQ(compare("no_interval_move", report(), now).exit_code, 1);
  now = report();
  now["cases"]["c.missing"]["measured"] = 3.0;  // a missing value that appears
  EXPECT_EQ(compare("appeared", report(), now).exit_code, 1);
}

TEST(CompareValidation, AddedOrLostStatisticFails) {
  nlohmann::json now = report();
  now["cases"].erase("b.not_reproduced");
  CliResult r = compare("lost", report(), now);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("b.not_reproduced: expected (not reproduced) but not in the report"), std::string::npos) << r.out;
  now = report();
  now["cases"]["e.new"] = now["cases"]["a.reproduced"];
  r = compare("added", report(), now);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("e.new: in the report"), std::string::npos) << r.out;
}

// The kept expected files (ci, nightly) parse and every entry has an outcome, a baseline and a reason.
TEST(CompareValidation, KeptExpectedFilesAreComplete) {
  for (const char* tier : {"ci", "nightly"}) {
    const std::string path = std::string(CRUSHBENCH_SOURCE_DIR) + "/data/published/expected_" + tier + ".toml";
    const CliResult r = run_command(
        "/usr/bin/python3 -c \"import tomllib,sys; e=tomllib.load(open('" + path +
        "','rb')); bad=[n for n,v in e.items() if v.get('outcome') not in ('reproduced','not reproduced','inconclusive',"
        "'observation') or not v.get('reason') or 'measured' not in v or 'allowed_move' not in v]; print(len(e)); "
        "sys.exit(1 if bad or len(e) < 20 else 0)\"");
    EXPECT_EQ(r.exit_code, 0) << tier << ": " << r.out << r.err;
  }
}

// check-validation (the ctest entry) refuses a tier without its expected file before running anything.
TEST(CheckValidation, TierWithoutExpectedFileFailsBeforeRunning) {
  const std::string d = dir_for("no_expected");
  const CliResult r = run_command(std::string(CRUSHBENCH_SOURCE_DIR) + "/scripts/check-validation " +
                                  CRUSHBENCH_BINARY_DIR + " " + d + "/out " + d + "/none.toml nightly");
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("no expected outcomes '" + d + "/none.toml' for tier 'nightly'"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(d + "/out"));
}

}  // namespace
}  // namespace crush::test
