// crushbench fclib-profile and fclib-solve through the binary: a small profile over synthetic problems
// (two Siconos .dat files written here, one unreadable and one 2-D file that are skipped), its JSON, MD and
// PNG; fclib-solve on a .dat file; bad flags give exit 2, one line on stderr, nothing on stdout and no
// output folder.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "app/cli_test_util.h"

namespace crush {
namespace {

namespace fs = std::filesystem;

std::string scratch(const std::string& tag) {
  return std::string(CRUSHBENCH_BINARY_DIR) + "/fclib_profile_test_" + std::to_string(::getpid()) + "_" + tag;
}

// A dense Siconos text problem of m contacts: W = 2 I + 0.1 (all-ones coupling between contacts 0 and 1).
std::string dense_problem(int m, double q_normal) {
  const int n = 3 * m;
  std::ostringstream s;
  s << "3\n" << m << "\n0\n" << n << "\n" << n << "\n" << n << "\t" << n << "\n";
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      double v = i == j ? 2.0 : 0.0;
      if (i != j && i / 3 <= 1 && j / 3 <= 1 && i % 3 == 0 && j % 3 == 0) v = 0.1;
      s << v << " ";
    }
  }
  s << "\n";
  for (int c = 0; c < m; ++c) s << q_normal << " 0.2 -0.1 ";
  s << "\n";
  for (int c = 0; c < m; ++c) s << "0.5 ";
  s << "\n";
  return s.str();
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

class FclibProfileRun : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(scratch("in"));
    out_ = new std::string(scratch("out"));
    fs::create_directories(*dir_);
    write_text(*dir_ + "/a_two.dat", dense_problem(2, -1.0));
    write_text(*dir_ + "/b_three.dat", dense_problem(3, -0.5));
    write_text(*dir_ + "/c_garbage.dat", "this is not a problem\n");
    write_text(*dir_ + "/d_planar.dat", "2\n1\n0\n2\n2\n2 2\n1 0 0 1\n-1 0\n0.3\n");
    write_text(*dir_ + "/ignored.txt", "not a problem file name\n");
    result_ = new test::CliResult(test::run_crushbench(
        "fclib-profile " + *dir_ + " --out " + *out_ +
        " --tolerances 1e-6,1e-9 --timeout-s 5 --memory-mb 2048 --methods crush_gauss_seidel,siconos_nsgs,siconos_prox"
        " --min-time-s 0"));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    fs::remove_all(*out_);
    delete dir_;
    delete out_;
    delete result_;
  }
  static std::string* dir_;
  static std::string* out_;
  static test::CliResult* result_;
};
std::string* FclibProfileRun::dir_ = nullptr;
std::string* FclibProfileRun::out_ = nullptr;
test::CliResult* FclibProfileRun::result_ = nullptr;

TEST_F(FclibProfileRun, WritesCompleteJsonMarkdownAndPlots) {
  ASSERT_EQ(result_->exit_code, 0) << result_->out << result_->err;
  const auto j = nlohmann::json::parse(test::read_file(*out_ + "/profile.json"));
  EXPECT_TRUE(j["complete"].get<bool>());
  EXPECT_EQ(j["solvers"], nlohmann::json({"crush_gauss_seidel", "siconos_nsgs", "siconos_prox"}));
  ASSERT_EQ(j["tolerances"].size(), 2u);
  ASSERT_EQ(j["problems"].size(), 4u);   // the .txt is not listed
  EXPECT_TRUE(fs::exists(*out_ + "/profile.md"));
  EXPECT_TRUE(fs::exists(*out_ + "/profile_1e-06.png"));
  EXPECT_TRUE(fs::exists(*out_ + "/profile_1e-09.png"));
  // No temporary files left behind.
  for (const auto& e : fs::directory_iterator(*out_)) EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos);
}

TEST_F(FclibProfileRun, EveryRecordJudgedByTheErrorAgainstTheTolerance) {
  ASSERT_EQ(result_->exit_code, 0) << result_->err;
  const auto j = nlohmann::json::parse(test::read_file(*out_ + "/profile.json"));
  int profiled = 0;
  for (const auto& p : j["problems"]) {
    if (p.contains("skipped")) continue;
    ++profiled;
    EXPECT_EQ(p["format"], "siconos_dat");
    EXPECT_GT(p["contacts"].get<int>(), 0);
    for (const auto& solver : j["solvers"]) {
      const auto& per = p["results"][solver.get<std::string>()];
      for (const auto& [key, rec] : per.items()) {
        const double tol = std::stod(key);
        for (const char* k : {"status", "error", "iterations", "seconds", "repetitions", "solver_status", "reason"}) {
          EXPECT_TRUE(rec.contains(k)) << k;
        }
        ASSERT_TRUE(rec["error"].is_number()) << rec.dump();
        const bool solved = rec["status"] == "solved";
        EXPECT_EQ(solved, rec["error"].get<double>() <= tol) << rec.dump();
        // These two small well-conditioned problems are solved by every solver at both tolerances.
        EXPECT_TRUE(solved) << p["name"] << " " << solver << " " << key << " " << rec.dump();
        if (solved) {
          EXPECT_GE(rec["seconds"].get<double>(), 0.0);
          EXPECT_EQ(rec["reason"], "");
        }
      }
    }
  }
  EXPECT_EQ(profiled, 2);
  ASSERT_EQ(j["profiles"].size(), 2u);
  for (const auto& prof : j["profiles"]) {
    EXPECT_EQ(prof["problems"], 2);
    EXPECT_EQ(prof["unsolved_by_all"], 0);
    double best_rho1 = 0.0;
    for (const auto& s : prof["solvers"]) {
      EXPECT_EQ(s["solved"], 2);
      for (const auto& r : s["ratios"]) EXPECT_GE(r.get<double>(), 1.0);
      best_rho1 = std::max(best_rho1, s["rho_1"].get<double>());
    }
    EXPECT_GT(best_rho1, 0.0);   // some solver is the fastest on some problem
  }
}

TEST_F(FclibProfileRun, UnreadableAndPlanarFilesAreSkippedWithTheirStatus) {
  ASSERT_EQ(result_->exit_code, 0) << result_->err;
  const auto j = nlohmann::json::parse(test::read_file(*out_ + "/profile.json"));
  std::map<std::string, std::string> skipped;
  for (const auto& p : j["problems"]) {
    if (p.contains("skipped")) skipped[p["name"]] = p["status"];
  }
  EXPECT_EQ(skipped.size(), 2u);
  EXPECT_EQ(skipped["c_garbage.dat"], "unreadable");
  EXPECT_EQ(skipped["d_planar.dat"], "unsupported_dimension");
  EXPECT_NE(result_->err.find("c_garbage.dat"), std::string::npos) << result_->err;
  const std::string md = test::read_file(*out_ + "/profile.md");
  EXPECT_NE(md.find("Skipped files"), std::string::npos);
  EXPECT_NE(md.find("unsupported_dimension"), std::string::npos);
}

TEST(FclibSolveCommand, ReadsSiconosTextFormat) {
  const std::string path = scratch("solve.hdf5.dat");   // text despite the name, as some Siconos files
  write_text(path, dense_problem(3, -1.0));
  const auto r = test::run_crushbench("fclib-solve " + path + " --json --tol 1e-9 --siconos prox --timeout-s 10");
  std::remove(path.c_str());
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["format"], "siconos_dat");
  EXPECT_EQ(j["contacts"], 3);
  EXPECT_EQ(j["solvers"]["crush_gauss_seidel"]["status"], "solved");
  EXPECT_EQ(j["solvers"]["siconos_prox"]["status"], "solved");
  EXPECT_LE(j["solvers"]["siconos_prox"]["error"].get<double>(), 1e-9);
}

using test::BadFlag;

class FclibProfileBadFlags : public ::testing::TestWithParam<BadFlag> {};

TEST_P(FclibProfileBadFlags, OneLineErrorExitTwoNothingWritten) {
  const std::string out = scratch("badflags_out");
  fs::remove_all(out);
  std::string args = GetParam().args;
  const std::string marker = "OUT";
  const std::size_t pos = args.find(marker);
  if (pos != std::string::npos) args.replace(pos, marker.size(), out);
  const BadFlag f{args.c_str(), GetParam().must_mention};
  test::expect_one_line_usage_error(f);
  EXPECT_FALSE(fs::exists(out)) << "the output folder must not be created on bad input";
}

INSTANTIATE_TEST_SUITE_P(
    Cases, FclibProfileBadFlags,
    ::testing::Values(
        BadFlag{"fclib-profile " CRUSHBENCH_SOURCE_DIR "/data/fclib --out OUT --tolerances abc", "abc"},
        BadFlag{"fclib-profile " CRUSHBENCH_SOURCE_DIR "/data/fclib --out OUT --tolerances 1e-4,0", "'0'"},
        BadFlag{"fclib-profile " CRUSHBENCH_SOURCE_DIR "/data/fclib --out OUT --tolerances -1e-6", "-1e-6"},
        BadFlag{"fclib-profile " CRUSHBENCH_SOURCE_DIR "/data/fclib --out OUT --tolerances nan", "nan"},
        BadFlag{"fclib-profile " CRUSHBENCH_SOURCE_DIR "/data/fclib --out OUT --tolerances 1e-4,,1e-6", "--tolerances"},
        BadFlag{"fclib-profile " CRUSHBENCH_SOURCE_DIR "/data/fclib --out OUT --tolerances 2", "'2'"},
        BadFlag{"fclib-profile " CRUSHBENCH_SOURCE_DIR "/data/fclib --out OUT --timeout-s 0", "--timeout-s"},
        BadFlag{"fclib-profile " CRUSHBENCH_SOURCE_DIR "/data/fclib --out OUT --timeout-s -3", "--timeout-s"},
        BadFlag{"fclib-profile " CRUSHBENCH_SOURCE_DIR "/data/fclib --out OUT --timeout-s abc", "abc"},
        BadFlag{"fclib-profile " CRUSHBENCH_SOURCE_DIR "/data/fclib --out OUT --memory-mb 10", "--memory-mb"},
        BadFlag{"fclib-profile " CRUSHBENCH_SOURCE_DIR "/data/fclib --out OUT --max-iter 0", "--max-iter"},
        BadFlag{"fclib-profile " CRUSHBENCH_SOURCE_DIR "/data/fclib --out OUT --methods crush_gauss_seidel,bogus", "bogus"},
        BadFlag{"fclib-profile " CRUSHBENCH_SOURCE_DIR "/data/fclib --out OUT --bogus", "--bogus"},
        BadFlag{"fclib-profile " CRUSHBENCH_SOURCE_DIR "/data/fclib", "--out"},
        BadFlag{"fclib-profile --out OUT", "no input"},
        BadFlag{"fclib-profile /nonexistent/folder --out OUT", "/nonexistent/folder"},
        BadFlag{"fclib-profile " CRUSHBENCH_SOURCE_DIR "/scripts --out OUT", "no problem files"},
        BadFlag{"fclib-profile " CRUSHBENCH_SOURCE_DIR "/data/fclib --out /nonexistent/dir/out", "/nonexistent/dir"},
        BadFlag{"fclib-solve /nonexistent/p.dat", "/nonexistent/p.dat"},
        BadFlag{"fclib-solve " CRUSHBENCH_SOURCE_DIR "/README.md", "unreadable"},
        BadFlag{"fclib-solve " CRUSHBENCH_SOURCE_DIR "/data/fclib/stack10_step60.hdf5 --method bogus", "bogus"},
        BadFlag{"fclib-solve " CRUSHBENCH_SOURCE_DIR "/data/fclib/stack10_step60.hdf5 --siconos bogus", "bogus"}));

}  // namespace
}  // namespace crush
