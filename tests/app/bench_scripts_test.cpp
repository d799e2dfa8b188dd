// scripts/bench-compare and scripts/bench-history on the kept bench_contact result of this machine's folder
// (benchmarks/results/vm/, the newest one with ratio counters): a run on a machine 1.3 times slower with the same
// code is no regression on the ratios (the rule on absolute times would call it one); a benchmark 1.3 times
// slower than its in-run baseline is, and only it; a rise below the threshold is not; --keep refuses a debug
// build; bench-history orders kept results by commit time, labels results without a commit by date, and draws.
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "app/cli_test_util.h"

namespace crush {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kScripts = std::string(CRUSHBENCH_SOURCE_DIR) + "/scripts/";
const std::string kTracked = "BM_CommonPlaneWarm/verts:30/regime:1/manifold:1";

// Google Benchmark writes NaN (e.g. the cv of a counter that is always 0), which JSON has not: read as null.
json parse_benchmark_json(const std::string& text) {
  return json::parse(std::regex_replace(text, std::regex(R"(:\s*-?(NaN|Infinity)\b)"), ": null"));
}

// The newest kept bench_contact JSON of benchmarks/results/vm/ whose benchmarks carry the ratio counter.
std::string kept_with_ratios() {
  const fs::path dir = fs::path(CRUSHBENCH_SOURCE_DIR) / "benchmarks" / "results" / "vm";
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (std::regex_match(name, std::regex(R"(bench_contact_\d{8}T\d{6}Z\.json)"))) files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  for (auto it = files.rbegin(); it != files.rend(); ++it) {
    const json j = parse_benchmark_json(test::read_file(*it));
    for (const auto& b : j["benchmarks"])
      if (b.contains("ratio")) return *it;
  }
  return "";
}

class BenchScripts : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = kept_with_ratios();
    ASSERT_FALSE(path_.empty()) << "no kept bench_contact JSON with ratio counters in benchmarks/results/vm/";
    kept_ = parse_benchmark_json(test::read_file(path_));
    dir_ = fs::path(CRUSHBENCH_BINARY_DIR) / ("bench_scripts_test_" + std::to_string(::getpid()) + "_" +
                                              ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& name, const json& j) const {
    const std::string p = (dir_ / name).string();
    std::ofstream(p) << j.dump(1);
    return p;
  }
  test::CliResult compare(const std::string& old_file, const std::string& new_file, const std::string& extra = "") {
    return test::run_command(kScripts + "bench-compare --baseline " + old_file + " --new " + new_file + " " + extra);
  }

  std::string path_;
  json kept_;
  fs::path dir_;
};

// Every time of every entry (repetitions and aggregates) times `factor`, as a machine that much slower measures
// them; the baseline's time per item too. The ratios of time to in-run baseline stay as they were.
json slower_machine(json j, double factor) {
  for (auto& b : j["benchmarks"]) {
    if (b.value("aggregate_name", "") == "cv") continue;   // a ratio itself
    for (const char* k : {"real_time", "cpu_time", "baseline_ns", "s_per_grain"})
      if (b.contains(k)) b[k] = b[k].get<double>() * factor;
    if (b.contains("items_per_second")) b["items_per_second"] = b["items_per_second"].get<double>() / factor;
  }
  return j;
}

// One benchmark slower by `factor` relative to its baseline: its time and its ratio grow, its baseline does not.
json slower_code(json j, const std::string& name, double factor) {
  for (auto& b : j["benchmarks"]) {
    if (b["run_name"] != name || b.value("aggregate_name", "") == "cv") continue;
    for (const char* k : {"real_time", "cpu_time", "ratio"})
      if (b.contains(k)) b[k] = b[k].get<double>() * factor;
  }
  return j;
}

// The verdict column of one benchmark's line, or "" when it has no line.
std::string verdict(const std::string& out, const std::string& name) {
  const std::size_t at = out.find("  " + name + " ");
  if (at == std::string::npos) return "";
  const std::string line = out.substr(at, out.find('\n', at) - at);
  for (const char* v : {"REGRESSION", "faster", "ok"})
    if (line.find(std::string(" ") + v + " ") != std::string::npos) return v;
  return "info";
}

TEST_F(BenchScripts, KeptResultHasRatiosRepetitionsAndItsCommit) {
  EXPECT_EQ(kept_["context"]["crushbench_build"], "release");
  ASSERT_TRUE(kept_.contains("crushbench_kept"));
  EXPECT_EQ(kept_["crushbench_kept"]["commit"].get<std::string>().size(), 40u);
  EXPECT_FALSE(kept_["crushbench_kept"]["dirty"].get<bool>());
  int repetitions = 0;
  for (const auto& b : kept_["benchmarks"])
    if (b["run_type"] == "iteration" && b["name"] == kTracked) {
      ++repetitions;
      EXPECT_GT(b["ratio"].get<double>(), 0.0);
    }
  EXPECT_GE(repetitions, 5);   // with 5 on each side the U test can reach p = 0.008 < 0.05
}

TEST_F(BenchScripts, SlowerMachineSameCodeIsNoRegression) {
  const std::string old_file = write("old.json", kept_);
  const std::string new_file = write("slow.json", slower_machine(kept_, 1.3));
  const auto r = compare(old_file, new_file);
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("no regression"), std::string::npos) << r.out;
  EXPECT_EQ(verdict(r.out, kTracked), "ok") << r.out;
  EXPECT_NE(r.out.find("+30.0%"), std::string::npos) << r.out;   // the absolute change, shown as information
  // Judged on absolute times, the same two files would be a regression of every benchmark.
  const auto a = compare(old_file, new_file, "--judge absolute");
  EXPECT_EQ(a.exit_code, 1) << a.out << a.err;
  EXPECT_EQ(verdict(a.out, kTracked), "REGRESSION") << a.out;
}

TEST_F(BenchScripts, SlowerBenchmarkRelativeToItsBaselineIsARegression) {
  const std::string old_file = write("old.json", kept_);
  const std::string new_file = write("slow_code.json", slower_code(slower_machine(kept_, 1.3), kTracked, 1.3));
  const auto r = compare(old_file, new_file);
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_EQ(verdict(r.out, kTracked), "REGRESSION") << r.out;
  EXPECT_NE(r.out.find("REGRESSION: 1 of"), std::string::npos) << r.out;   // that one only
  EXPECT_EQ(verdict(r.out, "BM_CommonPlaneCold/verts:30/regime:1/manifold:1"), "ok") << r.out;
}

TEST_F(BenchScripts, RiseBelowTheThresholdIsNoRegression) {
  const std::string old_file = write("old.json", kept_);
  const std::string new_file = write("bit_slower.json", slower_code(kept_, kTracked, 1.05));
  const auto r = compare(old_file, new_file);
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(verdict(r.out, kTracked), "ok") << r.out;
  const auto strict = compare(old_file, new_file, "--threshold 3");
  EXPECT_EQ(strict.exit_code, 1) << strict.out;
}

TEST_F(BenchScripts, BadInputIsOneClearErrorAndExitTwo) {
  json debug = kept_;
  debug["context"]["crushbench_build"] = "debug";
  const std::string debug_file = write("debug.json", debug);
  const std::string machine = "bench_scripts_test_no_such_machine";
  const auto k = test::run_command(kScripts + "bench-compare --machine " + machine + " --new " + debug_file + " --keep");
  EXPECT_EQ(k.exit_code, 2) << k.out << k.err;
  EXPECT_NE(k.err.find("debug"), std::string::npos) << k.err;
  EXPECT_FALSE(fs::exists(fs::path(CRUSHBENCH_SOURCE_DIR) / "benchmarks" / "results" / machine));
  const auto missing = compare(path_, (dir_ / "none.json").string());
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("none.json"), std::string::npos) << missing.err;
  const auto threshold = compare(path_, path_, "--threshold -1");
  EXPECT_EQ(threshold.exit_code, 2);
  EXPECT_NE(threshold.err.find("--threshold"), std::string::npos) << threshold.err;
  const auto no_folder = test::run_command(kScripts + "bench-history --folder " + (dir_ / "nothing").string());
  EXPECT_EQ(no_folder.exit_code, 2);
  EXPECT_NE(no_folder.err.find("nothing"), std::string::npos) << no_folder.err;
}

// Three results: one kept before commits were recorded (no crushbench_kept, dated by its run), two with commits
// whose times put the later-named file first. The columns follow time, the old one labelled by its date.
TEST_F(BenchScripts, HistoryOrdersByCommitAndDrawsThePng) {
  json undated = kept_;
  undated.erase("crushbench_kept");
  undated["context"]["date"] = "2026-01-02T03:04:05+00:00";
  json first = kept_, second = slower_code(kept_, kTracked, 1.2);
  first["crushbench_kept"] = {{"commit", std::string(40, 'a')}, {"commit_time", "2026-02-01T00:00:00+00:00"},
                              {"dirty", false}};
  second["crushbench_kept"] = {{"commit", std::string(40, 'b')}, {"commit_time", "2026-01-15T00:00:00+00:00"},
                               {"dirty", true}};
  write("bench_contact_20260101T000000Z.json", undated);
  write("bench_contact_20260301T000000Z.json", second);   // named later, committed earlier
  write("bench_contact_20260201T000000Z.json", first);
  const std::string png = (dir_ / "history.png").string();
  const auto r = test::run_command(kScripts + "bench-history --folder " + dir_.string() + " --out " + png);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const std::size_t header = r.out.find("benchmark");
  ASSERT_NE(header, std::string::npos) << r.out;
  const std::string head = r.out.substr(header, r.out.find('\n', header) - header);
  const std::size_t d = head.find("2026-01-02"), b = head.find("bbbbbbb*"), a = head.find("aaaaaaa");
  ASSERT_NE(d, std::string::npos) << head;
  ASSERT_NE(b, std::string::npos) << head;
  ASSERT_NE(a, std::string::npos) << head;
  EXPECT_LT(d, b);
  EXPECT_LT(b, a);
  EXPECT_NE(r.out.find(kTracked), std::string::npos);
  ASSERT_TRUE(fs::exists(png));
  const std::string bytes = test::read_file(png);
  ASSERT_GT(bytes.size(), 1000u);
  EXPECT_EQ(bytes.substr(1, 3), "PNG");
}

}  // namespace
}  // namespace crush
