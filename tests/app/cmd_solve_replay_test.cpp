// crushbench solve-replay through the binary: 20 grains poured into the CI bed's cylinder without a pour phase
// (loading from the first step, a first fracture near step 190) with prox Newton to 1e-8. A setting equal to
// the run's own gives the run's counts exactly (the same problems from the same warm starts); a Newton cap of
// 1 leaves solves unconverged; the CSV has one row per solve and setting; bad settings are refused with the
// key named, exit 2 and no output folder. A replay stopped by SIGTERM or killed keeps the counts of its last
// write ("complete": false).
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "app/cli_test_util.h"

namespace crush {
namespace {

namespace fs = std::filesystem;
using crush::test::read_file;
using crush::test::run_crushbench;

std::string out_dir(const std::string& tag) {
  const fs::path d = fs::path(CRUSHBENCH_BINARY_DIR) / "io_test_tmp" / ("solve_replay_" + std::to_string(::getpid()) + "_" + tag);
  fs::remove_all(d);
  return d.string();
}

const std::string kRun = "solve-replay " CRUSHBENCH_SOURCE_DIR
                         "/data/scenes/packed_bed_ci.toml --set grain.count=20 --set deposition.enabled=false"
                         " --set time.max_steps=200 --set 'solver.method=\"prox_newton\"' --set solver.gs_tolerance=1e-8"
                         " --set solver.newton_max_iterations=200";

TEST(CmdSolveReplay, PairsTheSettingsOnTheRunsOwnSolves) {
  const std::string out = out_dir("pairs");
  const auto r = run_crushbench(kRun + " --out " + out + " --setting same:solver.newton_max_iterations=200" +
                                " --setting cap1:solver.newton_max_iterations=1" +
                                " --setting 'gs:solver.method=\"gauss_seidel\",solver.gs_max_iterations=300'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(read_file(out + "/solve_replay.json"));
  EXPECT_TRUE(j["complete"].get<bool>());
  EXPECT_EQ(j["stop"], "max_steps");
  const auto& s = j["settings"];
  ASSERT_TRUE(s.contains("scene") && s.contains("same") && s.contains("cap1") && s.contains("gs"));
  const long solves = j["solves_per_setting"].get<long>();
  EXPECT_GT(solves, 100);
  ASSERT_FALSE(j["first_break_step"].is_null());   // both phases are covered
  EXPECT_GT(j["first_break_top_force_N"].get<double>(), 0.0);
  for (const char* phase : {"before_first_break", "after_first_break"}) {
    SCOPED_TRACE(phase);
    EXPECT_GT(s["scene"][phase]["solves"].get<long>(), 0);
    for (const char* key : {"solves", "unconverged", "newton_iterations", "sweeps", "max_error"})
      EXPECT_EQ(s["same"][phase][key], s["scene"][phase][key]) << key;
    EXPECT_EQ(s["gs"][phase]["newton_iterations"], 0);
  }
  EXPECT_GT(s["scene"]["before_first_break"]["newton_iterations"].get<long>(), 50);
  const long capped = s["cap1"]["before_first_break"]["unconverged"].get<long>() +
                      s["cap1"]["after_first_break"]["unconverged"].get<long>();
  EXPECT_GT(capped, 0);
  EXPECT_GT(s["cap1"]["after_first_break"]["unconverged_by_status"]["max_newton_iterations"].get<long>(), 0);
  EXPECT_EQ(s["same"]["assignments"], nlohmann::json::array({"solver.newton_max_iterations=200"}));
  // A header and a row per solve and setting.
  EXPECT_EQ(crush::test::count_lines(read_file(out + "/solves.csv")), 1 + 4 * solves);
  for (const auto& e : fs::directory_iterator(out)) EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos);
}

// A long replay (20 000 steps) writing after every step (--flush-s 0), stopped once it has written a few
// dozen solves: by SIGTERM between two steps (exit 143, "interrupted"), or by SIGKILL (the last write stays,
// "running"). Either way the JSON and the CSV agree on what was counted.
void stop_replay(int sig, const std::string& tag) {
  const std::string out = out_dir(tag);
  const auto p = crush::test::spawn_crushbench(
      {"solve-replay", CRUSHBENCH_SOURCE_DIR "/data/scenes/packed_bed_ci.toml", "--set", "grain.count=20", "--set",
       "deposition.enabled=false", "--set", "time.max_steps=20000", "--setting", "cap5:solver.newton_max_iterations=5",
       "--flush-s", "0", "--out", out},
      out + "_log");
  ASSERT_GT(p.pid, 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline && crush::test::count_lines(read_file(out + "/solves.csv")) < 40)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  kill(p.pid, sig);
  const int status = crush::test::wait_for(p.pid, 60.0);
  ASSERT_NE(status, -1) << "solve-replay did not stop";
  if (sig == SIGTERM) {
    ASSERT_TRUE(WIFEXITED(status)) << "killed by the signal instead of handling it";
    EXPECT_EQ(WEXITSTATUS(status), 143) << read_file(out + "_log.err");
    EXPECT_NE(read_file(out + "_log.err").find("interrupted by SIGTERM"), std::string::npos);
  } else {
    EXPECT_TRUE(WIFSIGNALED(status));
  }
  const auto j = nlohmann::json::parse(read_file(out + "/solve_replay.json"));
  EXPECT_FALSE(j["complete"].get<bool>());
  EXPECT_EQ(j["stop"], sig == SIGTERM ? "interrupted" : "running");
  const long solves = j["solves_per_setting"].get<long>();
  EXPECT_GT(solves, 0);
  EXPECT_LT(j["steps"].get<long>(), 20000);
  EXPECT_EQ(j["settings"]["cap5"]["before_first_break"]["solves"].get<long>() +
                j["settings"]["cap5"]["after_first_break"]["solves"].get<long>(),
            solves);
  // The CSV is written first: after a SIGKILL between the two it may hold one more step's rows.
  const int rows = crush::test::count_lines(read_file(out + "/solves.csv"));
  if (sig == SIGTERM) EXPECT_EQ(rows, 1 + 2 * solves);
  else EXPECT_GE(rows, 1 + 2 * solves);
}

TEST(CmdSolveReplay, SigtermWritesTheCountsSoFar) { stop_replay(SIGTERM, "sigterm"); }
TEST(CmdSolveReplay, AKilledReplayKeepsItsLastWrite) { stop_replay(SIGKILL, "sigkill"); }

TEST(CmdSolveReplay, BadSettingsAreRefusedWithTheKeyNamed) {
  struct Bad {
    std::string args, named;
  };
  for (const Bad& b : {Bad{"--setting x:solver.newton_max_iteratons=3", "solver.newton_max_iteratons"},
                       Bad{"--setting x:solver.friction=0.3", "solver.friction"},
                       Bad{"--setting x:solver.newton_max_iterations=-3", "-3"},
                       Bad{"--setting 'x:solver.method=\"newton\"'", "newton"},
                       Bad{"--setting scene:solver.newton_max_iterations=3", "scene"},
                       Bad{"--setting a:solver.gs_tolerance=1e-6 --setting a:solver.gs_tolerance=1e-5", "'a'"},
                       Bad{"--setting 'a b:solver.gs_tolerance=1e-6'", "a b"},
                       Bad{"", "--setting"},
                       Bad{"--setting a:solver.gs_tolerance=1e-6 --flush-s -1", "--flush-s -1"},
                       Bad{"--setting a:solver.gs_tolerance=1e-6 --flush-s nan", "--flush-s nan"}}) {
    SCOPED_TRACE(b.args);
    const std::string out = out_dir("bad");
    const auto r = run_crushbench(kRun + " --out " + out + " " + b.args);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find(b.named), std::string::npos) << r.err;
    EXPECT_EQ(crush::test::count_lines(r.err), 1) << r.err;
    EXPECT_EQ(r.out, "");
    EXPECT_FALSE(fs::exists(out));
  }
  const auto missing = run_crushbench("solve-replay /nonexistent/scene.toml --out " + out_dir("missing") +
                                      " --setting a:solver.gs_tolerance=1e-6");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("/nonexistent/scene.toml"), std::string::npos) << missing.err;
}

}  // namespace
}  // namespace crush
