// One run loop for `crushbench run` and `crushbench ensemble` (solver/scene/run_loop.h): the same scene
// gives, through the two commands, the same time-series rows of the loading (the ensemble record keeps
// those and the final row; timeseries.csv has the pour's rows too) and the same snapshots, bit for bit,
// including the load snapshots under displacement control (the plate force, as stop.force_N reads it).
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "app/cli_test_util.h"
#include "app/io/record_json.h"

namespace {

namespace fs = std::filesystem;
using crush::test::read_file;
using crush::test::run_crushbench;

std::string temp_dir(const std::string& name) {
  const fs::path d = fs::path(CRUSHBENCH_BINARY_DIR) / "io_test_tmp" / ("run_and_ensemble_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

// The CI single grain with a short pour (40 steps of 5e-4 s), then loaded from 0.5 mm above it at 0.5 m/s
// (25 um a step; the force rises by ~250 N a step once the plate touches) for 600 steps: snapshots at two
// heights and at 2 and 5 kN, a row every 13 steps (so that the pour's and the loading's counts differ).
std::string scene_args() {
  return std::string(CRUSHBENCH_SOURCE_DIR) +
         "/data/scenes/single_grain_ci.toml --set deposition.dt=5e-4 --set deposition.max_time=0.02"
         " --set loading.h0_m=-1.0 --set loading.rate=0.5 --set time.max_steps=640"
         " --set 'output.snapshot_h_m=[0.04, 0.035]' --set 'output.snapshot_force_N=[5000.0, 2000.0]'"
         " --set output.timeseries_every=13";
}

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::stringstream s(line);
  for (std::string f; std::getline(s, f, sep);) out.push_back(f);
  return out;
}

// The data rows of a CSV file, as fields.
std::vector<std::vector<std::string>> csv_rows(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::stringstream s(read_file(path));
  std::string line;
  std::getline(s, line);  // header
  while (std::getline(s, line)) rows.push_back(split(line, ','));
  return rows;
}

double num(const std::string& s) { return std::strtod(s.c_str(), nullptr); }

// Equal bits (NaN included: both runs write the same NaN for the same state).
bool same(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0 || (std::isnan(a) && std::isnan(b)); }

TEST(RunAndEnsemble, TheSameSceneGivesTheSameRowsAndSnapshots) {
  const std::string dir = temp_dir("same");
  const auto run = run_crushbench("run " + scene_args() + " --quiet --out " + dir + "/run");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto ens = run_crushbench("ensemble " + scene_args() + " --realizations 1 --series-every 13 --quiet --out " +
                                  dir + "/ens");
  ASSERT_EQ(ens.exit_code, 0) << ens.err;
  const nlohmann::json file = nlohmann::json::parse(read_file(dir + "/ens/ensemble.json"));
  crush::validation::RunRecord rec;
  std::string why;
  ASSERT_EQ(crush::io::record_from_json(file.at("realisations").at(0), rec, why), crush::io::RecordJsonStatus::kOk)
      << why;
  const nlohmann::json summary = nlohmann::json::parse(read_file(dir + "/run/summary.json"));
  EXPECT_EQ(summary["status"].get<std::string>(), rec.status);
  EXPECT_EQ(rec.status, "max_steps");
  EXPECT_EQ(summary["steps"].get<std::int64_t>(), rec.steps);
  EXPECT_GE(rec.breaks, 1);

  // Rows: timeseries.csv = step,t_s,phase,u_z_m,h_m,top_force_N,applied_load_N,fracture_area_m2,
  // kinetic_energy_J,grains,contacts,active_contacts,gs_iterations,breaks.
  const auto rows = csv_rows(dir + "/run/timeseries.csv");
  std::vector<std::vector<std::string>> loading;
  int pour_rows = 0;
  for (const auto& r : rows) {
    ASSERT_EQ(r.size(), 14u);
    if (r[2] == "deposition") {
      ++pour_rows;
      EXPECT_EQ(std::stoll(r[0]) % 13, 0) << r[0];  // the pour counts world steps
    } else {
      EXPECT_EQ(r[2], "loading");
      loading.push_back(r);
    }
  }
  ASSERT_EQ(loading.size(), rec.series.size());
  ASSERT_GE(loading.size(), 40u);
  for (std::size_t i = 0; i < loading.size(); ++i) {
    const auto& r = loading[i];
    const crush::validation::TimeRow& t = rec.series[i];
    EXPECT_TRUE(same(num(r[1]), t.t_s)) << i;
    EXPECT_TRUE(same(num(r[3]), t.u_z_m)) << i;
    EXPECT_TRUE(same(num(r[4]), t.h_m)) << i;
    EXPECT_TRUE(same(num(r[5]), t.top_force_N)) << i;
    EXPECT_TRUE(same(num(r[6]), t.load_N)) << i;
    EXPECT_TRUE(same(num(r[7]), t.fracture_area_m2)) << i;
    EXPECT_TRUE(same(num(r[8]), t.kinetic_energy_J)) << i;
    EXPECT_EQ(std::stoi(r[9]), t.grains) << i;
    EXPECT_EQ(std::stoi(r[10]), t.contacts) << i;
    EXPECT_EQ(std::stoi(r[12]), t.gs_iterations) << i;
  }
  // The loading's rows: loading step 0 (the step that ends the pour, ~40), every 13 loading steps, the
  // last step; the pour's rows before it, at world steps 13, 26, 39.
  const long long pour_end = std::stoll(loading.front()[0]);
  EXPECT_NEAR(pour_end, 40, 1);
  EXPECT_EQ(pour_rows, pour_end / 13);
  for (std::size_t i = 1; i + 1 < loading.size(); ++i)
    EXPECT_EQ((std::stoll(loading[i][0]) - pour_end) % 13, 0) << loading[i][0];
  EXPECT_EQ(std::stoll(loading.back()[0]), 640);

  // Snapshots: the same tags (load ones under displacement control included) with the same fragments.
  std::map<std::string, const crush::validation::Snapshot*> by_tag;
  for (const auto& s : rec.snapshots) by_tag[s.tag] = &s;
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir + "/run")) {
    const std::string name = e.path().filename().string();
    if (name.rfind("fragments_", 0) == 0) files.push_back(name.substr(10, name.size() - 14));
  }
  EXPECT_EQ(files.size(), by_tag.size());
  for (const char* tag : {"h0.0400m", "h0.0350m", "F2000N", "F5000N", "final"}) {
    ASSERT_TRUE(by_tag.count(tag)) << tag;
    ASSERT_TRUE(fs::exists(dir + "/run/fragments_" + std::string(tag) + ".csv")) << tag;
    const auto frags = csv_rows(dir + "/run/fragments_" + std::string(tag) + ".csv");
    const auto& snap = *by_tag[tag];
    ASSERT_EQ(frags.size(), snap.fragments.size()) << tag;
    for (std::size_t i = 0; i < frags.size(); ++i) {
      EXPECT_EQ(std::stoll(frags[i][0]), snap.fragments[i].id) << tag;
      EXPECT_TRUE(same(num(frags[i][2]), snap.fragments[i].volume_m3)) << tag;
      EXPECT_TRUE(same(num(frags[i][8]), snap.fragments[i].position.z())) << tag;
    }
    // contacts_*.csv lists every pair in the problem, the record the touching ones (normal force > 0).
    std::size_t touching = 0;
    for (const auto& c : csv_rows(dir + "/run/contacts_" + std::string(tag) + ".csv")) touching += num(c[5]) > 0.0;
    EXPECT_EQ(touching, snap.contacts.size()) << tag;
  }
  // The record's snapshot order: heights high to low, loads low to high, as crossed; final last.
  EXPECT_EQ(rec.snapshots.back().tag, "final");
}

}  // namespace
