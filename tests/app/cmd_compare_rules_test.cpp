// crushbench compare-rules: bad input (one line, exit 2, nothing written) and a real smoke comparison of the
// paper rule with itself (~20 s here), whose differences must all be 0.
#include <gtest/gtest.h>

#include <filesystem>

#include <nlohmann/json.hpp>

#include "app/cli_test_util.h"

namespace {

namespace fs = std::filesystem;
using crush::test::read_file;
using crush::test::run_crushbench;

std::string out_dir(const std::string& name) {
  return std::string(CRUSHBENCH_BINARY_DIR) + "/compare_rules_test_" + name;
}

TEST(CmdCompareRules, BadInputIsOneLineExitTwoAndWritesNothing) {
  const std::string dir = out_dir("bad");
  fs::remove_all(dir);
  const struct {
    std::string args, mention;
  } cases[] = {
      {"--rules paper,no_such_rule --tier smoke --out " + dir, "no_such_rule"},
      {"--rules paper --tier smoke --out " + dir, "'paper'"},
      {"--rules paper,stress_plane --tier hourly --out " + dir, "hourly"},
      {"--rules paper,stress_plane --tier full --out " + dir, "full"},
  };
  for (const auto& c : cases) {
    const crush::test::CliResult r = run_crushbench("compare-rules " + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.err;
    EXPECT_EQ(crush::test::count_lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(c.mention), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_FALSE(fs::exists(dir)) << c.args;
  }
}

TEST(CmdCompareRules, PaperAgainstItselfAtTheSmokeTierHasZeroDifferences) {
  const std::string dir = out_dir("paper_paper");
  fs::remove_all(dir);
  const crush::test::CliResult r = run_crushbench("compare-rules --rules paper,paper --tier smoke --out " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"comparison.json", "comparison.md", "paper/report.json", "paper_2/report.json"})
    EXPECT_TRUE(fs::exists(dir + "/" + f)) << f;
  const nlohmann::json j = nlohmann::json::parse(read_file(dir + "/comparison.json"));
  EXPECT_EQ(j["rules"], nlohmann::json({"paper", "paper_2"}));
  ASSERT_TRUE(j["statistics"].contains("strength_scaling.force_exponent"));
  EXPECT_FALSE(j["statistics"].contains("packed_bed_psd.alpha"));  // the bed is not run at this tier
  int bootstrapped = 0;
  for (const auto& [stat, per] : j["differences"].items()) {
    const nlohmann::json& d = per["paper_2"];
    if (d["value"].is_null()) continue;
    EXPECT_EQ(d["value"].get<double>(), 0.0) << stat;
    if (d["ci95"][0].is_null()) continue;
    EXPECT_EQ(d["ci95"][0].get<double>(), 0.0) << stat;
    EXPECT_EQ(d["ci95"][1].get<double>(), 0.0) << stat;
    ++bootstrapped;
  }
  EXPECT_GE(bootstrapped, 4);  // at least the strength scaling's four
  for (const auto& [stat, per] : j["statistics"].items())
    EXPECT_EQ(per["paper"]["measured"], per["paper_2"]["measured"]) << stat;
  for (const char* rule : {"paper", "paper_2"}) {
    EXPECT_GT(j["cost"][rule]["wall_s"].get<double>(), 0.0);
    EXPECT_GT(j["cost"][rule]["fragments"].get<int>(), 13);  // 13 realisations, each ends with >= 1 grain, some broke
  }
  EXPECT_NE(read_file(dir + "/comparison.md").find("## strength_scaling.force_exponent"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
