// crushbench contact-check through the binary: JSON shape, the common plane's accuracy against the oracle,
// determinism, bad flags. Small sets (5 pairs of 8-vertex grains) so that it runs in about a second.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "app/cli_test_util.h"

namespace crush {
namespace {

const std::vector<std::string> kMethods = {"common_plane",   "fcl_libccd", "fcl_indep", "libccd_gjk_epa", "libccd_mpr",
                                           "bullet_gjk_epa", "bullet_clipping", "oracle"};
const std::vector<std::string> kCases = {"separated", "shallow", "deep",       "face_face", "touching", "edge_edge",
                                         "edge_face", "sliver",  "size_ratio", "far",       "warm"};
const std::vector<std::string> kCaseKeys = {"ns_per_pair", "normal_err_p50", "normal_err_p99", "gap_err_p50",
                                            "gap_err_p99", "failures",       "failures_by_status", "points_mean"};

std::string temp_json(const std::string& tag) {
  return std::string(CRUSHBENCH_BINARY_DIR) + "/contact_check_test_" + std::to_string(::getpid()) + "_" + tag + ".json";
}

nlohmann::json run_json(const std::string& args, const std::string& tag) {
  const std::string file = temp_json(tag);
  const auto r = test::run_crushbench("contact-check " + args + " --json " + file);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const std::string text = test::read_file(file);
  std::remove(file.c_str());
  if (r.exit_code != 0 || text.empty()) return nlohmann::json();
  return nlohmann::json::parse(text);
}

// The JSON without its timings: everything else is a function of the pairs and the methods' arithmetic.
nlohmann::json without_timings(nlohmann::json j) {
  for (auto& m : j["methods"])
    for (auto& c : m["cases"]) c.erase("ns_per_pair");
  return j;
}

class ContactCheckJson : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { json_ = new nlohmann::json(run_json("--pairs 5 --seed 3 --vertices 8", "all")); }
  static void TearDownTestSuite() {
    delete json_;
    json_ = nullptr;
  }
  static nlohmann::json* json_;
};
nlohmann::json* ContactCheckJson::json_ = nullptr;

TEST_F(ContactCheckJson, HasAllMethodsCasesAndKeys) {
  const nlohmann::json& j = *json_;
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j["pairs"], 5);
  EXPECT_EQ(j["seed"], 3);
  EXPECT_EQ(j["vertices"], 8);
  ASSERT_EQ(j["methods"].size(), kMethods.size());
  for (const auto& m : kMethods) {
    ASSERT_TRUE(j["methods"].contains(m)) << m;
    const auto& cases = j["methods"][m]["cases"];
    ASSERT_EQ(cases.size(), kCases.size()) << m;
    for (const auto& c : kCases) {
      ASSERT_TRUE(cases.contains(c)) << m << " " << c;
      for (const auto& k : kCaseKeys) EXPECT_TRUE(cases[c].contains(k)) << m << " " << c << " " << k;
      EXPECT_GT(cases[c]["ns_per_pair"].get<double>(), 0.0) << m << " " << c;
      int by_status = 0;
      for (const auto& kv : cases[c]["failures_by_status"].items()) by_status += kv.value().get<int>();
      EXPECT_EQ(by_status, cases[c]["failures"].get<int>()) << m << " " << c;
      EXPECT_LE(cases[c]["failures"].get<int>(), 5) << m << " " << c;
    }
  }
}

// Methods that measure no distance report separated pairs as gap = +inf: no gap measurement, null, not an error.
TEST_F(ContactCheckJson, NoGapMeasurementIsNullNotFailure) {
  for (const char* m : {"libccd_gjk_epa", "libccd_mpr", "bullet_clipping"}) {
    const auto& c = (*json_)["methods"][m]["cases"]["separated"];
    EXPECT_TRUE(c["gap_err_p99"].is_null()) << m;
    EXPECT_EQ(c["failures"], 0) << m;
  }
}

// The oracle against itself: zero error (the same computation twice).
TEST_F(ContactCheckJson, OracleAgreesWithItself) {
  for (const auto& c : kCases) {
    const auto& r = (*json_)["methods"]["oracle"]["cases"][c];
    EXPECT_EQ(r["failures"], 0) << c;
    EXPECT_EQ(r["gap_err_p99"].get<double>(), 0.0) << c;
    EXPECT_LT(r["normal_err_p99"].get<double>(), 1e-12) << c;
  }
}

// The common plane is exact up to rounding on random grains: 1e-6 rad leaves six orders of magnitude above the
// ~1e-15 rad it reaches, yet fails on any wrong face or edge choice (errors of 0.01 rad and more).
TEST_F(ContactCheckJson, CommonPlaneMatchesOracleOnShallowAndDeep) {
  for (const char* c : {"shallow", "deep", "separated", "warm", "far", "face_face", "edge_edge", "edge_face"}) {
    const auto& r = (*json_)["methods"]["common_plane"]["cases"][c];
    EXPECT_EQ(r["failures"], 0) << c;
    ASSERT_FALSE(r["normal_err_p99"].is_null()) << c;
    EXPECT_LT(r["normal_err_p99"].get<double>(), 1e-6) << c;
    ASSERT_FALSE(r["gap_err_p99"].is_null()) << c;
    EXPECT_LT(r["gap_err_p99"].get<double>(), 1e-6) << c;
  }
  // A face-face contact is an area: the common plane's manifold has at least 3 points there.
  EXPECT_GE((*json_)["methods"]["common_plane"]["cases"]["face_face"]["points_mean"].get<double>(), 3.0);
}

TEST(ContactCheck, SameSeedSamePairsAndResults) {
  const std::string args = "--pairs 3 --seed 11 --vertices 8 --methods common_plane,oracle";
  const auto a = run_json(args, "det_a");
  const auto b = run_json(args, "det_b");
  const auto c = run_json("--pairs 3 --seed 12 --vertices 8 --methods common_plane,oracle", "det_c");
  EXPECT_EQ(without_timings(a), without_timings(b));
  EXPECT_NE(without_timings(a), without_timings(c));
  // The pair geometry hash (vertices, poses, oracle gaps and normals of every pair) printed with the table.
  const auto hash_line = [](const std::string& args_) {
    const auto r = test::run_crushbench("contact-check " + args_);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return r.out.substr(0, r.out.find('\n'));
  };
  const std::string h1 = hash_line(args);
  EXPECT_NE(h1.find("pair hash"), std::string::npos) << h1;
  EXPECT_EQ(h1, hash_line(args));
  EXPECT_NE(h1, hash_line("--pairs 3 --seed 12 --vertices 8 --methods common_plane,oracle"));
}

// Flat 100-vertex grains (issue 18: this stopped with "case deep, pair 2: search_failed"): every case builds,
// the pairs that cannot overlap as deeply as their case asks are counted in the JSON and named in the table, and
// the common plane still matches the oracle on all of them.
TEST(ContactCheck, FlatGrainsRunAndCountTheShallowerPairs) {
  const auto j = run_json("--pairs 4 --seed 4 --vertices 100 --half-axes 1,1,0.08 --methods common_plane", "flat");
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j["half_axes"], nlohmann::json::array({1.0, 1.0, 0.08}));
  ASSERT_TRUE(j["cases"].is_object());
  int reduced = 0;
  for (const auto& c : kCases) {
    ASSERT_TRUE(j["cases"].contains(c)) << c;
    const int n = j["cases"][c]["reduced_depth_pairs"].get<int>();
    EXPECT_GE(n, 0);
    EXPECT_LE(n, 4);
    reduced += n;
    EXPECT_EQ(j["methods"]["common_plane"]["cases"][c]["failures"], 0) << c;
  }
  EXPECT_GT(j["cases"]["deep"]["reduced_depth_pairs"].get<int>(), 0);
  EXPECT_LT(j["cases"]["deep"]["oracle_gap_over_d_max"].get<double>(), 0.0);
  const auto r = test::run_crushbench("contact-check --pairs 4 --seed 4 --vertices 100 --half-axes 1,1,0.08 "
                                      "--methods common_plane");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("shallower than the case's target"), std::string::npos) << r.out;
  EXPECT_GT(reduced, 0);
}

TEST(ContactCheck, TableListsEveryCase) {
  const auto r = test::run_crushbench("contact-check --pairs 2 --seed 1 --vertices 8 --methods common_plane");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const auto& c : kCases) EXPECT_NE(r.out.find("[" + c + "]"), std::string::npos) << c;
  EXPECT_NE(r.out.find("common_plane"), std::string::npos);
  EXPECT_EQ(r.out.find("fcl_indep"), std::string::npos);
}

// --knobs: the common plane with one option changed, as pseudo-methods next to the references.
TEST(ContactCheck, KnobsAddCommonPlanePseudoMethods) {
  const auto j = run_json("--pairs 4 --seed 5 --vertices 30 --methods common_plane --knobs", "knobs");
  ASSERT_TRUE(j.is_object());
  for (const char* m : {"common_plane", "common_plane[tol=1e-1]", "common_plane[tol=1e-2]", "common_plane[tol=1e-4]",
                        "common_plane[tol=1e-8]", "common_plane[cold]", "common_plane[no_manifold]"})
    EXPECT_TRUE(j["methods"].contains(m)) << m;
  const auto& cp = j["methods"]["common_plane"]["cases"];
  // Switching off the warm start or the manifold changes no normal and no gap (the same exact search).
  for (const char* knob : {"common_plane[cold]", "common_plane[no_manifold]"})
    for (const char* c : {"shallow", "deep", "warm", "face_face"}) {
      const auto& k = j["methods"][knob]["cases"][c];
      EXPECT_EQ(k["normal_err_p99"], cp[c]["normal_err_p99"]) << knob << " " << c;
      EXPECT_EQ(k["gap_err_p99"], cp[c]["gap_err_p99"]) << knob << " " << c;
    }
  EXPECT_EQ(j["methods"]["common_plane[no_manifold]"]["cases"]["face_face"]["points_mean"].get<double>(), 0.0);
  // The tolerance: 1e-8 s is still exact on polytopes (EPA ends on its exact test first); 1e-1 s is not.
  EXPECT_LE(j["methods"]["common_plane[tol=1e-8]"]["cases"]["deep"]["gap_err_p99"].get<double>(), 1e-6);
  EXPECT_GT(j["methods"]["common_plane[tol=1e-1]"]["cases"]["deep"]["gap_err_p99"].get<double>(), 1e-6);
}

TEST(ContactCheck, KnobByNameInMethods) {
  const auto j = run_json("--pairs 2 --seed 1 --vertices 8 --methods 'common_plane[tol=3e-2]'", "knob_name");
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j["methods"].size(), 1u);
  EXPECT_TRUE(j["methods"].contains("common_plane[tol=3e-2]"));
}

using test::BadFlag;

class ContactCheckBadFlags : public ::testing::TestWithParam<BadFlag> {};

TEST_P(ContactCheckBadFlags, OneLineErrorAndExitTwo) { test::expect_one_line_usage_error(GetParam()); }

INSTANTIATE_TEST_SUITE_P(
    Cases, ContactCheckBadFlags,
    ::testing::Values(BadFlag{"contact-check --pairs 0", "0"}, BadFlag{"contact-check --pairs -3", "-3"},
                      BadFlag{"contact-check --vertices 3", "3"}, BadFlag{"contact-check --vertices x", "x"},
                      BadFlag{"contact-check --pairs 1 --methods common_plane,nosuch", "fcl_indep"},
                      BadFlag{"contact-check --pairs 1 --methods nosuch", "nosuch"},
                      BadFlag{"contact-check --half-axes 1,0,1", "0"},
                      BadFlag{"contact-check --half-axes 1,1", "half-axes"},
                      BadFlag{"contact-check --pairs 1 --vertices 8 --json /nonexistent_dir/x.json", "cannot write"},
                      BadFlag{"contact-check --pairs 1 --methods 'common_plane[tol=abc]'", "tol=abc"},
                      BadFlag{"contact-check --pairs 1 --methods 'common_plane[tol=0]'", "tol=0"},
                      BadFlag{"contact-check --pairs 1 --methods 'common_plane[warm]'", "common_plane[warm]"},
                      BadFlag{"contact-check --bogus", "--bogus"}));

}  // namespace
}  // namespace crush
