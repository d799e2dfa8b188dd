// crushbench validate: bad invocations exit 2 with one line naming the flag, the key or the value, and
// write nothing (the runs themselves are the validation_ci ctest test).
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/app/cli_test_util.h"

namespace crush::test {
namespace {

std::string fresh_dir(const std::string& name) {
  const std::string d = std::string(CRUSHBENCH_BINARY_DIR) + "/io_test_tmp/validate_" + name;
  std::filesystem::remove_all(d);
  return d;
}

TEST(CmdValidate, UnknownOverrideKeyExitsTwoAndWritesNothing) {
  const std::string dir = fresh_dir("bad_key");
  const CliResult r = run_crushbench("validate --tier ci --out " + dir + " --set-single grain.vertice=14");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("grain.vertice"), std::string::npos) << r.err;
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir));
}

TEST(CmdValidate, BadOverrideValueNamesKeyAndValue) {
  const std::string dir = fresh_dir("bad_value");
  const CliResult r = run_crushbench("validate --tier ci --out " + dir + " --set-bed time.dt=-1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("time.dt"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("-1"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir));
}

TEST(CmdValidate, BadTierExitsTwo) {
  const std::string dir = fresh_dir("bad_tier");
  const CliResult r = run_crushbench("validate --tier weekly --out " + dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("weekly"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir));
}

TEST(CmdValidate, BrokenReductionSweepExitsTwoBeforeRunning) {
  const std::string dir = fresh_dir("bad_reductions");
  const std::string red = fresh_dir("bad_reductions_in");
  std::filesystem::create_directories(red);
  std::ofstream(red + "/reductions_a_b.json") << "{ not json";
  const CliResult r = run_crushbench("validate --tier ci --out " + dir + " --reductions " + red);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("reductions_a_b.json"), std::string::npos) << r.err;
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir));
}

}  // namespace
}  // namespace crush::test
