// crushbench compare-rules: bad input (one line, exit 2, nothing written), a real smoke comparison of the
// paper rule with itself (~20 s here), whose differences must all be 0 and whose figures are drawn, and
// --replot on a small comparison.json: the figures drawn again, a failing plot script that leaves the report
// complete with one line on stderr.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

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
      {"--tier smoke --out " + dir, "--rules is required"},
      {"--replot --out " + dir, "cannot read"},
      {"--replot --rules paper,stress_plane --out " + dir, "no --rules"},
      {"--rules paper,multi_fragment --tier smoke --set single_grain:breakage.params.pf_min=0.1 --out " + dir,
       "no rule of --rules declares the parameter 'pf_min'"},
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
  const std::string md = read_file(dir + "/comparison.md");
  EXPECT_NE(md.find("## strength_scaling.force_exponent"), std::string::npos);
  // The figures (scripts/plot_compare.py), linked from comparison.md; the published band is carried.
  EXPECT_TRUE(j["statistics"]["strength_scaling.force_exponent"]["paper"].contains("band"));
  const std::string python = CRUSHBENCH_PYTHON;
  if (!python.empty() && fs::exists(python)) {
    EXPECT_FALSE(j.contains("plot_error")) << j["plot_error"];
    for (const char* f : {"statistics.png", "fig3_overlay.png", "fig6_overlay.png"}) {
      EXPECT_TRUE(fs::exists(dir + "/" + f)) << f;
      EXPECT_NE(md.find(std::string("](") + f + ")"), std::string::npos) << f;
    }
    EXPECT_FALSE(fs::exists(dir + "/fig11_overlay.png"));  // no packed bed at the smoke tier, and the note says so
    EXPECT_NE(md.find("fig11_overlay.png not drawn: no rule's figures.json has Fig. 11"), std::string::npos);
  }
  fs::remove_all(dir);
}

// A comparison of two rules on one statistic, as compare-rules writes it (no rule folders kept).
void write_small_comparison(const std::string& dir) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  const nlohmann::json cmp = {
      {"rules", {"paper", "stress_plane"}},
      {"tier", "smoke"},
      {"method", "difference = rule - paper"},
      {"statistics",
       {{"strength_scaling.force_exponent",
         {{"paper",
           {{"measured", 1.0},
            {"ci95", {0.96, 1.05}},
            {"outcome", "reproduced"},
            {"published", 1.0},
            {"band", {0.9, 1.1}}}},
          {"stress_plane",
           {{"measured", 0.99},
            {"ci95", {0.95, 1.04}},
            {"outcome", "reproduced"},
            {"published", 1.0},
            {"band", {0.9, 1.1}}}}}}}},
      {"differences",
       {{"strength_scaling.force_exponent", {{"stress_plane", {{"value", -0.01}, {"ci95", {-0.02, 0.0}}}}}}}},
      {"cost",
       {{"paper",
         {{"wall_s", 1.0},
          {"realisations", 1},
          {"failed_realisations", 0},
          {"steps", 1},
          {"breaks", 1},
          {"fragments", 2}}},
        {"stress_plane",
         {{"wall_s", 1.0},
          {"realisations", 1},
          {"failed_realisations", 0},
          {"steps", 1},
          {"breaks", 1},
          {"fragments", 2}}}}},
      {"figures", nlohmann::json::array()}};
  std::ofstream(dir + "/comparison.json") << cmp.dump(2);
}

TEST(CmdCompareRules, ReplotDrawsTheStatisticsAgainAndRemovesStaleFigures) {
  const std::string python = CRUSHBENCH_PYTHON;
  if (python.empty() || !fs::exists(python)) GTEST_SKIP() << "no python";
  const std::string dir = out_dir("replot");
  write_small_comparison(dir);
  std::ofstream(dir + "/fig3_overlay.png") << "stale";  // of an earlier drawing: not drawn now, so removed
  const crush::test::CliResult r = run_crushbench("compare-rules --replot --out " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir + "/statistics.png"));
  EXPECT_EQ(read_file(dir + "/statistics.png").substr(1, 3), "PNG");
  EXPECT_FALSE(fs::exists(dir + "/fig3_overlay.png"));
  const std::string md = read_file(dir + "/comparison.md");
  EXPECT_NE(md.find("](statistics.png)"), std::string::npos) << md;
  EXPECT_NE(md.find("the paper's figures are not overlaid"), std::string::npos) << md;
  EXPECT_NE(md.find("## strength_scaling.force_exponent"), std::string::npos) << md;
  const nlohmann::json j = nlohmann::json::parse(read_file(dir + "/comparison.json"));
  EXPECT_EQ(j["figures"].size(), 1u);
  EXPECT_FALSE(j.contains("plot_error"));
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();  // no temporaries left
  fs::remove_all(dir);
}

TEST(CmdCompareRules, AFailingPlotLeavesTheReportCompleteWithOneLineOnStderr) {
  const std::string dir = out_dir("replot_fails");
  write_small_comparison(dir);
  const crush::test::CliResult r = run_crushbench("compare-rules --replot --python /bin/false --out " + dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(crush::test::count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("the figures were not drawn"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir + "/statistics.png"));
  const std::string md = read_file(dir + "/comparison.md");
  EXPECT_NE(md.find("## strength_scaling.force_exponent"), std::string::npos) << md;
  EXPECT_NE(md.find("Figures: not drawn"), std::string::npos) << md;
  EXPECT_EQ(md.find("](statistics.png)"), std::string::npos) << md;
  const nlohmann::json j = nlohmann::json::parse(read_file(dir + "/comparison.json"));
  EXPECT_TRUE(j.contains("plot_error"));
  EXPECT_TRUE(j["figures"].empty());
  fs::remove_all(dir);
}

}  // namespace
