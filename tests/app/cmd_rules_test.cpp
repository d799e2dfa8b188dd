// crushbench rules (the registry, with each rule's parameters) and the runaway guard through the binary:
// breakage.max_fragments stops `run` with exit 1, summary.json "complete": false, status fragment_limit and
// a stop_detail naming the rule and the grain.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "app/cli_test_util.h"
#include "app/io/scene_file.h"
#include "solver/breakage/breakage_rule.h"
#include "validation/ensemble.h"

namespace {

namespace fs = std::filesystem;
using crush::test::read_file;
using crush::test::run_crushbench;

TEST(CmdRules, ListsEveryRegisteredRuleWithItsParameters) {
  const crush::test::CliResult r = run_crushbench("rules");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  for (const std::string& name : crush::breakage_rule_names()) {
    EXPECT_NE(r.out.find(name + ": " + crush::breakage_rule_description(name) + "\n"), std::string::npos) << name;
    for (const crush::RuleParameter& p : *crush::breakage_rule_parameters(name))
      EXPECT_NE(r.out.find(std::string("  ") + p.name + " = "), std::string::npos) << name << " " << p.name;
  }
  EXPECT_NE(r.out.find("  k = 3 (in [3, 12], unit -): fragments per breaking event"), std::string::npos) << r.out;
}

// One weak grain crushed fast: the first split makes 2 grains, the next one would exceed 2.
constexpr const char* kWeakGrain = R"(name = "runaway"
seed = 3
[grain]
vertices = 12
count = 1
[container]
cylinder = false
[deposition]
enabled = false
[loading]
mode = "displacement"
rate = 0.5
gap_m = 1e-4
[time]
max_steps = 300
[solver]
gs_max_iterations = 200
[breakage]
enabled = true
rule = "stress_plane"
sigma_C = 1e6
sigma_T = 5e5
sigma_S = 5e5
lever = "branch"
)";

TEST(CmdRules, RunawayStopsTheRunWithExitOneAndIncompleteSummary) {
  const fs::path d = fs::path(CRUSHBENCH_BINARY_DIR) / "io_test_tmp" / "rules_runaway";
  fs::remove_all(d);
  fs::create_directories(d);
  const std::string scene = (d / "weak.toml").string();
  std::ofstream(scene) << kWeakGrain;
  const std::string out = (d / "out").string();
  const crush::test::CliResult r =
      run_crushbench("run " + scene + " --out " + out + " --quiet --set breakage.max_fragments=2 --set output.checkpoint_every=1000");
  ASSERT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("breakage.max_fragments = 2 reached: rule \"stress_plane\" splitting grain "), std::string::npos)
      << r.err;
  EXPECT_EQ(crush::test::count_lines(r.err), 1) << r.err;
  const nlohmann::json s = nlohmann::json::parse(read_file(out + "/summary.json"));
  EXPECT_EQ(s["complete"], false);
  EXPECT_EQ(s["status"], "fragment_limit");
  EXPECT_NE(s["stop_detail"].get<std::string>().find("rule \"stress_plane\""), std::string::npos);
  // Its checkpoint (written at the stop) resumes into the same stop: exit 1, and it says why.
  const crush::test::CliResult again = run_crushbench("run --resume " + out + " --quiet");
  EXPECT_EQ(again.exit_code, 1) << again.err;
  EXPECT_NE(again.err.find("breakage.max_fragments reached before the checkpoint"), std::string::npos) << again.err;
  // The default limit is not reached by the same run.
  const crush::test::CliResult ok = run_crushbench("run " + scene + " --out " + out + "_default --quiet");
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  // A bad limit is bad input: one line naming the key and the value, exit 2.
  const crush::test::CliResult bad = run_crushbench("run " + scene + " --out " + out + "_bad --set breakage.max_fragments=0");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("breakage.max_fragments"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(out + "_bad"));
}

// Through the validation runner (ensemble, validate): a runaway realisation is not ok, and says why.
TEST(CmdRules, RunawayRealisationIsNotOk) {
  const fs::path d = fs::path(CRUSHBENCH_BINARY_DIR) / "io_test_tmp" / "rules_runaway_record";
  fs::create_directories(d);
  const std::string scene_path = (d / "weak.toml").string();
  std::ofstream(scene_path) << kWeakGrain;
  const crush::Scene capped = crush::io::resolve_scene(scene_path, {"breakage.max_fragments=2"}, nullptr);
  const crush::validation::RunRecord r = crush::validation::run_realisation(capped);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.status, "fragment_limit");
  EXPECT_NE(r.error.find("rule \"stress_plane\""), std::string::npos) << r.error;
  const crush::Scene free = crush::io::resolve_scene(scene_path, {}, nullptr);
  const crush::validation::RunRecord f = crush::validation::run_realisation(free);
  EXPECT_TRUE(f.ok) << f.status << " " << f.error;
  EXPECT_GT(f.breaks, 1);
}

}  // namespace
