// Writers: CSV headers and row counts, snapshot contents against the world they came from, the
// timeseries resume truncation, summary.json fields, atomic files.
#include "app/io/writers.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "app/io/atomic_file.h"
#include "app/io/scene_file.h"
#include "solver/common/constants.h"

namespace crush::io {
namespace {

namespace fs = std::filesystem;

std::string temp_dir(const std::string& name) {
  const fs::path d = fs::path(CRUSHBENCH_BINARY_DIR) / "io_test_tmp" / ("writers_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream s(line);
  for (std::string f; std::getline(s, f, ',');) out.push_back(f);
  return out;
}

// Two cubes of 2 cm stacked on the bottom plate, no walls otherwise: contacts bottom-0 and 0-1.
std::unique_ptr<Simulation> stacked_cubes(int steps) {
  Scene s;
  s.grain.shape = GrainShape::kCube;
  s.grain.size_m = 0.01;
  s.grain.count = 2;
  s.grain.placement = Placement::kStack;
  s.container.cylinder = false;
  s.deposition.enabled = false;
  s.time.dt = 1e-4;
  s.solver.brute_force_pairs = true;
  BuildResult built = Simulation::build(s);
  EXPECT_EQ(built.status, BuildStatus::kOk) << built.message;
  std::unique_ptr<Simulation> sim = std::move(built.simulation);
  for (int i = 0; i < steps; ++i) sim->step();
  return sim;
}

TEST(Writers, FormatDoubleRoundTrips) {
  for (double v : {0.1 + 0.2, 1.0 / 3.0, -0.0, 5e-324, 1e308, 12345.678}) {
    const std::string s = format_double(v);
    const double back = std::strtod(s.c_str(), nullptr);
    EXPECT_EQ(std::memcmp(&back, &v, sizeof v), 0) << s;
  }
  EXPECT_EQ(format_double(std::nan("")), "nan");
  EXPECT_EQ(format_double(-INFINITY), "-inf");
}

TEST(Writers, Tags) {
  EXPECT_EQ(height_tag(0.03), "h0.0300m");
  EXPECT_EQ(height_tag(0.0125), "h0.0125m");
  EXPECT_EQ(load_tag(54000.0), "F54000N");
  EXPECT_EQ(load_tag(7.5e3), "F7500N");
  EXPECT_EQ(wall_name(kBottomPlate), "bottom");
  EXPECT_EQ(wall_name(kTopPlate), "top");
  EXPECT_EQ(wall_name(kCylinder), "cylinder");
}

TEST(Writers, FragmentsCsvHasOneRowPerBody) {
  const auto sim = stacked_cubes(30);
  const auto lines = lines_of(fragments_csv(sim->world()));
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0], "id,generation,volume_m3,diameter_m,eq_diameter_m,coordination,x_m,y_m,z_m");
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const auto f = split(lines[i]);
    ASSERT_EQ(f.size(), 9u) << lines[i];
    const Body& b = sim->world().bodies()[i - 1];
    EXPECT_EQ(std::stoll(f[0]), b.id);
    EXPECT_EQ(std::stod(f[2]), b.volume);
    EXPECT_NEAR(std::stod(f[2]), 8e-6, 1e-18);  // (2 cm)^3
    EXPECT_NEAR(std::stod(f[4]), std::cbrt(6.0 * 8e-6 / kPi), 1e-15);
    EXPECT_EQ(std::stod(f[8]), b.pose.translation.z());
  }
  // Resting stack: the lower cube touches the plate and the upper cube, the upper one only the lower.
  EXPECT_EQ(split(lines[1])[5], "2");
  EXPECT_EQ(split(lines[2])[5], "1");
}

TEST(Writers, ContactsCsvOneRowPerPairWithSummedForce) {
  const auto sim = stacked_cubes(30);
  const auto lines = lines_of(contacts_csv(sim->world()));
  ASSERT_EQ(lines.size(), 3u) << contacts_csv(sim->world());
  EXPECT_EQ(lines[0], "i,j,nx,ny,nz,normal_force_N,generation_i,generation_j");
  const auto bottom = split(lines[1]);
  ASSERT_EQ(bottom.size(), 8u);
  EXPECT_EQ(bottom[0], "bottom");
  EXPECT_EQ(bottom[6], "-1");
  // At rest the plate carries the weight of both cubes: 2 x 2500 kg/m^3 x 8e-6 m^3 x 9.8 m/s^2 = 0.392 N.
  // Tolerance 1 %: after 30 steps of settling the stack is close to, not exactly at, equilibrium.
  EXPECT_NEAR(std::stod(bottom[5]), 0.392, 0.004);
  EXPECT_NEAR(std::stod(bottom[4]), 1.0, 1e-9);
  const auto middle = split(lines[2]);
  EXPECT_EQ(middle[0], "0");
  EXPECT_EQ(middle[1], "1");
  EXPECT_NEAR(std::stod(middle[5]), 0.196, 0.002);
}

TEST(Writers, TimeseriesRowsFlushedAndResumeTruncates) {
  const std::string dir = temp_dir("timeseries");
  const std::string path = dir + "/timeseries.csv";
  auto sim = stacked_cubes(0);
  {
    TimeseriesWriter w;
    ASSERT_EQ(w.create(path), IoStatus::kOk);
    for (int i = 0; i < 5; ++i) {
      const SimulationStepInfo info = sim->step();
      ASSERT_EQ(w.write(make_timeseries_row(*sim, info)), IoStatus::kOk);
      // Flushed: the file has the row before the writer closes.
      std::ifstream f(path);
      std::stringstream s;
      s << f.rdbuf();
      EXPECT_EQ(lines_of(s.str()).size(), static_cast<std::size_t>(i + 2));
    }
  }
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  auto lines = lines_of(s.str());
  EXPECT_EQ(lines[0], timeseries_header());
  EXPECT_EQ(split(lines[0]).size(), split(lines[1]).size());
  EXPECT_EQ(split(lines[1])[0], "1");
  EXPECT_EQ(split(lines[1])[2], "loading");
  EXPECT_EQ(split(lines[1])[4], "nan");  // no top plate: no height
  EXPECT_EQ(split(lines[5])[9], "2");    // grains
  {
    TimeseriesWriter w;
    ASSERT_EQ(w.resume(path, 3), IoStatus::kOk);
    EXPECT_EQ(w.rows(), 3);
    const SimulationStepInfo info = sim->step();
    ASSERT_EQ(w.write(make_timeseries_row(*sim, info)), IoStatus::kOk);
  }
  std::ifstream g(path);
  std::stringstream t;
  t << g.rdbuf();
  lines = lines_of(t.str());
  ASSERT_EQ(lines.size(), 5u);
  EXPECT_EQ(split(lines[3])[0], "3");
  EXPECT_EQ(split(lines[4])[0], "6");
}

TEST(Writers, SummaryFields) {
  const auto sim = stacked_cubes(10);
  SummaryInfo info;
  info.scene = scene_to_json(sim->scene());
  info.version = "test";
  info.status = to_string(sim->status());
  info.counters.steps = 10;
  info.counters.total_gs_iterations = 40;
  const nlohmann::json j = make_summary(*sim, info);
  for (const char* k : {"complete", "status", "version", "scene", "seed", "wall_time_s", "simulated_time_s", "steps",
                        "solver", "counts", "first_break", "bodies", "plate"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["steps"], 10);
  EXPECT_DOUBLE_EQ(j["solver"]["mean_gs_iterations"].get<double>(), 4.0);
  EXPECT_TRUE(j["first_break"].is_null());
  EXPECT_EQ(j["counts"]["grains"], 2);
  ASSERT_EQ(j["bodies"].size(), 2u);
  const auto& b = j["bodies"][1];
  EXPECT_EQ(b["id"], sim->world().bodies()[1].id);
  EXPECT_EQ(b["position"][2].get<double>(), sim->world().bodies()[1].pose.translation.z());  // bit-exact JSON
  for (const char* k : {"id", "generation", "position", "velocity", "angular_velocity", "volume_m3", "diameter_m"})
    EXPECT_TRUE(b.contains(k)) << k;
  EXPECT_FALSE(j["plate"]["present"].get<bool>());
  EXPECT_TRUE(j["plate"]["height_m"].is_null());
}

TEST(AtomicFile, WritesAndLeavesNoTemporary) {
  const std::string dir = temp_dir("atomic");
  ASSERT_EQ(write_file_atomic(dir + "/a.txt", "one"), IoStatus::kOk);
  ASSERT_EQ(write_file_atomic(dir + "/a.txt", "two"), IoStatus::kOk);
  std::string text;
  ASSERT_EQ(read_whole_file(dir + "/a.txt", text), IoStatus::kOk);
  EXPECT_EQ(text, "two");
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file() ? 1 : 0;
  EXPECT_EQ(files, 1);
  EXPECT_EQ(write_file_atomic(dir + "/no/such/folder/a.txt", "x"), IoStatus::kOpenFailed);
  EXPECT_EQ(read_whole_file(dir + "/missing", text), IoStatus::kNotFound);
}

TEST(AtomicFile, CanWriteLaterCreatesNothing) {
  const std::string dir = temp_dir("probe");
  std::string why;
  EXPECT_TRUE(can_write_later(dir + "/new.json", why)) << why;
  EXPECT_FALSE(fs::exists(dir + "/new.json"));  // asking does not create the file
  ASSERT_EQ(write_file_atomic(dir + "/old.json", "x"), IoStatus::kOk);
  EXPECT_TRUE(can_write_later(dir + "/old.json", why)) << why;
  EXPECT_FALSE(can_write_later(dir, why));
  EXPECT_EQ(why, "is a folder");
  EXPECT_FALSE(can_write_later(dir + "/no/such/a.json", why));
  EXPECT_NE(why.find("does not exist"), std::string::npos) << why;
  EXPECT_FALSE(can_write_later("", why));
  EXPECT_TRUE(can_write_later("relative_name_in_cwd.json", why)) << why;  // the folder is "."
}

}  // namespace
}  // namespace crush::io
