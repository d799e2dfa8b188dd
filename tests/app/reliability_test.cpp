// Issue 16 (reliability), each case through the real binary: resuming a finished run leaves its outputs
// as they were; a checkpoint of another scene is refused; scenes that would never end, or whose geometry or
// time step cannot give a meaningful run, are refused before the run (exit 2, one line naming the keys,
// no output folder); a grain leaving the container or a non-finite state ends the run as a named failure
// (exit 1, "complete": false); SIGTERM during the build stops at once; too many threads are clamped; a
// damaged FCLIB file gives exit 2 and one line.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <thread>

#include <nlohmann/json.hpp>

#include "app/cli_test_util.h"
#include "app/io/checkpoint.h"
#include "app/io/progress.h"
#include "app/io/run_checks.h"
#include "app/io/scene_file.h"
#include "solver/scene/containment.h"
#include "solver/scene/simulation.h"

namespace {

namespace fs = std::filesystem;
using crush::test::count_lines;
using crush::test::read_file;
using crush::test::run_crushbench;
using crush::test::Spawned;
using crush::test::spawn_crushbench;
using crush::test::wait_for;

std::string temp_dir(const std::string& name) {
  const fs::path d = fs::path(CRUSHBENCH_BINARY_DIR) / "io_test_tmp" / ("rel_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

std::string write(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
  return path;
}

nlohmann::json summary(const std::string& dir) { return nlohmann::json::parse(read_file(dir + "/summary.json")); }

std::string data(const std::string& name) { return std::string(CRUSHBENCH_SOURCE_DIR) + "/tests/app/data/" + name; }
std::string scene(const std::string& name) { return std::string(CRUSHBENCH_SOURCE_DIR) + "/data/scenes/" + name; }

// Every file under `dir` with its contents.
std::map<std::string, std::string> contents(const std::string& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out[fs::relative(e.path(), dir).string()] = read_file(e.path().string());
  return out;
}

// Three 2 cm cubes stacked on the bottom plate, 120 steps, checkpoints every 40.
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
checkpoint_every = 40
[solver]
brute_force_pairs = true
)";

TEST(Reliability, ResumeOfAFinishedRunLeavesEveryOutputAsItWas) {
  const std::string dir = temp_dir("resume_finished");
  const std::string sc = write(dir + "/cubes.toml", kCubes);
  ASSERT_EQ(run_crushbench("run " + sc + " --out " + dir + "/out").exit_code, 0);
  const auto before = contents(dir + "/out");
  ASSERT_GT(count_lines(before.at("contacts_final.csv")), 1);
  for (const char* extra : {"", " --set time.max_steps=100", " --set time.max_steps=120"}) {
    const auto r = run_crushbench("run --resume " + dir + "/out" + extra);
    EXPECT_EQ(r.exit_code, 0) << extra << ": " << r.err;
    EXPECT_NE(r.err.find("already complete"), std::string::npos) << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << r.err;
    EXPECT_EQ(contents(dir + "/out"), before) << extra;
  }
  // A larger limit still continues the run (the outputs then are those of the longer run).
  const auto r = run_crushbench("run --resume " + dir + "/out --set time.max_steps=160");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(summary(dir + "/out")["steps"], 160);
  EXPECT_TRUE(summary(dir + "/out")["complete"].get<bool>());
}

TEST(Reliability, CheckpointOfAnotherSceneIsRefusedNamingTheKeys) {
  const std::string dir = temp_dir("other_scene");
  const std::string a = write(dir + "/a.toml", kCubes);
  std::string other = kCubes;
  other.replace(other.find("seed = 3"), 8, "seed = 4");
  other.replace(other.find("max_steps = 120"), 15, "max_steps = 80");
  const std::string b = write(dir + "/b.toml", other + "friction = 0.5\n");
  ASSERT_EQ(run_crushbench("run " + a + " --out " + dir + "/a --set time.max_steps=40").exit_code, 0);
  ASSERT_EQ(run_crushbench("run " + b + " --out " + dir + "/b").exit_code, 0);
  fs::copy_file(dir + "/b/checkpoint.bin", dir + "/a/checkpoint.bin", fs::copy_options::overwrite_existing);
  const auto before = contents(dir + "/a");
  const auto r = run_crushbench("run --resume " + dir + "/a --set time.max_steps=120");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("another scene"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("seed"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("solver.friction"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("time.max_steps"), std::string::npos) << r.err;  // limits may change on resume
  EXPECT_EQ(contents(dir + "/a"), before);
}

struct Refused {
  std::string args;
  std::vector<std::string> names;
};

void expect_refused_before_the_run(const std::vector<Refused>& cases, const std::string& dir) {
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const std::string out = dir + "/out" + std::to_string(i);
    const auto r = run_crushbench("run " + cases[i].args + " --out " + out);
    EXPECT_EQ(r.exit_code, 2) << cases[i].args << ": " << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << cases[i].args << ": " << r.err;
    for (const std::string& n : cases[i].names) EXPECT_NE(r.err.find(n), std::string::npos) << cases[i].args << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << cases[i].args;
  }
}

TEST(Reliability, ScenesThatWouldNeverEndAreRefusedBeforeTheRun) {
  const std::string dir = temp_dir("never_end");
  expect_refused_before_the_run(
      {
          {data("empty_scene.toml"), {"no stop can trigger", "no stop is set", "time.max_steps"}},
          {data("plate_never_moves.toml"), {"no stop can trigger", "stop.h_m", "loading.rate"}},
          {scene("single_grain_ci.toml") + " --set loading.rate=0", {"stop.h_m", "loading.rate"}},
          {data("first_break_without_breakage.toml"), {"stop.first_break", "breakage.enabled"}},
          {scene("single_grain_ci.toml") + " --set time.dt=1e-320", {"time.dt", "at least 1e-09 s"}},
          {scene("single_grain_ci.toml") + " --set grain.count=2147483647", {"grain.count", "2147483647"}},
          {scene("single_grain_ci.toml") + " --set grain.vertices=2147483647", {"grain.vertices"}},
      },
      dir);
}

TEST(Reliability, ImpossibleScenesAreRefusedBeforeTheRun) {
  const std::string dir = temp_dir("impossible");
  expect_refused_before_the_run(
      {
          {scene("single_grain_ci.toml") + " --set container.cylinder_radius_m=0.001",
           {"container.cylinder_radius_m", "0.001", "cannot fit"}},
          {scene("single_grain_ci.toml") + " --set time.dt=1.0", {"time.dt", "too large"}},
          {scene("packed_bed_ci.toml") + " --set deposition.dt=0.5", {"deposition.dt", "too large"}},
          {scene("single_grain_ci.toml") + " --set grain.density=1e308", {"grain.density", "1e+308"}},
          {data("plate_inside_grain.toml"), {"loading.h0_m", "0.05", "inside"}},
      },
      dir);
}

TEST(Reliability, EveryShippedSceneStillPassesThePreRunChecks) {
  // The CI runs them: each must have a stop that can trigger, and get past the geometric checks (run here
  // for one step).
  const std::string dir = temp_dir("shipped");
  int n = 0;
  for (const auto& e : fs::recursive_directory_iterator(std::string(CRUSHBENCH_SOURCE_DIR) + "/data/scenes")) {
    if (e.path().extension() != ".toml") continue;
    try {
      const crush::Scene s = crush::io::load_scene_file(e.path().string());
      crush::io::validate_scene(s, "scene");
      crush::io::check_scene_runnable(s, "scene " + e.path().string());
    } catch (const crush::io::SceneError& err) {
      ADD_FAILURE() << err.what();
    }
    const std::string out = dir + "/o" + std::to_string(n++);
    const auto r = run_crushbench("run " + e.path().string() + " --out " + out + " --set time.max_steps=1");
    EXPECT_EQ(r.exit_code, 0) << e.path() << ": " << r.err;
  }
  EXPECT_GE(n, 10);
}

// Resumes `dir` from its checkpoint after `edit` changed the first body: the run must end as a named
// failure, exit 1, "complete": false.
nlohmann::json resume_doctored(const std::string& dir, const std::function<void(crush::Body&)>& edit,
                               std::string& err) {
  crush::io::Checkpoint ck;
  std::string why;
  EXPECT_EQ(crush::io::read_checkpoint(dir + "/checkpoint.bin", ck, why), crush::io::CheckpointStatus::kOk) << why;
  edit(ck.bodies.at(0));
  EXPECT_EQ(crush::io::write_checkpoint(dir + "/checkpoint.bin", ck), crush::io::CheckpointStatus::kOk);
  const auto r = run_crushbench("run --resume " + dir + " --set time.max_steps=200");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  err = r.err;
  return summary(dir);
}

TEST(Reliability, AGrainLeavingTheContainerIsANamedFailure) {
  const std::string dir = temp_dir("outside");
  std::string with_cylinder = kCubes;
  with_cylinder.replace(with_cylinder.find("cylinder = false"), 16, "cylinder_radius_m = 0.05");
  const std::string sc = write(dir + "/cubes.toml", with_cylinder);
  ASSERT_EQ(run_crushbench("run " + sc + " --out " + dir + "/out --set time.max_steps=40").exit_code, 0);
  std::string err;
  const auto j = resume_doctored(dir + "/out", [](crush::Body& b) { b.pose.translation.x() = 0.5; }, err);
  EXPECT_FALSE(j["complete"].get<bool>());
  EXPECT_EQ(j["status"], "grain_outside_container");
  EXPECT_EQ(j["stop_reason"], "grain_outside_container");
  EXPECT_NE(j["failure"].get<std::string>().find("left the cylinder"), std::string::npos) << j["failure"];
  EXPECT_NE(err.find("container.cylinder_radius_m"), std::string::npos) << err;
}

TEST(Reliability, ANonFiniteStateIsANamedFailure) {
  const std::string dir = temp_dir("nonfinite");
  const std::string sc = write(dir + "/cubes.toml", kCubes);
  ASSERT_EQ(run_crushbench("run " + sc + " --out " + dir + "/out --set time.max_steps=40").exit_code, 0);
  std::string err;
  // A finite spin whose products overflow in the first step (an infinite velocity in the checkpoint is now
  // refused on load, item 8, so the non-finite state has to arise inside the run).
  const auto j = resume_doctored(
      dir + "/out", [](crush::Body& b) { b.angular_velocity = crush::Vec3(1e308, 1e308, 1e308); }, err);
  EXPECT_FALSE(j["complete"].get<bool>());
  EXPECT_EQ(j["status"], "non_finite_state");
  EXPECT_NE(err.find("non-finite"), std::string::npos) << err;
}

TEST(Reliability, ContainmentFindsTheGrainThatLeft) {
  crush::Scene s;
  s.grain.shape = crush::GrainShape::kCube;
  s.grain.size_m = 0.01;
  s.deposition.enabled = false;
  s.time.dt = 1e-4;
  s.solver.brute_force_pairs = true;
  crush::BuildResult b = crush::Simulation::build(s);
  ASSERT_TRUE(b.ok()) << b.message;
  crush::Simulation& sim = *b.simulation;
  EXPECT_EQ(crush::first_grain_outside(sim.world()), -1);
  sim.step();
  EXPECT_EQ(sim.status(), crush::RunStatus::kRunning);
  sim.mutable_world().mutable_bodies()[0].pose.translation.z() = -1.0;  // through the bottom plate
  EXPECT_EQ(crush::first_grain_outside(sim.world()), 0);
  EXPECT_NE(crush::describe_grain_outside(sim.world()).find("bottom plate"), std::string::npos);
  sim.step();
  EXPECT_EQ(sim.status(), crush::RunStatus::kGrainOutside);
  EXPECT_TRUE(crush::is_failure(sim.status()));
}

TEST(Reliability, SigtermDuringALongBuildStopsAtOnce) {
  const std::string dir = temp_dir("sigterm_build");
  // 200 000 grains: drawing their hulls takes minutes.
  const Spawned p = spawn_crushbench({"run", scene("packed_bed_ci.toml"), "--out", dir + "/out", "--set",
                                      "grain.count=200000", "--set", "container.cylinder_radius_m=2.0"},
                                     dir + "/log");
  ASSERT_GT(p.pid, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  kill(p.pid, SIGTERM);
  const int status = wait_for(p.pid, 10.0);
  ASSERT_NE(status, -1) << "still building 10 s after SIGTERM";
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 143) << read_file(dir + "/log.err");
  EXPECT_FALSE(fs::exists(dir + "/out/summary.json"));
}

TEST(Reliability, SigtermInsideALongStepStopsWithinTheGrace) {
  const std::string dir = temp_dir("sigterm_step");
  const Spawned p = spawn_crushbench({"run", data("long_step.toml"), "--out", dir + "/out"}, dir + "/log");
  ASSERT_GT(p.pid, 0);
  // The folder's scene.toml is written just before the loop starts its first (endless) step.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (std::chrono::steady_clock::now() < deadline && !fs::exists(dir + "/out/scene.toml"))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  kill(p.pid, SIGTERM);
  const int status = wait_for(p.pid, 20.0);
  ASSERT_NE(status, -1) << "still inside the step 20 s after SIGTERM";
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 143) << read_file(dir + "/log.err");
  EXPECT_NE(read_file(dir + "/log.err").find("did not end within 5 s"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir + "/out/summary.json"));  // nothing passed off as a result
}

TEST(Reliability, ThreadsAboveTheProcessorsAreClampedWithANote) {
  const std::string dir = temp_dir("threads");
  const std::string sc = write(dir + "/cubes.toml", kCubes);
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = run_crushbench("run " + sc + " --out " + dir + "/out --set solver.threads=1000");
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("solver.threads = 1000"), std::string::npos) << r.err;
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_LT(s, 20.0);
  const auto one = run_crushbench("run " + sc + " --out " + dir + "/one");
  ASSERT_EQ(one.exit_code, 0) << one.err;
  EXPECT_EQ(summary(dir + "/out")["bodies"], summary(dir + "/one")["bodies"]);
}

TEST(Reliability, ProgressIsLoggedAtALowRateWhenStderrIsNotATerminal) {
  crush::Scene s;
  s.grain.shape = crush::GrainShape::kCube;
  s.grain.size_m = 0.01;
  s.deposition.enabled = false;
  s.time.dt = 1e-4;
  s.time.max_steps = 100;
  s.solver.brute_force_pairs = true;
  crush::BuildResult b = crush::Simulation::build(s);
  ASSERT_TRUE(b.ok()) << b.message;
  crush::io::ProgressLine line(true, false);
  testing::internal::CaptureStderr();
  line.update(*b.simulation, 1.0);
  line.update(*b.simulation, crush::io::kLogIntervalSeconds - 1.0);
  line.update(*b.simulation, crush::io::kLogIntervalSeconds + 0.5);
  line.update(*b.simulation, crush::io::kLogIntervalSeconds + 2.0);
  line.finish();
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(count_lines(err), 1) << err;
  EXPECT_EQ(err.find('\r'), std::string::npos) << err;
}

TEST(Reliability, DamagedFclibFileExitsTwoWithOneLine) {
  // A byte-mutated FCLIB file on which libfclib printed its own error and called exit(1).
  const std::string f = data("fclib_damaged_exits.hdf5");
  const auto r = run_crushbench("fclib-solve " + f + " --siconos none");
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(f), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("reader_failed"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

// Item 6: a misspelt --case or a missing --reductions folder is refused by name with the valid names;
// reduction-sweep passes validate's one line on (no traceback) and refuses path separators in its names.
TEST(Reliability, ValidateRefusesAnUnknownCaseAndAMissingReductionsFolder) {
  const std::string dir = temp_dir("validate_names");
  const auto c = run_crushbench("validate --tier ci --case nonexistent_case --out " + dir + "/out");
  EXPECT_EQ(c.exit_code, 2) << c.err;
  EXPECT_EQ(count_lines(c.err), 1) << c.err;
  EXPECT_NE(c.err.find("--case 'nonexistent_case'"), std::string::npos) << c.err;
  EXPECT_NE(c.err.find("strength_scaling"), std::string::npos) << c.err;  // the list of valid names
  EXPECT_FALSE(fs::exists(dir + "/out"));
  const auto r = run_crushbench("validate --tier ci --case strength_scaling --reductions /nonexistent --out " + dir +
                                "/out");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("--reductions '/nonexistent'"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir + "/out"));
}

TEST(Reliability, ReductionSweepGivesOneLineForABadCaseAndRefusesPathSeparators) {
  const std::string dir = temp_dir("sweep_names");
  const std::string sweep = std::string(CRUSHBENCH_SOURCE_DIR) + "/scripts/reduction-sweep --build " +
                            CRUSHBENCH_BINARY_DIR + " --scene single --key grain.vertices --out " + dir + "/out";
  const auto c = crush::test::run_command(sweep + " --case strength_scalin --values 14");
  EXPECT_EQ(c.exit_code, 2) << c.err;
  EXPECT_EQ(count_lines(c.err), 1) << c.err;
  EXPECT_EQ(c.err.find("Traceback"), std::string::npos) << c.err;
  EXPECT_NE(c.err.find("strength_scalin"), std::string::npos) << c.err;
  const auto v = crush::test::run_command(sweep + " --case strength_scaling --values ../../x");
  EXPECT_EQ(v.exit_code, 2) << v.err;
  EXPECT_EQ(count_lines(v.err), 1) << v.err;
  EXPECT_NE(v.err.find("../../x"), std::string::npos) << v.err;
  EXPECT_FALSE(fs::exists(dir + "/out/grain.vertices=../../x"));
  EXPECT_FALSE(fs::exists(dir + "/x"));
}

// reduction-sweep --bootstrap: intervals over realisations from resampled records, resampled within strata
// (realisations that differ only by their seed). strength_scaling's realisations are grains of three sizes:
// resampled across sizes, the force exponent of a replicate would be anything (measured: -0.2 to 0.1);
// within them it stays near the smoke tier's 1.00 (a slope of 12 grains over a factor 4 in size, standard
// error ~0.05: the bounds 0.7 and 1.3 are ~6 of them). A negative count is refused by name.
TEST(Reliability, ReductionSweepBootstrapResamplesWithinStrata) {
  const std::string dir = temp_dir("sweep_bootstrap");
  const std::string sweep = std::string(CRUSHBENCH_SOURCE_DIR) + "/scripts/reduction-sweep --build " +
                            CRUSHBENCH_BINARY_DIR + " --case strength_scaling --scene single --tier smoke" +
                            " --key grain.vertices --values 14,20 --reference 20 --out " + dir + "/out";
  const auto bad = crush::test::run_command(sweep + " --bootstrap -1");
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_EQ(count_lines(bad.err), 1) << bad.err;
  EXPECT_NE(bad.err.find("--bootstrap -1"), std::string::npos) << bad.err;
  const auto r = crush::test::run_command(sweep + " --bootstrap 4");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream f(dir + "/out/reductions_strength_scaling_grain.vertices.json");
  const nlohmann::json j = nlohmann::json::parse(f);
  EXPECT_EQ(j["bootstrap"], 4);
  const auto& e = j["statistics"]["strength_scaling.force_exponent"];
  ASSERT_EQ(e["bootstrap_ci95"].size(), 2U);
  for (int v = 0; v < 2; ++v) {
    const auto& ci = e["bootstrap_ci95"][v];
    ASSERT_TRUE(ci.is_array()) << e.dump();
    EXPECT_LE(ci[0].get<double>(), ci[1].get<double>());
    EXPECT_GT(ci[0].get<double>(), 0.7) << e.dump();
    EXPECT_LT(ci[1].get<double>(), 1.3) << e.dump();
    EXPECT_GE(e["bootstrap_sd"][v].get<double>(), 0.0);
  }
  // The replicates are kept per value, four each.
  std::ifstream b(dir + "/out/grain.vertices=14/bootstrap.json");
  const nlohmann::json kept = nlohmann::json::parse(b);
  EXPECT_EQ(kept["replicates"], 4);
  EXPECT_EQ(kept["statistics"]["strength_scaling.force_exponent"].size(), 4U);
}

TEST(Reliability, BenchCompareRefusesAMachineNameWithPathSeparators) {
  const std::string dir = temp_dir("bench_machine");
  const auto r = crush::test::run_command(std::string(CRUSHBENCH_SOURCE_DIR) + "/scripts/bench-compare --machine ../../" +
                                          "rel_bench_machine_X --new " + write(dir + "/new.json", "{}") + " --keep");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("--machine '../../rel_bench_machine_X'"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(fs::path(CRUSHBENCH_SOURCE_DIR) / "rel_bench_machine_X"));
}

// Item 5: one seed range [0, 2^63-1] for every --seed and every realisation seed; outside it exit 2, one
// line naming the value (no clamping of a too large value, no wrap of -1), nothing written.
TEST(Reliability, SeedsOutsideTheOneRangeAreRefused) {
  const std::string dir = temp_dir("seeds");
  const std::string sc = write(dir + "/cubes.toml", kCubes);
  const struct {
    std::string args;
    std::string value;
  } cases[] = {
      {"run " + sc + " --out " + dir + "/out --seed 99999999999999999999999", "99999999999999999999999"},
      {"run " + sc + " --out " + dir + "/out --seed 9223372036854775808", "9223372036854775808"},
      {"run " + sc + " --out " + dir + "/out --seed -1", "-1"},
      {"ensemble " + sc + " --realizations 2 --out " + dir + "/out --seed -1", "-1"},
      {"grain --seed -1 --json", "-1"},
      {"grain --seed 18446744073709551615 --json", "18446744073709551615"},
      {"contact-check --seed -1 --pairs 1 --json " + dir + "/out/c.json", "-1"},
      {"contact-stability --seed 99999999999999999999999 --pairs 1 --json " + dir + "/out/s.json",
       "99999999999999999999999"},
  };
  for (const auto& c : cases) {
    const auto r = run_crushbench(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << ": " << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find("--seed"), std::string::npos) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find("'" + c.value + "'"), std::string::npos) << c.args << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir + "/out")) << c.args;
  }
  // An ensemble whose last realisation seed S + N - 1 would leave the range is refused before it runs.
  const auto e = run_crushbench("ensemble " + sc + " --realizations 2 --out " + dir + "/out --seed 9223372036854775807");
  EXPECT_EQ(e.exit_code, 2) << e.err;
  EXPECT_EQ(count_lines(e.err), 1) << e.err;
  EXPECT_NE(e.err.find("9223372036854775807"), std::string::npos) << e.err;
  EXPECT_FALSE(fs::exists(dir + "/out"));
}

// Item 8: a checkpoint whose contents were changed and whose checksum was recomputed is checked on load as
// strictly as a scene file: NaN positions, a non-positive mass, an RNG draw count of 2^62 (which would hang
// the replay) or a negative step count are refused, exit 2 with one line naming the field, nothing written.
TEST(Reliability, ChangedCheckpointWithARecomputedChecksumIsRefusedNamingTheField) {
  const std::string dir = temp_dir("checkpoint_state");
  const std::string sc = write(dir + "/cubes.toml", kCubes);
  const std::string out = dir + "/out";
  ASSERT_EQ(run_crushbench("run " + sc + " --out " + out + " --set time.max_steps=40").exit_code, 0);
  crush::io::Checkpoint good;
  std::string why;
  ASSERT_EQ(crush::io::read_checkpoint(out + "/checkpoint.bin", good, why), crush::io::CheckpointStatus::kOk) << why;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const struct {
    std::function<void(crush::io::Checkpoint&)> change;
    std::string must_mention;
  } cases[] = {
      {[&](crush::io::Checkpoint& c) { c.bodies[0].pose.translation.x() = nan; }, "position not finite"},
      {[&](crush::io::Checkpoint& c) { c.bodies[1].velocity.z() = nan; }, "velocity not finite"},
      {[](crush::io::Checkpoint& c) { c.bodies[0].mass = -1.0; }, "mass = -1"},
      {[](crush::io::Checkpoint& c) { c.bodies[2].mass = 0.0; }, "mass = 0"},
      {[](crush::io::Checkpoint& c) { c.sim.rng_state_draws = std::uint64_t{1} << 62; }, "sim.rng_state_draws"},
      {[](crush::io::Checkpoint& c) { c.world.steps = -5; }, "world.steps = -5"},
      {[&](crush::io::Checkpoint& c) { c.world.time = nan; }, "world.time"},
  };
  for (const auto& k : cases) {
    crush::io::Checkpoint c = good;
    k.change(c);
    ASSERT_EQ(crush::io::write_checkpoint(out + "/checkpoint.bin", c), crush::io::CheckpointStatus::kOk);
    const auto before = contents(out);
    const auto r = run_crushbench("run --resume " + out + " --set time.max_steps=120");
    EXPECT_EQ(r.exit_code, 2) << k.must_mention << ": " << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("state out of range"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(k.must_mention), std::string::npos) << r.err;
    EXPECT_EQ(contents(out), before) << k.must_mention;
  }
  // The unchanged state, encoded again, still resumes.
  ASSERT_EQ(crush::io::write_checkpoint(out + "/checkpoint.bin", good), crush::io::CheckpointStatus::kOk);
  const auto r = run_crushbench("run --resume " + out + " --set time.max_steps=120");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(summary(out)["steps"], 120);
}

// Item 7: a link at DIR/timeseries.csv is replaced, its target never written; a second run into a used
// folder removes the first run's outputs (snapshots, vtk/) and keeps other files; stale temporaries of a
// killed process are removed on the next start; two snapshot loads with the same short tag get two files.
TEST(Reliability, RunOutputsNeverWriteThroughLinksNorMixTwoRuns) {
  const std::string dir = temp_dir("files");
  const std::string sc = write(dir + "/cubes.toml", kCubes);
  const std::string out = dir + "/out";
  fs::create_directories(out + "/vtk");
  const std::string target = write(dir + "/precious.txt", "keep me\n");
  fs::create_symlink(target, out + "/timeseries.csv");
  write(out + "/fragments_h0.0100m.csv", "old run\n");
  write(out + "/vtk/grains_00000007.vtp", "old frame\n");
  write(out + "/notes.txt", "mine\n");
  write(out + "/checkpoint.bin.tmp.999999999", "stale");
  const auto r = run_crushbench("run " + sc + " --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_file(target), "keep me\n");
  EXPECT_FALSE(fs::is_symlink(out + "/timeseries.csv"));
  EXPECT_GT(count_lines(read_file(out + "/timeseries.csv")), 1);
  EXPECT_FALSE(fs::exists(out + "/fragments_h0.0100m.csv"));
  EXPECT_FALSE(fs::exists(out + "/vtk/grains_00000007.vtp"));
  EXPECT_FALSE(fs::exists(out + "/checkpoint.bin.tmp.999999999"));
  EXPECT_EQ(read_file(out + "/notes.txt"), "mine\n");
  // A stale temporary is also removed by --resume.
  write(out + "/summary.json.tmp.999999999", "stale");
  EXPECT_EQ(run_crushbench("run --resume " + out + " --set time.max_steps=160").exit_code, 0);
  EXPECT_FALSE(fs::exists(out + "/summary.json.tmp.999999999"));
}

// Item 9: an output that cannot be written (here a folder in the way of timeseries.csv, as a read-only or
// full disk would) is a named failure with the path, exit 1, not "internal error"; time.max_steps = 0 is
// refused (it took one step); a --set value with a newline gives one line; grain.vertices is bounded.
TEST(Reliability, SmallerCasesOfItemNine) {
  const std::string dir = temp_dir("item9");
  const std::string sc = write(dir + "/cubes.toml", kCubes);
  fs::create_directories(dir + "/blocked/timeseries.csv");
  const auto w = run_crushbench("run " + sc + " --out " + dir + "/blocked --quiet");
  EXPECT_EQ(w.exit_code, 1) << w.err;
  EXPECT_EQ(count_lines(w.err), 1) << w.err;
  EXPECT_EQ(w.err.find("internal error"), std::string::npos) << w.err;
  EXPECT_NE(w.err.find(dir + "/blocked/timeseries.csv"), std::string::npos) << w.err;
  const std::vector<Refused> refused = {
      {sc + " --set time.max_steps=0", {"time.max_steps", "0"}},
      {sc + " --set 'time.dt=1e-4\nx'", {"time.dt", "\\x0a"}},
      {sc + " --set grain.vertices=2147483647", {"grain.vertices", "2147483647"}},
  };
  expect_refused_before_the_run(refused, dir);
}

}  // namespace
