#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "app/cli_test_util.h"

namespace crush {
namespace {

TEST(GrainCommand, JsonHasTheProperties) {
  const auto r = test::run_crushbench("grain --vertices 30 --seed 1 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["vertices"], 30);
  EXPECT_GT(j["volume"].get<double>(), 0.0);
  EXPECT_EQ(j["centre_of_mass"].size(), 3u);
  EXPECT_EQ(j["inertia_tensor"].size(), 3u);
  const auto ext = j["principal_extents"];
  EXPECT_LE(ext[0].get<double>(), ext[1].get<double>());
  EXPECT_LE(ext[1].get<double>(), ext[2].get<double>());
  // d is 2 x the largest vertex distance from the centroid: at most 2 x the largest half-axis (+ centroid offset).
  EXPECT_GT(j["circumscribed_diameter"].get<double>(), j["volume_equivalent_diameter"].get<double>());
  EXPECT_LT(j["circumscribed_diameter"].get<double>(), 2.3);
}

TEST(GrainCommand, SameSeedSameOutput) {
  EXPECT_EQ(test::run_crushbench("grain --vertices 20 --seed 5 --json").out,
            test::run_crushbench("grain --vertices 20 --seed 5 --json").out);
  EXPECT_NE(test::run_crushbench("grain --vertices 20 --seed 5 --json").out,
            test::run_crushbench("grain --vertices 20 --seed 6 --json").out);
}

using test::BadFlag;

class GrainBadFlags : public ::testing::TestWithParam<BadFlag> {};

TEST_P(GrainBadFlags, OneLineErrorAndExitTwo) { test::expect_one_line_usage_error(GetParam()); }

INSTANTIATE_TEST_SUITE_P(
    Cases, GrainBadFlags,
    ::testing::Values(BadFlag{"grain --vertices 30 --bogus", "--bogus"}, BadFlag{"grain --vertices abc", "abc"},
                      BadFlag{"grain --vertices 2", "2"}, BadFlag{"grain --half-axes 1,-1,1", "-1"},
                      BadFlag{"grain --half-axes 1,nan,1", "nan"}, BadFlag{"grain --half-axes 1,1", "half-axes"},
                      BadFlag{"nosuchcommand", "nosuchcommand"}));

}  // namespace
}  // namespace crush
