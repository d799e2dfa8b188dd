// crushbench validate: bad invocations exit 2 with one line naming the flag, the key or the value, and
// write nothing (the runs themselves are the validation_ci ctest test); finished realisations are kept
// in DIR/records and --resume reads back exactly those of the same scene (on the cheap strength case).
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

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

// --set SCENE:key=value names one of the scenes the selected cases run; anything else is refused by name.
TEST(CmdValidate, SceneOverridesNameTheirScene) {
  const struct {
    std::string args;
    std::string must_mention;
  } cases[] = {
      {"--set single_grain:grain.vertice=14", "unknown key 'grain.vertice'"},
      {"--set packed_bed:time.dt=-1", "key 'time.dt' = -1"},
      {"--set time.dt=1e-4", "--set 'time.dt=1e-4': expected SCENE:key=value (scenes: single_grain, packed_bed)"},
      {"--set pile:time.dt=1e-4", "scene 'pile' is not run by the selected cases (scenes: single_grain, packed_bed)"},
      {"--case packed_bed --set single_grain:time.dt=1e-4", "scene 'single_grain' is not run by the selected cases"},
      {"--case packed_bed --set-single time.dt=1e-4", "--set-single 'time.dt=1e-4': scene 'single_grain' is not run"},
  };
  int k = 0;
  for (const auto& c : cases) {
    const std::string dir = fresh_dir("scene_set_" + std::to_string(k++));
    const CliResult r = run_crushbench("validate --tier ci --out " + dir + " " + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.must_mention), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir)) << c.args;
  }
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

std::string read_text(const std::string& path) {
  std::ifstream f(path);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

int kept_records(const std::string& dir) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir + "/records"))
    n += e.path().filename().string().rfind("realisation_", 0) == 0 && e.path().extension() == ".json";
  return n;
}

TEST(CmdValidate, KeepsEveryRealisationAndResumesToTheSameBits) {
  const std::string dir = fresh_dir("resume");
  const std::string cmd = "validate --tier ci --case strength_scaling --no-plots --reductions " + fresh_dir("none") +
                          " --out " + dir;
  std::filesystem::create_directories(fresh_dir("none"));
  const CliResult first = run_crushbench(cmd);
  ASSERT_EQ(first.exit_code == 0 || first.exit_code == 1, true) << first.err;
  EXPECT_EQ(kept_records(dir), 50);  // 5 sizes x 10 grains
  const auto a = nlohmann::json::parse(read_text(dir + "/report.json"));

  const CliResult again = run_crushbench(cmd + " --resume");
  ASSERT_EQ(again.exit_code, first.exit_code) << again.err;
  EXPECT_NE(again.err.find("read back 50 of 50 realisations"), std::string::npos) << again.err;
  const auto b = nlohmann::json::parse(read_text(dir + "/report.json"));
  EXPECT_EQ(a["cases"], b["cases"]);  // every statistic, bit for bit (notes included)

  // A damaged record and one of another scene are run again (and rewritten); the rest is read back.
  std::ofstream(dir + "/records/realisation_3.json") << "{ truncated";
  auto other = nlohmann::json::parse(read_text(dir + "/records/realisation_7.json"));
  other["scene"] = other["scene"].get<std::string>() + "\n# edited\n";
  std::ofstream(dir + "/records/realisation_7.json") << other.dump();
  const CliResult third = run_crushbench(cmd + " --resume");
  EXPECT_NE(third.err.find("read back 48 of 50 realisations"), std::string::npos) << third.err;
  EXPECT_EQ(nlohmann::json::parse(read_text(dir + "/report.json"))["cases"], a["cases"]);
  EXPECT_NO_THROW((void)nlohmann::json::parse(read_text(dir + "/records/realisation_3.json")));
}

TEST(CmdValidate, ResumeWithOtherOverridesRunsEverythingAgain) {
  const std::string dir = fresh_dir("resume_other");
  const std::string cmd = "validate --tier ci --case strength_scaling --no-plots --reductions " + fresh_dir("none2") +
                          " --out " + dir;
  std::filesystem::create_directories(fresh_dir("none2"));  // an empty folder: --reductions must exist
  const CliResult first = run_crushbench(cmd);
  ASSERT_TRUE(first.exit_code == 0 || first.exit_code == 1) << first.err;
  const CliResult other = run_crushbench(cmd + " --resume --set-single time.dt=1e-4");
  EXPECT_NE(other.err.find("read back 0 of 50 realisations"), std::string::npos) << other.err;
  // --set SCENE:key=value on a scene the case runs is the same override as its --set-single shorthand: the
  // same scenes, so every realisation is read back; the report lists it under its scene (and every other
  // base scene, empty).
  const CliResult named = run_crushbench(cmd + " --resume --set single_grain:time.dt=1e-4");
  ASSERT_TRUE(named.exit_code == 0 || named.exit_code == 1) << named.err;
  EXPECT_NE(named.err.find("read back 50 of 50 realisations"), std::string::npos) << named.err;
  const auto report = nlohmann::json::parse(read_text(dir + "/report.json"));
  EXPECT_EQ(report["overrides"], nlohmann::json::parse(R"({"packed_bed": [], "single_grain": ["time.dt=1e-4"]})"));
}

}  // namespace
}  // namespace crush::test
