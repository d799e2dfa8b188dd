// crushbench run through the real binary: outputs and their row counts, snapshots by height and by
// load, resume bit identity, SIGINT/SIGTERM handling, non-finite state, and bad input.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "app/cli_test_util.h"
#include "app/io/progress.h"
#include "app/io/scene_file.h"
#include "reference/fclib_io.h"

namespace {

namespace fs = std::filesystem;
using crush::test::read_file;
using crush::test::run_crushbench;
using crush::test::Spawned;
using crush::test::spawn_crushbench;
using crush::test::wait_for;

std::string temp_dir(const std::string& name) {
  const fs::path d = fs::path(CRUSHBENCH_BINARY_DIR) / "io_test_tmp" / ("run_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

std::string write(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
  return path;
}

nlohmann::json summary(const std::string& dir) { return nlohmann::json::parse(read_file(dir + "/summary.json")); }

int lines_in(const std::string& path) { return crush::test::count_lines(read_file(path)); }

// Three cubes of 2 cm stacked on the bottom plate, no cylinder, brute-force pairs: 120 steps.
constexpr const char* kCubes = R"(name = "three cubes"
seed = 3
[grain]
shape = "cube"
size_m = 0.01
count = 3
placement = "stack"
[container]
cylinder = false
[deposition]
enabled = false
[time]
dt = 1e-4
max_steps = 120
[output]
timeseries_every = 10
vtk_every = 40
checkpoint_every = 40
[solver]
brute_force_pairs = true
warm_start = false
)";

TEST(CmdRun, WritesEveryOutput) {
  const std::string dir = temp_dir("outputs");
  const std::string scene = write(dir + "/cubes.toml", kCubes);
  const auto r = run_crushbench("run " + scene + " --out " + dir + "/out");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");  // stderr is not a terminal: no progress line
  const std::string out = dir + "/out";
  const auto j = summary(out);
  EXPECT_TRUE(j["complete"].get<bool>());
  EXPECT_EQ(j["status"], "max_steps");
  EXPECT_EQ(j["steps"], 120);
  EXPECT_EQ(j["seed"], 3);
  std::string version = run_crushbench("--version").out;
  while (!version.empty() && (version.back() == '\n' || version.back() == ' ')) version.pop_back();
  EXPECT_FALSE(version.empty());
  EXPECT_NE(version.find(j["version"].get<std::string>()), std::string::npos) << version;
  EXPECT_EQ(j["scene"]["grain"]["count"], 3);
  EXPECT_EQ(j["scene"]["time"]["dt"], 1e-4);
  EXPECT_EQ(j["bodies"].size(), 3u);
  EXPECT_EQ(j["counts"]["grains"], 3);
  EXPECT_GT(j["solver"]["total_gs_iterations"].get<long>(), 0);
  EXPECT_EQ(j["solver"]["steps_counted"], 120);
  EXPECT_TRUE(j["first_break"].is_null());
  EXPECT_GT(j["wall_time_s"].get<double>(), 0.0);
  EXPECT_NEAR(j["simulated_time_s"].get<double>(), 0.012, 1e-12);
  // Rows at steps 10, 20, ..., 120 after the header.
  EXPECT_EQ(lines_in(out + "/timeseries.csv"), 13);
  EXPECT_EQ(lines_in(out + "/fragments_final.csv"), 4);
  EXPECT_EQ(lines_in(out + "/contacts_final.csv"), 4);  // bottom-0, 0-1, 1-2
  for (const char* f : {"vtk/grains_00000040.vtp", "vtk/grains_00000120.vtp", "vtk/forces_00000080.vtp", "series.pvd",
                        "checkpoint.bin"})
    EXPECT_TRUE(fs::exists(out + "/" + f)) << f;
  for (const auto& e : fs::recursive_directory_iterator(out))
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
}

TEST(CmdRun, SnapshotsByHeightAndByLoad) {
  const std::string dir = temp_dir("snapshots");
  // One cube under a plate descending at 0.1 m/s from 2 mm above it; stop before the plate touches.
  const std::string base = R"([grain]
shape = "cube"
size_m = 0.01
[container]
cylinder = false
[deposition]
enabled = false
[time]
dt = 1e-4
[output]
timeseries_every = 10
[solver]
brute_force_pairs = true
)";
  const std::string h = write(dir + "/h.toml", base + "[loading]\nmode = \"displacement\"\nrate = 0.1\n[stop]\nh_m = 0.021\n");
  auto r = run_crushbench("run " + h + " --out " + dir + "/h --set \"output.snapshot_h_m=[0.0215, 0.001]\"");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(summary(dir + "/h")["status"], "stop_height");
  EXPECT_LE(summary(dir + "/h")["plate"]["height_m"].get<double>(), 0.021);
  EXPECT_TRUE(fs::exists(dir + "/h/fragments_h0.0215m.csv"));
  EXPECT_TRUE(fs::exists(dir + "/h/contacts_h0.0215m.csv"));
  EXPECT_FALSE(fs::exists(dir + "/h/fragments_h0.0010m.csv"));  // never reached
  EXPECT_EQ(lines_in(dir + "/h/fragments_h0.0215m.csv"), 2);
  // Force-controlled plate, F = 1000 N/s t: 2 N after 20 steps, stop at 3 N.
  const std::string f = write(dir + "/f.toml", base + "[loading]\nmode = \"force\"\nrate = 1000.0\n[stop]\nforce_N = 3.0\n" +
                                                   "[output.x]\n");
  r = run_crushbench("run " + f + " --out " + dir + "/f");
  EXPECT_EQ(r.exit_code, 2);  // [output.x] is not a key: refused
  write(dir + "/f.toml", base + "[loading]\nmode = \"force\"\nrate = 1000.0\n[stop]\nforce_N = 3.0\n");
  r = run_crushbench("run " + f + " --out " + dir + "/f --set \"output.snapshot_force_N=[2.0]\"");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(summary(dir + "/f")["status"], "stop_force");
  EXPECT_TRUE(fs::exists(dir + "/f/fragments_F2N.csv"));
  EXPECT_TRUE(fs::exists(dir + "/f/contacts_F2N.csv"));
}

void expect_same_bodies(const nlohmann::json& a, const nlohmann::json& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i)
    for (const char* k : {"id", "generation", "position", "orientation_wxyz", "velocity", "angular_velocity", "volume_m3"})
      EXPECT_EQ(a[i][k], b[i][k]) << "body " << i << " " << k;  // JSON doubles round-trip: equal means same bits
}

// Run 120 steps straight; run 40 (a max_steps override, checkpoint at 40), resume to 120: the final
// bodies, solver statistics and timeseries are the same bits (warm_start = false in kCubes).
TEST(CmdRun, ResumeIsBitIdentical) {
  const std::string dir = temp_dir("resume");
  const std::string scene = write(dir + "/cubes.toml", kCubes);
  ASSERT_EQ(run_crushbench("run " + scene + " --out " + dir + "/straight --quiet").exit_code, 0);
  auto r = run_crushbench("run " + scene + " --out " + dir + "/split --set time.max_steps=40");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(summary(dir + "/split")["steps"], 40);
  r = run_crushbench("run --resume " + dir + "/split --set time.max_steps=120");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");  // no warnings: every shape restored exactly, warm start off
  const auto a = summary(dir + "/straight"), b = summary(dir + "/split");
  EXPECT_EQ(b["steps"], 120);
  EXPECT_TRUE(b["complete"].get<bool>());
  expect_same_bodies(a["bodies"], b["bodies"]);
  EXPECT_EQ(a["solver"], b["solver"]);
  EXPECT_EQ(read_file(dir + "/straight/timeseries.csv"), read_file(dir + "/split/timeseries.csv"));
  EXPECT_EQ(read_file(dir + "/straight/series.pvd"), read_file(dir + "/split/series.pvd"));
  EXPECT_EQ(read_file(dir + "/straight/contacts_final.csv"), read_file(dir + "/split/contacts_final.csv"));
}

// The same with warm start on: the checkpoint holds the warm-start impulses and common-plane caches.
TEST(CmdRun, ResumeWithWarmStartIsBitIdentical) {
  const std::string dir = temp_dir("resume_warm");
  const std::string scene = write(dir + "/cubes.toml", kCubes);
  ASSERT_EQ(run_crushbench("run " + scene + " --out " + dir + "/straight --quiet --set solver.warm_start=true").exit_code,
            0);
  auto r = run_crushbench("run " + scene + " --out " + dir + "/split --set time.max_steps=40 --set solver.warm_start=true");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_crushbench("run --resume " + dir + "/split --set time.max_steps=120");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const auto a = summary(dir + "/straight"), b = summary(dir + "/split");
  EXPECT_EQ(b["steps"], 120);
  expect_same_bodies(a["bodies"], b["bodies"]);
  EXPECT_EQ(a["solver"], b["solver"]);
  EXPECT_EQ(read_file(dir + "/straight/timeseries.csv"), read_file(dir + "/split/timeseries.csv"));
}

// A scene that would run for hours: one cube resting on the plate, no step limit reachable.
constexpr const char* kLong = R"([grain]
shape = "cube"
size_m = 0.01
[container]
cylinder = false
[deposition]
enabled = false
[time]
dt = 1e-4
max_steps = 100000000
[output]
timeseries_every = 20
[solver]
brute_force_pairs = true
warm_start = false
)";

void interrupt_and_resume(int sig, int expected_exit, const std::string& name, bool compare_with_straight_run) {
  const std::string dir = temp_dir(name);
  const std::string scene = write(dir + "/long.toml", kLong);
  const std::string out = dir + "/out";
  const Spawned p = spawn_crushbench({"run", scene, "--out", out}, dir + "/log");
  ASSERT_GT(p.pid, 0);
  // Wait until the loop runs (a first timeseries row is written after the handlers are installed).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < deadline && lines_in(out + "/timeseries.csv") < 2)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  kill(p.pid, sig);
  const int status = wait_for(p.pid, 30.0);
  ASSERT_NE(status, -1) << "crushbench did not stop after the signal";
  ASSERT_TRUE(WIFEXITED(status)) << "killed by the signal instead of handling it";
  EXPECT_EQ(WEXITSTATUS(status), expected_exit) << read_file(dir + "/log.err");
  EXPECT_TRUE(fs::exists(out + "/checkpoint.bin"));
  const auto j = summary(out);
  EXPECT_FALSE(j["complete"].get<bool>());
  EXPECT_EQ(j["status"], "interrupted");
  const long steps = j["steps"].get<long>();
  EXPECT_GT(steps, 0);
  // The interrupted run resumes where it stopped and completes a few steps later.
  const auto r = run_crushbench("run --resume " + out + " --set time.max_steps=" + std::to_string(steps + 25));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto k = summary(out);
  EXPECT_TRUE(k["complete"].get<bool>());
  EXPECT_EQ(k["status"], "max_steps");
  EXPECT_EQ(k["steps"], steps + 25);
  if (!compare_with_straight_run) return;
  // Interrupted wherever the signal fell, resumed: the same bits as a run that was never interrupted.
  const auto s = run_crushbench("run " + scene + " --out " + dir + "/straight --set time.max_steps=" +
                                std::to_string(steps + 25));
  ASSERT_EQ(s.exit_code, 0) << s.err;
  expect_same_bodies(summary(dir + "/straight")["bodies"], k["bodies"]);
  EXPECT_EQ(summary(dir + "/straight")["solver"], k["solver"]);
  EXPECT_EQ(read_file(dir + "/straight/timeseries.csv"), read_file(out + "/timeseries.csv"));
}

TEST(CmdRun, SigintWritesCheckpointAndIncompleteSummary) { interrupt_and_resume(SIGINT, 130, "sigint", true); }
TEST(CmdRun, SigtermWritesCheckpointAndIncompleteSummary) { interrupt_and_resume(SIGTERM, 143, "sigterm", false); }

// This scene ran into a non-finite state (exit 1); its time step is now refused before the run against the
// scene's time scales (issue 16). The non-finite state during a run: reliability_test.cpp.
TEST(CmdRun, OverflowingSceneIsRefusedBeforeTheRun) {
  const std::string dir = temp_dir("nonfinite");
  // g = -1e308 m/s^2 and dt = 1 s: the velocity overflows to -inf in the second step.
  const std::string scene = write(dir + "/nf.toml", R"([grain]
shape = "cube"
size_m = 0.01
[container]
cylinder = false
bottom_plate = false
gravity = [0.0, 0.0, -1e308]
[deposition]
enabled = false
[time]
dt = 1.0
max_steps = 100
[output]
checkpoint_every = 1
[solver]
brute_force_pairs = true
)");
  const auto r = run_crushbench("run " + scene + " --out " + dir + "/out");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(crush::test::count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("key 'time.dt' = 1"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir + "/out"));
}

TEST(CmdRun, SeedOverride) {
  const std::string dir = temp_dir("seed");
  const std::string scene = write(dir + "/cubes.toml", kCubes);
  const auto r = run_crushbench("run " + scene + " --out " + dir + "/o --seed 17 --set time.max_steps=5");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(summary(dir + "/o")["seed"], 17);
  EXPECT_EQ(summary(dir + "/o")["scene"]["seed"], 17);
}

TEST(CmdRun, BadInvocationsExitTwoWithoutOutput) {
  const std::string dir = temp_dir("bad");
  const std::string scene = write(dir + "/cubes.toml", kCubes);
  struct Case {
    std::string args, expect;
  };
  const Case cases[] = {
      {"run", "give a SCENE file or --resume DIR"},
      {"run " + scene, "--out DIR is required"},
      {"run --resume " + dir + "/nothing", "not_found"},
      {"run " + scene + " --resume " + dir, "either SCENE or --resume"},
      {"run " + scene + " --out " + dir + "/o1 --set grain.placement=random --set container.cylinder=true --set "
           "container.cylinder_radius_m=0.001",
       "cannot build the simulation (placement_failed)"},
      {"run " + scene + " --out " + dir + "/o2 --seed -1", "--seed"},
  };
  for (const Case& c : cases) {
    const auto r = run_crushbench(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.err;
    EXPECT_EQ(crush::test::count_lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.expect << "\n" << r.err;
  }
  EXPECT_FALSE(fs::exists(dir + "/o1"));
  EXPECT_FALSE(fs::exists(dir + "/o2"));
  // A damaged checkpoint is bad input too.
  fs::create_directories(dir + "/damaged");
  write(dir + "/damaged/checkpoint.bin", "CRUSHCKP but not really");
  const auto r = run_crushbench("run --resume " + dir + "/damaged");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_FALSE(fs::exists(dir + "/damaged/summary.json"));
}

// output.export_fclib: the problems of the listed steps as FCLIB files (global form) that read back (3 cubes
// resting: 14 to 16 contact points).
TEST(CmdRun, ExportsFclibProblems) {
  const std::string dir = temp_dir("fclib");
  const std::string scene = write(dir + "/cubes.toml", kCubes);
  const auto r = run_crushbench("run " + scene + " --out " + dir + "/o --set time.max_steps=12 --set output.export_fclib=true "
                                "--set \"output.export_fclib_steps=[5, 10]\"");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"/o/fclib/step_00000005.hdf5", "/o/fclib/step_00000010.hdf5"}) {
    // The world's problems are written in the global form (M, H, w): read back, they convert to the local
    // form and to the body form the world solves.
    const crush::FclibFile file = crush::read_fclib(dir + f);
    ASSERT_EQ(file.status, crush::FclibStatus::kOk) << f;
    EXPECT_EQ(file.form, crush::FclibForm::kGlobal) << f;
    const crush::FrictionContactProblem& p = file.problem;
    EXPECT_FALSE(p.body_form.empty()) << f;
    EXPECT_GT(p.contacts, 0) << f;
    EXPECT_EQ(p.q.size(), 3 * p.contacts);
    EXPECT_EQ(static_cast<int>(p.mu.size()), p.contacts);
  }
  EXPECT_FALSE(fs::exists(dir + "/o/fclib/step_00000012.hdf5"));
}

// The progress line's fraction and text (the line itself is drawn only on a terminal).
TEST(Progress, FractionToTheNearestStop) {
  crush::Scene sc;
  sc.grain.shape = crush::GrainShape::kCube;
  sc.grain.size_m = 0.01;
  sc.container.cylinder = false;
  sc.deposition.enabled = false;
  sc.time.dt = 1e-4;
  sc.time.max_steps = 200;
  sc.solver.brute_force_pairs = true;
  crush::BuildResult built = crush::Simulation::build(sc);
  ASSERT_EQ(built.status, crush::BuildStatus::kOk) << built.message;
  std::unique_ptr<crush::Simulation> sim = std::move(built.simulation);
  for (int i = 0; i < 50; ++i) sim->step();
  EXPECT_DOUBLE_EQ(crush::io::stop_fraction(*sim), 0.25);
  const std::string text = crush::io::progress_text(*sim, 2.0);
  EXPECT_NE(text.find("25%"), std::string::npos) << text;
  EXPECT_NE(text.find("grains 1"), std::string::npos) << text;
  EXPECT_NE(text.find("ETA 00:06"), std::string::npos) << text;  // 2 s for a quarter: 6 s to go
  EXPECT_EQ(text.find('\n'), std::string::npos);
  sc.time.max_steps = -1;  // no criterion gives a fraction
  built = crush::Simulation::build(sc);
  ASSERT_EQ(built.status, crush::BuildStatus::kOk) << built.message;
  sim = std::move(built.simulation);
  EXPECT_LT(crush::io::stop_fraction(*sim), 0.0);
  EXPECT_NE(crush::io::progress_text(*sim, 1.0).find("--%"), std::string::npos);
}

}  // namespace
