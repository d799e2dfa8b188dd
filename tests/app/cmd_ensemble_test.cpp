// crushbench ensemble through the real binary: the file's layout and seeds, a serial run against
// `mpirun -n 2` of the same ensemble (the realisation records must be equal, wall times aside), bad
// flags (exit 2, one line, nothing written); and the runner's split and launch detection.
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "app/cli_test_util.h"
#include "app/io/ensemble_runner.h"

namespace {

namespace fs = std::filesystem;
using crush::test::read_file;
using crush::test::run_crushbench;
using nlohmann::json;

std::string temp_dir(const std::string& name) {
  const fs::path d = fs::path(CRUSHBENCH_BINARY_DIR) / "io_test_tmp" / ("ensemble_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

// A CI single grain, loaded at once from a small gap at 0.5 m/s for 600 steps of 5e-5 s: each
// realisation breaks once or more (first break at 5-10 kN) and has fragments and contacts in its
// snapshots, in ~0.1 s.
std::string scene_args() {
  return std::string(CRUSHBENCH_SOURCE_DIR) +
         "/data/scenes/single_grain_ci.toml --set deposition.enabled=false --set loading.h0_m=-1.0"
         " --set loading.rate=0.5 --set time.max_steps=600 --set 'output.snapshot_h_m=[0.045, 0.04]'"
         " --series-every 10";
}

json load(const std::string& dir) { return json::parse(read_file(dir + "/ensemble.json")); }

// The realisation records without their wall times (the only field that depends on the run).
json records_without_wall_time(const json& file) {
  json r = file.at("realisations");
  for (auto& rec : r) rec.erase("wall_time_s");
  return r;
}

TEST(CmdEnsemble, SerialFileLayoutAndSeeds) {
  const std::string dir = temp_dir("serial") + "/out";
  const auto r = run_crushbench("ensemble " + scene_args() + " --realizations 3 --seed 7 --quiet --out " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const std::string text = read_file(dir + "/ensemble.json");
  // "complete" is the last key, after the records.
  const std::string tail = "\"complete\": true\n}\n";
  ASSERT_GE(text.size(), tail.size());
  EXPECT_EQ(text.substr(text.size() - tail.size()), tail);
  const json j = json::parse(text);
  EXPECT_TRUE(j["complete"].get<bool>());
  EXPECT_EQ(j["ranks"], 1);
  EXPECT_EQ(j["realizations"], 3);
  EXPECT_EQ(j["base_seed"], 7);
  EXPECT_EQ(j["ok"], 3);
  EXPECT_EQ(j["failed"], 0);
  EXPECT_EQ(j["scene"]["time"]["max_steps"], 600);
  ASSERT_EQ(j["realisations"].size(), 3u);
  std::set<double> diameters;
  for (std::size_t k = 0; k < 3; ++k) {
    const json& rec = j["realisations"][k];
    EXPECT_EQ(rec["index"], k);
    EXPECT_EQ(rec["seed"], 7 + k);  // realisation k has seed S + k
    EXPECT_TRUE(rec["ok"].get<bool>()) << rec["status"];
    EXPECT_EQ(rec["steps"], 600);
    EXPECT_FALSE(rec["first_break"].is_null());
    EXPECT_GE(rec["breaks"].get<int>(), 1);
    EXPECT_EQ(rec["series"]["t_s"].size(), 60u);
    ASSERT_EQ(rec["snapshots"].size(), 3u);  // h0.0450m, h0.0400m, final
    EXPECT_EQ(rec["snapshots"][2]["tag"], "final");
    EXPECT_EQ(rec["snapshots"][2]["fragments"]["id"].size(), rec["final_grains"].get<std::size_t>());
    diameters.insert(rec["initial_diameter_m"].get<double>());
  }
  EXPECT_EQ(diameters.size(), 3u);  // different seeds, different grains
  // Only the file itself in DIR (the atomic write leaves no temporary behind).
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file() || e.is_directory();
  EXPECT_EQ(files, 1);
}

TEST(CmdEnsemble, DefaultSeedIsTheScenes) {
  const std::string dir = temp_dir("default_seed") + "/out";
  const auto r = run_crushbench("ensemble " + scene_args() + " --set seed=40 --set time.max_steps=20 --realizations 2 --out " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = load(dir);
  EXPECT_EQ(j["base_seed"], 40);
  EXPECT_EQ(j["realisations"][1]["seed"], 41);
}

TEST(CmdEnsemble, SerialRunsAreBitIdentical) {
  const std::string base = temp_dir("repeat");
  const std::string args = "ensemble " + scene_args() + " --realizations 2 --seed 3 --quiet --out ";
  ASSERT_EQ(run_crushbench(args + base + "/a").exit_code, 0);
  ASSERT_EQ(run_crushbench(args + base + "/b").exit_code, 0);
  EXPECT_EQ(records_without_wall_time(load(base + "/a")), records_without_wall_time(load(base + "/b")));
}

bool have_mpirun() { return std::system("command -v mpirun >/dev/null 2>&1") == 0; }

// `mpirun --oversubscribe -n P build/crushbench ARGS`. Open MPI refuses root without the two variables;
// LeakSanitizer would report Open MPI's own allocations at exit in a sanitizer build, so it is off for
// these child processes (address and UB checks stay on).
crush::test::CliResult run_mpi(int ranks, const std::string& args) {
  const std::string base = std::string(CRUSHBENCH_BINARY_DIR) + "/mpi_test_" + std::to_string(::getpid());
  const char* asan = std::getenv("ASAN_OPTIONS");
  const std::string asan_options = std::string(asan ? asan : "") + (asan && *asan ? ":" : "") + "detect_leaks=0";
  const std::string cmd = "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 ASAN_OPTIONS='" + asan_options +
                          "' mpirun --oversubscribe -n " + std::to_string(ranks) + " " + CRUSHBENCH_BINARY_DIR +
                          "/crushbench " + args + " >" + base + ".out 2>" + base + ".err </dev/null";
  const int status = std::system(cmd.c_str());
  crush::test::CliResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_file(base + ".out");
  r.err = read_file(base + ".err");
  std::remove((base + ".out").c_str());
  std::remove((base + ".err").c_str());
  return r;
}

TEST(CmdEnsemble, MpirunTwoRanksEqualsSerial) {
  if (!have_mpirun()) GTEST_SKIP() << "mpirun not found (Debian: openmpi-bin)";
  const std::string base = temp_dir("mpi");
  // 3 realisations on 2 ranks: rank 0 runs 0 and 2, rank 1 runs 1 (an uneven split).
  const std::string args = "ensemble " + scene_args() + " --realizations 3 --seed 11 --quiet --out ";
  const auto serial = run_crushbench(args + base + "/serial");
  ASSERT_EQ(serial.exit_code, 0) << serial.err;
  const auto mpi = run_mpi(2, args + base + "/mpi");
  ASSERT_EQ(mpi.exit_code, 0) << mpi.out << mpi.err;
  // Rank 0 alone reports (one summary line), and only rank 0 wrote.
  EXPECT_EQ(crush::test::count_lines(mpi.out), 1) << mpi.out;
  EXPECT_NE(mpi.out.find("2 ranks"), std::string::npos) << mpi.out;
  const json s = load(base + "/serial"), m = load(base + "/mpi");
  EXPECT_EQ(s["ranks"], 1);
  EXPECT_EQ(m["ranks"], 2);
  EXPECT_TRUE(m["complete"].get<bool>());
  EXPECT_EQ(m["realisations"].size(), 3u);
  EXPECT_EQ(records_without_wall_time(s), records_without_wall_time(m));
  // The header agrees too, apart from the rank count and the wall time.
  json hs = s, hm = m;
  for (json* h : {&hs, &hm}) {
    h->erase("realisations");
    h->erase("ranks");
    h->erase("wall_time_s");
  }
  EXPECT_EQ(hs, hm);
  int files = 0;
  for (const auto& e : fs::directory_iterator(base + "/mpi")) files += e.is_regular_file() || e.is_directory();
  EXPECT_EQ(files, 1);
}

TEST(CmdEnsemble, MpirunWithMoreRanksThanRealisations) {
  if (!have_mpirun()) GTEST_SKIP() << "mpirun not found (Debian: openmpi-bin)";
  const std::string base = temp_dir("mpi_idle");
  const std::string args = "ensemble " + scene_args() + " --set time.max_steps=50 --realizations 1 --quiet --out ";
  const auto serial = run_crushbench(args + base + "/serial");
  ASSERT_EQ(serial.exit_code, 0) << serial.err;
  const auto mpi = run_mpi(2, args + base + "/mpi");  // rank 1 has nothing to run
  ASSERT_EQ(mpi.exit_code, 0) << mpi.out << mpi.err;
  EXPECT_EQ(records_without_wall_time(load(base + "/serial")), records_without_wall_time(load(base + "/mpi")));
}

TEST(CmdEnsemble, MpirunBadFlagsExitTwo) {
  if (!have_mpirun()) GTEST_SKIP() << "mpirun not found (Debian: openmpi-bin)";
  const std::string base = temp_dir("mpi_bad");
  const auto r = run_mpi(2, "ensemble " + scene_args() + " --set grain.cuont=1 --realizations 2 --out " + base + "/out");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_FALSE(fs::exists(base + "/out"));
}

void expect_usage_error(const std::string& args, const std::string& needle, const std::string& dir) {
  const auto r = run_crushbench(args);
  EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
  EXPECT_EQ(crush::test::count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir)) << args;
}

TEST(CmdEnsemble, BadFlagsExitTwoWithOneLine) {
  const std::string base = temp_dir("bad");
  const std::string out = base + "/out";
  const std::string scene = std::string(CRUSHBENCH_SOURCE_DIR) + "/data/scenes/verify/rest.toml";
  expect_usage_error("ensemble " + scene + " --out " + out, "--realizations", out);
  expect_usage_error("ensemble " + scene + " --realizations 0 --out " + out, "--realizations", out);
  expect_usage_error("ensemble " + scene + " --realizations many --out " + out, "--realizations", out);
  expect_usage_error("ensemble " + scene + " --realizations 2", "--out", out);
  expect_usage_error("ensemble --realizations 2 --out " + out, "scene", out);
  expect_usage_error("ensemble " + base + "/missing.toml --realizations 2 --out " + out, "missing.toml", out);
  expect_usage_error("ensemble " + scene + " --realizations 2 --set time.dt=-1 --out " + out, "time.dt", out);
  expect_usage_error("ensemble " + scene + " --realizations 2 --seed -3 --out " + out, "--seed", out);
  expect_usage_error("ensemble " + scene + " --realizations 2 --series-every 0 --out " + out, "--series-every", out);
  expect_usage_error("ensemble " + scene + " --realizations 2 --frobnicate --out " + out, "frobnicate", out);
  // --out names an existing file: it cannot become a folder.
  const std::string file = base + "/a_file";
  std::ofstream(file) << "x";
  const auto r = run_crushbench("ensemble " + scene + " --realizations 1 --out " + file + "/sub");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(crush::test::count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("cannot create"), std::string::npos) << r.err;
}

// ---------------------------------------------------------------- the runner (app/io/ensemble_runner.h)
TEST(EnsembleRunner, RoundRobinSplitCoversEachRealisationOnce) {
  for (int ranks : {1, 2, 3, 7})
    for (std::size_t count : {0u, 1u, 2u, 5u, 14u}) {
      std::vector<int> owner(count, -1);
      for (int r = 0; r < ranks; ++r)
        for (std::size_t i : crush::io::owned_realisations(count, r, ranks)) {
          ASSERT_LT(i, count);
          EXPECT_EQ(owner[i], -1) << "realisation " << i << " owned twice";
          owner[i] = r;
          EXPECT_EQ(static_cast<int>(i % static_cast<std::size_t>(ranks)), r);
        }
      for (std::size_t i = 0; i < count; ++i) EXPECT_NE(owner[i], -1) << i;
    }
  EXPECT_EQ(crush::io::owned_realisations(4, 0, 2), (std::vector<std::size_t>{0, 2}));
  EXPECT_TRUE(crush::io::owned_realisations(4, 2, 2).empty());  // no such rank
  EXPECT_TRUE(crush::io::owned_realisations(4, 0, 0).empty());
}

TEST(EnsembleRunner, LaunchDetectionReadsTheLauncherVariables) {
  // The test program itself runs without mpirun.
  const char* size = std::getenv("OMPI_COMM_WORLD_SIZE");
  const char* pmix = std::getenv("PMIX_RANK");
  if (size || pmix) GTEST_SKIP() << "the test program was started by an MPI launcher";
  EXPECT_FALSE(crush::io::launched_by_mpi());
  ::setenv("OMPI_COMM_WORLD_SIZE", "2", 1);
  EXPECT_TRUE(crush::io::launched_by_mpi());
  ::unsetenv("OMPI_COMM_WORLD_SIZE");
  ::setenv("PMIX_RANK", "0", 1);
  EXPECT_TRUE(crush::io::launched_by_mpi());
  ::unsetenv("PMIX_RANK");
  EXPECT_FALSE(crush::io::launched_by_mpi());
}

}  // namespace
