// crushbench contact-stability through the binary: JSON shape, the stated tolerance, the common plane's zero
// failure rate where the targets apply, determinism, the heat map, bad flags. Few pairs per cell (1 to 6)
// so that the whole file runs in a few seconds.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "app/cli_test_util.h"

namespace crush {
namespace {

const std::vector<std::string> kMethods = {"common_plane",   "fcl_libccd",     "fcl_indep",      "libccd_gjk_epa",
                                           "libccd_mpr",     "bullet_gjk_epa", "bullet_clipping"};
const std::vector<std::string> kSweeps = {"overlap_depth", "face_angle", "sliver_thickness", "size_ratio",
                                          "origin_distance"};
const std::vector<std::string> kSeries = {"failure_rate",   "status_failure_rate", "normal_failure_rate",
                                          "gap_failure_rate", "status_failures",    "normal_err_p99",
                                          "gap_err_p99",      "ns_per_pair"};

std::string temp_path(const std::string& tag, const std::string& ext) {
  return std::string(CRUSHBENCH_BINARY_DIR) + "/contact_stability_test_" + std::to_string(::getpid()) + "_" + tag +
         ext;
}

nlohmann::json run_json(const std::string& args, const std::string& tag) {
  const std::string file = temp_path(tag, ".json");
  const auto r = test::run_crushbench("contact-stability " + args + " --json " + file);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const std::string text = test::read_file(file);
  std::remove(file.c_str());
  if (r.exit_code != 0 || text.empty()) return nlohmann::json();
  return nlohmann::json::parse(text);
}

nlohmann::json without_timings(nlohmann::json j) {
  for (auto& sw : j["sweeps"])
    for (auto& m : sw["methods"]) m.erase("ns_per_pair");
  return j;
}

TEST(ContactStability, JsonHasEverySweepMethodAndSeries) {
  const nlohmann::json j = run_json("--pairs 2 --seed 3 --vertices 8", "shape");
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j["pairs"], 2);
  EXPECT_EQ(j["seed"], 3);
  EXPECT_EQ(j["vertices"], 8);
  // The tolerance is stated in the JSON.
  EXPECT_EQ(j["tolerance"]["normal_err_rad"].get<double>(), 1e-6);
  EXPECT_EQ(j["tolerance"]["gap_err_rel"].get<double>(), 1e-6);
  EXPECT_TRUE(j["tolerance"]["rule"].is_string());
  ASSERT_EQ(j["sweeps"].size(), kSweeps.size());
  for (const auto& name : kSweeps) {
    ASSERT_TRUE(j["sweeps"].contains(name)) << name;
    const auto& sw = j["sweeps"][name];
    const std::size_t n = sw["values"].size();
    ASSERT_GE(n, 5u) << name;
    EXPECT_EQ(sw["overlap"].size(), n) << name;
    EXPECT_EQ(sw["target"].size(), n) << name;
    ASSERT_EQ(sw["methods"].size(), kMethods.size()) << name;   // the oracle is the reference, not a row
    for (const auto& m : kMethods) {
      ASSERT_TRUE(sw["methods"].contains(m)) << name << " " << m;
      for (const auto& key : kSeries) {
        ASSERT_EQ(sw["methods"][m][key].size(), n) << name << " " << m << " " << key;
      }
      for (std::size_t k = 0; k < n; ++k) {
        const double rate = sw["methods"][m]["failure_rate"][k].get<double>();
        EXPECT_GE(rate, 0.0);
        EXPECT_LE(rate, 1.0);
        // The total counts a pair once: at least each part, at most their sum.
        double parts = 0.0, largest = 0.0;
        for (const char* part : {"status_failure_rate", "normal_failure_rate", "gap_failure_rate"}) {
          const double p = sw["methods"][m][part][k].get<double>();
          parts += p;
          largest = std::max(largest, p);
        }
        EXPECT_GE(rate, largest - 1e-15) << name << " " << m << " " << k;
        EXPECT_LE(rate, parts + 1e-15) << name << " " << m << " " << k;
        // The status failures by name add up to the status failure rate (2 pairs per cell).
        int counted = 0;
        for (const auto& kv : sw["methods"][m]["status_failures"][k].items()) counted += kv.value().get<int>();
        EXPECT_EQ(counted, static_cast<int>(std::lround(2.0 * sw["methods"][m]["status_failure_rate"][k].get<double>())))
            << name << " " << m << " " << k;
      }
    }
  }
}

// The sweep ranges the issue asks for, and which cells fall under its accuracy target (overlap >= 1% of d).
TEST(ContactStability, SweepRangesAndTargetCells) {
  const nlohmann::json j = run_json("--pairs 1 --seed 1 --vertices 8 --methods common_plane", "ranges");
  const auto range = [&](const char* sw) {
    const auto& v = j["sweeps"][sw]["values"];
    return std::make_pair(v.front().get<double>(), v.back().get<double>());
  };
  EXPECT_EQ(range("overlap_depth"), std::make_pair(1e-8, 0.3));
  EXPECT_EQ(range("face_angle"), std::make_pair(1e-2, 1e-9));
  EXPECT_EQ(range("sliver_thickness"), std::make_pair(1e-1, 1e-6));
  EXPECT_EQ(range("size_ratio"), std::make_pair(1.0, 1e4));
  EXPECT_EQ(range("origin_distance"), std::make_pair(1.0, 1e6));
  const auto& depth = j["sweeps"]["overlap_depth"];
  for (std::size_t k = 0; k < depth["values"].size(); ++k)
    EXPECT_EQ(depth["target"][k].get<bool>(), depth["values"][k].get<double>() >= 0.01) << k;
  for (const char* sw : {"face_angle", "size_ratio", "origin_distance"})
    for (const auto& t : j["sweeps"][sw]["target"]) EXPECT_TRUE(t.get<bool>()) << sw;
  const auto& sliver = j["sweeps"]["sliver_thickness"]["target"];
  EXPECT_TRUE(sliver[0].get<bool>());   // thickness 0.1 d, overlap 1% of d
  for (std::size_t k = 1; k < sliver.size(); ++k) EXPECT_FALSE(sliver[k].get<bool>()) << k;
}

// The targets for the common plane: no failed status anywhere, and normal and gap errors within 1e-6 at
// overlaps of 1% of d and more. 6 pairs per cell of 30-vertex grains (about 230 pairs); the common plane is exact
// to about 1e-13 there (measured), so any failure is a wrong face, a wrong edge or a lost overlap.
TEST(ContactStability, CommonPlaneHasNoFailuresUnderTheTargets) {
  const nlohmann::json j = run_json("--pairs 6 --seed 7 --methods common_plane", "target");
  int target_cells = 0;
  for (const auto& name : kSweeps) {
    const auto& sw = j["sweeps"][name];
    const auto& cp = sw["methods"]["common_plane"];
    for (std::size_t k = 0; k < sw["values"].size(); ++k) {
      EXPECT_EQ(cp["status_failure_rate"][k].get<double>(), 0.0) << name << " " << sw["values"][k];
      if (!sw["target"][k].get<bool>()) continue;
      ++target_cells;
      EXPECT_EQ(cp["failure_rate"][k].get<double>(), 0.0) << name << " " << sw["values"][k];
      ASSERT_FALSE(cp["normal_err_p99"][k].is_null()) << name;
      EXPECT_LE(cp["normal_err_p99"][k].get<double>(), 1e-6) << name << " " << sw["values"][k];
      EXPECT_LE(cp["gap_err_p99"][k].get<double>(), 1e-6) << name << " " << sw["values"][k];
    }
  }
  EXPECT_EQ(target_cells, 28);   // 3 depths, 8 angles, 1 sliver, 9 size ratios, 7 distances
}

// --warm: the same pairs, each queried with a cache filled one step of motion earlier; the common plane's warm
// path has no failure in any cell (every cell overlaps), and the oracle's gaps are those of the cold map.
TEST(ContactStability, WarmCommonPlaneHasNoFailures) {
  const nlohmann::json warm = run_json("--pairs 4 --seed 7 --methods common_plane --warm", "warm");
  const nlohmann::json cold = run_json("--pairs 4 --seed 7 --methods common_plane", "warm_cold");
  EXPECT_TRUE(warm["warm"].get<bool>());
  EXPECT_FALSE(cold["warm"].get<bool>());
  for (const auto& name : kSweeps) {
    const auto& cp = warm["sweeps"][name]["methods"]["common_plane"];
    for (std::size_t k = 0; k < cp["failure_rate"].size(); ++k)
      EXPECT_EQ(cp["failure_rate"][k].get<double>(), 0.0) << name << " " << warm["sweeps"][name]["values"][k];
    EXPECT_EQ(warm["sweeps"][name]["values"], cold["sweeps"][name]["values"]);
  }
}

// The map sees failures when there are some: the common plane with its EPA/GJK stop tolerance loosened to
// 1e-1 s is off by far more than 1e-6 on deep pairs (measured: all of them at 0.3 d).
TEST(ContactStability, LooseCommonPlaneFailsOnDeepPairs) {
  const nlohmann::json j = run_json("--pairs 3 --seed 7 --vertices 30 --methods 'common_plane[tol=1e-1]'", "loose");
  const auto& rates = j["sweeps"]["overlap_depth"]["methods"]["common_plane[tol=1e-1]"]["failure_rate"];
  ASSERT_FALSE(rates.empty());
  EXPECT_GT(rates.back().get<double>(), 0.0);   // overlap 0.3 d
}

TEST(ContactStability, SameSeedSameNumbers) {
  const std::string args = "--pairs 2 --vertices 8 --methods common_plane,libccd_mpr,bullet_gjk_epa";
  const auto a = run_json(args + " --seed 11", "det_a");
  const auto b = run_json(args + " --seed 11", "det_b");
  const auto c = run_json(args + " --seed 12", "det_c");
  ASSERT_TRUE(a.is_object());
  EXPECT_EQ(without_timings(a), without_timings(b));
  EXPECT_NE(without_timings(a), without_timings(c));
}

TEST(ContactStability, TableWithoutJson) {
  const auto r = test::run_crushbench("contact-stability --pairs 1 --vertices 8 --methods common_plane");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const auto& s : kSweeps) EXPECT_NE(r.out.find("[" + s + "]"), std::string::npos) << s;
  EXPECT_NE(r.out.find("1e-06 rad"), std::string::npos) << r.out;   // the tolerance is stated
  EXPECT_EQ(r.out.find("fcl_indep"), std::string::npos);
}

TEST(ContactStability, HeatMapPng) {
  const std::string png = temp_path("map", ".png");
  const auto r = test::run_crushbench("contact-stability --pairs 1 --vertices 8 --methods common_plane,libccd_mpr --png " +
                                      png);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream f(png, std::ios::binary);
  char magic[8] = {};
  f.read(magic, 8);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  f.seekg(0, std::ios::end);
  EXPECT_GT(static_cast<long>(f.tellg()), 10000L);
  std::remove(png.c_str());
  // The plot went through a temporary PNG beside the target: none is left behind.
  for (const auto& e : std::filesystem::directory_iterator(CRUSHBENCH_BINARY_DIR))
    EXPECT_EQ(e.path().filename().string().rfind(".crushbench_stability_", 0), std::string::npos) << e.path();
}

TEST(ContactStability, BadOutputPathCreatesNothing) {
  // A folder given as --png fails before the run, and the --json beside it is not created either.
  const std::string json = temp_path("never", ".json");
  const auto r = test::run_crushbench("contact-stability --pairs 1 --vertices 8 --methods common_plane --json " + json +
                                      " --png " + std::string(CRUSHBENCH_BINARY_DIR));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("is a folder"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(json));
}

using test::BadFlag;

class ContactStabilityBadFlags : public ::testing::TestWithParam<BadFlag> {};

TEST_P(ContactStabilityBadFlags, OneLineErrorAndExitTwo) { test::expect_one_line_usage_error(GetParam()); }

INSTANTIATE_TEST_SUITE_P(
    Cases, ContactStabilityBadFlags,
    ::testing::Values(BadFlag{"contact-stability --pairs 0", "0"}, BadFlag{"contact-stability --pairs x", "x"},
                      BadFlag{"contact-stability --vertices 3", "3"},
                      BadFlag{"contact-stability --pairs 1 --methods nosuch", "nosuch"},
                      BadFlag{"contact-stability --pairs 1 --methods 'common_plane[tol=-1]'", "tol=-1"},
                      BadFlag{"contact-stability --pairs 1 --json /nonexistent_dir/x.json", "cannot write"},
                      BadFlag{"contact-stability --pairs 1 --png /nonexistent_dir/x.png", "cannot write"},
                      BadFlag{"contact-stability --bogus", "--bogus"}));

}  // namespace
}  // namespace crush
