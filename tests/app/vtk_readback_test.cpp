// ParaView files read back with VTK's own reader (scripts/read_vtk.py, vtkXMLPolyDataReader, run with
// Debian's python3 which has python3-vtk9): the counts VTK sees are the counts that were written.
#include "app/io/vtk_writer.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "app/cli_test_util.h"
#include "app/io/atomic_file.h"

namespace crush::io {
namespace {

namespace fs = std::filesystem;

std::string temp_dir(const std::string& name) {
  const fs::path d = fs::path(CRUSHBENCH_BINARY_DIR) / "io_test_tmp" / ("vtk_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

bool have_python_vtk() {
  const std::string cmd = std::string(CRUSHBENCH_PYTHON) + " -c 'import vtkmodules.vtkIOXML' >/dev/null 2>&1";
  return std::string(CRUSHBENCH_PYTHON).size() > 0 && std::system(cmd.c_str()) == 0;
}

// Runs read_vtk.py on the files; returns its JSON and exit code.
nlohmann::json read_back(const std::vector<std::string>& files, int& exit_code) {
  std::string cmd = std::string(CRUSHBENCH_PYTHON) + " " + CRUSHBENCH_SOURCE_DIR + "/scripts/read_vtk.py";
  for (const auto& f : files) cmd += " '" + f + "'";
  const std::string out = fs::path(files.front()).string() + ".json";
  cmd += " >'" + out + "' 2>/dev/null";
  const int status = std::system(cmd.c_str());
  exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return nlohmann::json::parse(crush::test::read_file(out), nullptr, false);
}

std::unique_ptr<Simulation> stacked_cubes(int count, int steps) {
  Scene s;
  s.grain.shape = GrainShape::kCube;
  s.grain.size_m = 0.01;
  s.grain.count = count;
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

TEST(VtkReadback, GrainsAndForcesCountsMatch) {
  if (!have_python_vtk()) GTEST_SKIP() << "no python3 with vtk at " << CRUSHBENCH_PYTHON;
  const std::string dir = temp_dir("frame");
  const auto sim = stacked_cubes(3, 30);
  ASSERT_EQ(write_vtk_frame(dir, 30, sim->world()), IoStatus::kOk);
  VtkCounts g, f;
  grains_vtp(sim->world(), &g);
  forces_vtp(sim->world(), &f);
  EXPECT_EQ(g.points, 3 * 8);  // three cubes of 8 vertices and 6 faces
  EXPECT_EQ(g.cells, 3 * 6);
  EXPECT_EQ(f.cells, 3);       // bottom-0, 0-1, 1-2 carry force at rest
  const std::string gp = dir + "/" + vtk_frame_name("grains", 30), fp = dir + "/" + vtk_frame_name("forces", 30);
  int code = -1;
  const nlohmann::json j = read_back({gp, fp}, code);
  ASSERT_EQ(code, 0) << j.dump();
  EXPECT_EQ(j[gp]["points"], g.points);
  EXPECT_EQ(j[gp]["polys"], g.cells);
  EXPECT_EQ(j[gp]["cell_arrays"]["generation"]["tuples"], g.cells);
  EXPECT_EQ(j[gp]["cell_arrays"]["body_id"]["tuples"], g.cells);
  EXPECT_EQ(j[gp]["cell_arrays"]["body_id"]["max"], 2.0);
  EXPECT_EQ(j[fp]["lines"], f.cells);
  EXPECT_EQ(j[fp]["points"], f.points);
  EXPECT_EQ(j[fp]["cell_arrays"]["normal_force_N"]["tuples"], f.cells);
  // The plate carries all three cubes: 3 x 0.196 N (1 %, the stack is still settling).
  EXPECT_NEAR(j[fp]["cell_arrays"]["normal_force_N"]["max"].get<double>(), 0.588, 0.006);
}

TEST(VtkReadback, EmptyWorldAndSeries) {
  if (!have_python_vtk()) GTEST_SKIP() << "no python3 with vtk at " << CRUSHBENCH_PYTHON;
  const std::string dir = temp_dir("series");
  const auto sim = stacked_cubes(1, 0);  // before the first step: no contacts
  ASSERT_EQ(write_vtk_frame(dir, 0, sim->world()), IoStatus::kOk);
  std::vector<PvdEntry> frames = {{0, 0.0}};
  ASSERT_EQ(write_series_pvd(dir, frames), IoStatus::kOk);
  int code = -1;
  const std::string fp = dir + "/" + vtk_frame_name("forces", 0), pvd = dir + "/series.pvd";
  const nlohmann::json j = read_back({fp, pvd}, code);
  ASSERT_EQ(code, 0) << j.dump();
  EXPECT_EQ(j[fp]["lines"], 0);
  EXPECT_EQ(j[pvd]["datasets"], 2);
  EXPECT_TRUE(j[pvd]["files_missing"].empty());
}

TEST(VtkReadback, DamagedFileIsReportedByTheChecker) {
  if (!have_python_vtk()) GTEST_SKIP() << "no python3 with vtk at " << CRUSHBENCH_PYTHON;
  const std::string dir = temp_dir("damaged");
  const auto sim = stacked_cubes(1, 0);
  const std::string text = grains_vtp(sim->world());
  ASSERT_EQ(write_file_atomic(dir + "/bad.vtp", text.substr(0, text.size() / 2)), IoStatus::kOk);
  int code = -1;
  read_back({dir + "/bad.vtp"}, code);
  EXPECT_EQ(code, 1);  // the checker can fail, so its passes mean something
}

// The files a real run writes, read back: every frame in series.pvd exists and reads without error.
TEST(VtkReadback, RunOutputReadsBack) {
  if (!have_python_vtk()) GTEST_SKIP() << "no python3 with vtk at " << CRUSHBENCH_PYTHON;
  const std::string dir = temp_dir("run");
  std::ofstream(dir + "/s.toml") << "[grain]\nshape = \"cube\"\nsize_m = 0.01\ncount = 2\nplacement = \"stack\"\n"
                                    "[container]\ncylinder = false\n[deposition]\nenabled = false\n"
                                    "[time]\ndt = 1e-4\nmax_steps = 50\n[output]\nvtk_every = 20\n"
                                    "[solver]\nbrute_force_pairs = true\n";
  const auto r = crush::test::run_crushbench("run " + dir + "/s.toml --out " + dir + "/out");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  int code = -1;
  const std::string pvd = dir + "/out/series.pvd", last = dir + "/out/" + vtk_frame_name("grains", 50);
  const nlohmann::json j = read_back({pvd, last}, code);
  ASSERT_EQ(code, 0) << j.dump();
  EXPECT_EQ(j[pvd]["datasets"], 6);  // frames 20, 40 and the final 50, two parts each
  EXPECT_TRUE(j[pvd]["files_missing"].empty());
  EXPECT_EQ(j[last]["points"], 16);
  EXPECT_EQ(j[last]["polys"], 12);
}

}  // namespace
}  // namespace crush::io
