// Scene files: every key and type, defaults, include, --set, round trips to TOML/JSON, and every class
// of bad input (through the real binary: exit code 2, one line naming key and value, no output).
#include "app/io/scene_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>

#include "app/cli_test_util.h"
#include "solver/breakage/breakage_rule.h"

namespace crush::io {
namespace {

namespace fs = std::filesystem;

std::string temp_dir(const std::string& name) {
  const fs::path d = fs::path(CRUSHBENCH_BINARY_DIR) / "io_test_tmp" / ("scene_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

std::string write(const std::string& dir, const std::string& name, const std::string& text) {
  const std::string p = dir + "/" + name;
  std::ofstream(p) << text;
  return p;
}

Scene parse(const std::string& text) {
  Scene s;
  apply_scene_toml(s, text, "scene test.toml", "", false);
  return s;
}

std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

std::string override_error(const std::string& assignment) {
  Scene s;
  try {
    apply_override(s, assignment);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(SceneFile, EmptyFileGivesTheDefaults) {
  const Scene s = parse("");
  EXPECT_EQ(scene_to_toml(s), scene_to_toml(Scene{}));
  EXPECT_EQ(s.grain.vertices, 30);
  EXPECT_EQ(s.time.dt, 5e-5);
  EXPECT_EQ(s.breakage.rule, "paper");
}

// Every key with a non-default value of its type.
constexpr const char* kAllKeys = R"(
name = "all keys"
seed = 42
units = "si"
[grain]
shape = "box"
vertices = 12
half_axes = [1.5, 1, 0.5]
size_m = 0.01
size_spread = 0.2
density = 2000
count = 2
placement = "explicit"
positions = [[0.0, 0.0, 0.1], [0.0, 0.0, 0.3]]
initial_velocity = [0.1, -0.2, 0.3]
random_orientation = false
[container]
bottom_plate = false
cylinder = false
cylinder_radius_m = 0.2
friction_cylinder = 0.1
friction_plate = 0.5
gravity = [0.0, -1.0, -9.0]
[loading]
mode = "force"
rate = 1200.0
plate_mass_kg = 3.0
machine_stiffness = 2.5e6
h0_m = 0.05
gap_m = 0.001
force_offset_N = 10.0
[time]
dt = 1e-4
theta = 0.75
max_time = inf
max_steps = 1000
[deposition]
enabled = false
max_time = 0.5
kinetic_energy_per_grain = 1e-6
settle_steps = 7
dt = 2e-4
gs_tolerance = 1e-3
gs_max_iterations = 77
method = "prox_newton"
[breakage]
enabled = true
rule = "random_pf"
sigma_C = 1e7
sigma_T = 2e6
sigma_S = 3e6
d0 = 0.04
weibull_m = 5.0
pf = 0.3
beta = 2.0
diameter = "centroid"
lever = "branch"
min_volume_m3 = 1e-9
max_generation = 10
max_fragments = 5000
rigid_velocity_inheritance = true
params = {pf_min = 0.1, pf_max = 0.9}
[stop]
h_m = 0.02
force_N = 5e4
first_break = true
kinetic_energy_J = 1e-7
min_time = 0.1
[output]
timeseries_every = 5
snapshot_h_m = [0.03, 0.02]
snapshot_force_N = [1000.0, 2000.0, 54000.0]
vtk_every = 10
checkpoint_every = 20
export_fclib = true
export_fclib_steps = [1, 5, 9]
[solver]
friction = 0.4
gs_tolerance = 1e-6
gs_max_iterations = 300
contact_margin = 0.1
brute_force_pairs = true
warm_start = false
threads = 2
overlap_recovery = 0.25
method = "prox_newton"
gs_order = "forward"
newton_warmup_tolerance = 1e-3
newton_warmup_sweeps = 12
newton_max_iterations = 150
newton_inner = "augmented_lagrangian"
newton_anderson_memory = 7
)";

TEST(SceneFile, EveryKeyIsRead) {
  const Scene s = parse(kAllKeys);
  EXPECT_EQ(s.name, "all keys");
  EXPECT_EQ(s.seed, 42u);
  EXPECT_EQ(s.grain.shape, GrainShape::kBox);
  EXPECT_EQ(s.grain.vertices, 12);
  EXPECT_EQ(s.grain.half_axes, Vec3(1.5, 1.0, 0.5));  // an integer is accepted for a number
  EXPECT_EQ(s.grain.size_m, 0.01);
  EXPECT_EQ(s.grain.size_spread, 0.2);
  EXPECT_EQ(s.grain.density, 2000.0);
  EXPECT_EQ(s.grain.count, 2);
  EXPECT_EQ(s.grain.placement, Placement::kExplicit);
  ASSERT_EQ(s.grain.positions.size(), 2u);
  EXPECT_EQ(s.grain.positions[1], Vec3(0.0, 0.0, 0.3));
  EXPECT_EQ(s.grain.initial_velocity, Vec3(0.1, -0.2, 0.3));
  EXPECT_FALSE(s.grain.random_orientation);
  EXPECT_FALSE(s.container.bottom_plate);
  EXPECT_FALSE(s.container.cylinder);
  EXPECT_EQ(s.container.cylinder_radius_m, 0.2);
  EXPECT_EQ(s.container.friction_cylinder, 0.1);
  EXPECT_EQ(s.container.friction_plate, 0.5);
  EXPECT_EQ(s.container.gravity, Vec3(0.0, -1.0, -9.0));
  EXPECT_EQ(s.loading.mode, LoadingMode::kForce);
  EXPECT_EQ(s.loading.rate, 1200.0);
  EXPECT_EQ(s.loading.plate_mass_kg, 3.0);
  EXPECT_EQ(s.loading.machine_stiffness, 2.5e6);
  EXPECT_EQ(s.loading.h0_m, 0.05);
  EXPECT_EQ(s.loading.gap_m, 0.001);
  EXPECT_EQ(s.loading.force_offset_N, 10.0);
  EXPECT_EQ(s.time.dt, 1e-4);
  EXPECT_EQ(s.time.theta, 0.75);
  EXPECT_TRUE(std::isinf(s.time.max_time));
  EXPECT_EQ(s.time.max_steps, 1000);
  EXPECT_FALSE(s.deposition.enabled);
  EXPECT_EQ(s.deposition.max_time, 0.5);
  EXPECT_EQ(s.deposition.kinetic_energy_per_grain, 1e-6);
  EXPECT_EQ(s.deposition.settle_steps, 7);
  EXPECT_EQ(s.deposition.dt, 2e-4);
  EXPECT_EQ(s.deposition.gs_tolerance, 1e-3);
  EXPECT_EQ(s.deposition.gs_max_iterations, 77);
  EXPECT_EQ(s.deposition.method, DepositionMethod::kProxNewton);
  EXPECT_TRUE(s.breakage.enabled);
  EXPECT_EQ(s.breakage.rule, "random_pf");
  EXPECT_EQ(s.breakage.sigma_C, 1e7);
  EXPECT_EQ(s.breakage.sigma_T, 2e6);
  EXPECT_EQ(s.breakage.sigma_S, 3e6);
  EXPECT_EQ(s.breakage.d0, 0.04);
  EXPECT_EQ(s.breakage.weibull_m, 5.0);
  EXPECT_EQ(s.breakage.pf, 0.3);
  EXPECT_EQ(s.breakage.params, (std::map<std::string, double>{{"pf_min", 0.1}, {"pf_max", 0.9}}));
  EXPECT_EQ(s.breakage.beta, 2.0);
  EXPECT_EQ(s.breakage.diameter, DiameterMeasure::kCentroid);
  EXPECT_EQ(s.breakage.lever, StressLever::kBranch);
  EXPECT_EQ(s.breakage.min_volume_m3, 1e-9);
  EXPECT_EQ(s.breakage.max_generation, 10);
  EXPECT_EQ(s.breakage.max_fragments, 5000);
  EXPECT_TRUE(s.breakage.rigid_velocity_inheritance);
  EXPECT_EQ(s.stop.h_m, 0.02);
  EXPECT_EQ(s.stop.force_N, 5e4);
  EXPECT_TRUE(s.stop.first_break);
  EXPECT_EQ(s.stop.kinetic_energy_J, 1e-7);
  EXPECT_EQ(s.stop.min_time, 0.1);
  EXPECT_EQ(s.output.timeseries_every, 5);
  EXPECT_EQ(s.output.snapshot_h_m, (std::vector<double>{0.03, 0.02}));
  EXPECT_EQ(s.output.snapshot_force_N, (std::vector<double>{1000.0, 2000.0, 54000.0}));
  EXPECT_EQ(s.output.vtk_every, 10);
  EXPECT_EQ(s.output.checkpoint_every, 20);
  EXPECT_TRUE(s.output.export_fclib);
  EXPECT_EQ(s.output.export_fclib_steps, (std::vector<std::int64_t>{1, 5, 9}));
  EXPECT_EQ(s.solver.friction, 0.4);
  EXPECT_EQ(s.solver.gs_tolerance, 1e-6);
  EXPECT_EQ(s.solver.gs_max_iterations, 300);
  EXPECT_EQ(s.solver.contact_margin, 0.1);
  EXPECT_TRUE(s.solver.brute_force_pairs);
  EXPECT_FALSE(s.solver.warm_start);
  EXPECT_EQ(s.solver.threads, 2);
  EXPECT_EQ(s.solver.overlap_recovery, 0.25);
  EXPECT_EQ(s.solver.method, FrictionMethod::kProxNewton);
  EXPECT_EQ(s.solver.gs_order, SweepOrder::kForward);
  EXPECT_EQ(s.solver.newton_warmup_tolerance, 1e-3);
  EXPECT_EQ(s.solver.newton_warmup_sweeps, 12);
  EXPECT_EQ(s.solver.newton_max_iterations, 150);
  EXPECT_EQ(s.solver.newton_inner, BodyInnerSolver::kPrimalAugmentedLagrangian);
  EXPECT_EQ(s.solver.newton_anderson_memory, 7);
  EXPECT_NO_THROW(validate_scene(s, "scene test.toml"));
}

TEST(SceneFile, TheKeyTableCoversEveryKeyOfTheTestAbove) {
  // kAllKeys sets every key once: its key count equals the table's, so a new Scene field needs both.
  int lines_with_keys = 0;
  std::istringstream in(kAllKeys);
  for (std::string line; std::getline(in, line);)
    if (line.find(" = ") != std::string::npos) ++lines_with_keys;
  EXPECT_EQ(lines_with_keys, static_cast<int>(scene_keys().size()));
}

// The key reference: every key documented, its documented default the Scene default (it reads back to
// the same scene and passes the key's own check), and docs/scene_keys.md the generated text, so the
// documentation cannot drift from the table.
TEST(SceneKeys, EveryKeyDocumentedWithItsDefault) {
  const std::string defaults = scene_to_toml(Scene{});
  for (const SceneKeyDoc& k : scene_keys()) {
    EXPECT_FALSE(k.type.empty()) << k.key;
    EXPECT_FALSE(k.accepted.empty()) << k.key;
    EXPECT_FALSE(k.unit.empty()) << k.key;
    EXPECT_GT(k.meaning.size(), 8u) << k.key;
    EXPECT_EQ(k.meaning.find('\n'), std::string::npos) << k.key;
    Scene s;
    EXPECT_NO_THROW(apply_override(s, k.key + "=" + k.default_value)) << k.key << " = " << k.default_value;
    EXPECT_EQ(scene_to_toml(s), defaults) << k.key;
  }
  const std::string md = scene_keys_markdown();
  for (const SceneKeyDoc& k : scene_keys()) EXPECT_NE(md.find("| `" + k.key + "` |"), std::string::npos) << k.key;
  EXPECT_NE(md.find("| `loading.h0_m` | number | `-1.0` | finite | m | start height of the top plate above the "
                    "bottom; <= 0: loading.gap_m above the deposit |"),
            std::string::npos);
}

TEST(SceneKeys, TheDocsFileIsTheGeneratedReference) {
  const std::string path = std::string(CRUSHBENCH_SOURCE_DIR) + "/docs/scene_keys.md";
  EXPECT_EQ(test::read_file(path), scene_keys_markdown())
      << path << " is out of date: regenerate it with `build/crushbench keys > docs/scene_keys.md`";
}

TEST(SceneKeys, TheKeysCommandPrintsTheReference) {
  const test::CliResult r = test::run_crushbench("keys");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(r.out, scene_keys_markdown());
}

TEST(SceneFile, TomlRoundTripIsBitExact) {
  Scene s = parse(kAllKeys);
  s.time.dt = 0.1 + 0.2;  // 0.30000000000000004: needs 17 digits
  s.grain.size_m = 1.0 / 3.0;
  s.loading.force_offset_N = -0.0;
  s.container.gravity = Vec3(std::nextafter(1.0, 2.0), -5e-324, 1e308);
  s.seed = std::numeric_limits<std::int64_t>::max();
  const std::string text = scene_to_toml(s);
  const Scene back = parse(text);
  EXPECT_EQ(scene_to_toml(back), text);
  EXPECT_TRUE(same_bits(back.time.dt, s.time.dt));
  EXPECT_TRUE(same_bits(back.grain.size_m, s.grain.size_m));
  EXPECT_TRUE(same_bits(back.loading.force_offset_N, -0.0));
  for (int k = 0; k < 3; ++k) EXPECT_TRUE(same_bits(back.container.gravity[k], s.container.gravity[k]));
  EXPECT_EQ(back.seed, s.seed);
  EXPECT_TRUE(std::isinf(back.time.max_time));
}

TEST(SceneFile, JsonHasEveryKeyInItsTable) {
  const Scene s = parse(kAllKeys);
  const nlohmann::json j = scene_to_json(s);
  for (const SceneKeyDoc& k : scene_keys()) {
    const auto dot = k.key.find('.');
    if (dot == std::string::npos) EXPECT_TRUE(j.contains(k.key)) << k.key;
    else EXPECT_TRUE(j[k.key.substr(0, dot)].contains(k.key.substr(dot + 1))) << k.key;
  }
  EXPECT_EQ(j["grain"]["shape"], "box");
  EXPECT_EQ(j["time"]["dt"], 1e-4);
  EXPECT_TRUE(j["time"]["max_time"].is_null());  // inf has no JSON form
  EXPECT_EQ(j["grain"]["positions"][1][2], 0.3);
  EXPECT_EQ(j["breakage"]["rule"], "random_pf");
}

TEST(SceneFile, IncludeLoadsTheBaseFirst) {
  const std::string dir = temp_dir("include");
  fs::create_directories(dir + "/sub");
  write(dir, "sub/base.toml", "name = \"base\"\n[grain]\ncount = 5\nvertices = 20\n[time]\ndt = 1e-3\n");
  const std::string p = write(dir, "ci.toml", "include = \"sub/base.toml\"\n[grain]\ncount = 2\n");
  const Scene s = load_scene_file(p);
  EXPECT_EQ(s.name, "base");
  EXPECT_EQ(s.grain.count, 2);      // the including file wins
  EXPECT_EQ(s.grain.vertices, 20);  // from the base
  EXPECT_EQ(s.time.dt, 1e-3);
}

// Issue 16: an include resolves only inside the including scene's folder tree (links resolved).
TEST(SceneFile, IncludeOutsideTheScenesFolderIsRefused) {
  const std::string dir = temp_dir("include_outside");
  fs::create_directories(dir + "/scenes");
  write(dir, "outside.toml", "[grain]\ncount = 2\n");
  fs::create_symlink(dir + "/outside.toml", dir + "/scenes/link.toml");
  for (const std::string inc : {std::string("/etc/passwd"), std::string("../outside.toml"), dir + "/outside.toml",
                                std::string("link.toml")}) {
    const std::string p = write(dir, "scenes/s.toml", "include = \"" + inc + "\"\n");
    try {
      load_scene_file(p);
      FAIL() << inc;
    } catch (const SceneError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("include"), std::string::npos) << m;
      EXPECT_NE(m.find("outside the scene's folder"), std::string::npos) << m;
      EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    }
  }
}

TEST(SceneFile, IncludeErrors) {
  const std::string dir = temp_dir("include_errors");
  write(dir, "a.toml", "include = \"b.toml\"\n");
  write(dir, "b.toml", "include = \"a.toml\"\n");  // a cycle is a nested include: refused
  try {
    load_scene_file(dir + "/a.toml");
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("nested include"), std::string::npos) << e.what();
  }
  write(dir, "c.toml", "include = \"missing.toml\"\n");
  try {
    load_scene_file(dir + "/c.toml");
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("not found"), std::string::npos) << e.what();
  }
  write(dir, "d.toml", "include = 3\n");
  EXPECT_THROW(load_scene_file(dir + "/d.toml"), SceneError);
  write(dir, "base_bad.toml", "[time]\ndt = 0\n");
  write(dir, "e.toml", "include = \"base_bad.toml\"\n");
  try {
    load_scene_file(dir + "/e.toml");
    FAIL();
  } catch (const SceneError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("included from"), std::string::npos) << m;
    EXPECT_NE(m.find("'time.dt' = 0"), std::string::npos) << m;
  }
}

TEST(SceneFile, SetOverrides) {
  Scene s;
  apply_override(s, "time.dt=1e-4");
  EXPECT_EQ(s.time.dt, 1e-4);
  apply_override(s, "grain.half_axes=[1.0,1.0,1.0]");
  EXPECT_EQ(s.grain.half_axes, Vec3(1.0, 1.0, 1.0));
  apply_override(s, "breakage.rule=\"random_pf\"");
  EXPECT_EQ(s.breakage.rule, "random_pf");
  apply_override(s, "breakage.rule=never");  // a bare word is a string
  EXPECT_EQ(s.breakage.rule, "never");
  apply_override(s, "solver.gs_order=coloured");
  EXPECT_EQ(s.solver.gs_order, SweepOrder::kColoured);
  apply_override(s, "name=my scene 2");
  EXPECT_EQ(s.name, "my scene 2");
  apply_override(s, "name=123");  // a string key takes the text even when it reads as a number
  EXPECT_EQ(s.name, "123");
  apply_override(s, "grain.shape=cube");
  EXPECT_EQ(s.grain.shape, GrainShape::kCube);
  apply_override(s, "solver.warm_start=false");
  EXPECT_FALSE(s.solver.warm_start);
  apply_override(s, "output.snapshot_h_m=[0.03, 0.025]");
  EXPECT_EQ(s.output.snapshot_h_m, (std::vector<double>{0.03, 0.025}));
  apply_override(s, "grain.positions=[[0,0,1]]");
  EXPECT_EQ(s.grain.positions.at(0), Vec3(0, 0, 1));
  apply_override(s, "time.max_steps=-1");
  EXPECT_EQ(s.time.max_steps, -1);
  apply_override(s, "seed=7");
  EXPECT_EQ(s.seed, 7u);
}

TEST(SceneFile, SetErrors) {
  EXPECT_NE(override_error("grain.vertex=3").find("unknown key 'grain.vertex' (did you mean 'grain.vertices'?)"),
            std::string::npos);
  EXPECT_NE(override_error("time.dt").find("expected key=value"), std::string::npos);
  EXPECT_NE(override_error("=3").find("expected key=value"), std::string::npos);
  EXPECT_NE(override_error("time.dt=fast").find("key 'time.dt' = \"fast\": expected a number"), std::string::npos);
  EXPECT_NE(override_error("include=x.toml").find("only allowed in a scene file"), std::string::npos);
  EXPECT_NE(override_error("grain=3").find("unknown key 'grain'"), std::string::npos);
  EXPECT_NE(override_error("solver.threads=0").find("key 'solver.threads' = 0"), std::string::npos);
  // Far more threads than any machine has is refused before OpenMP sees it (it crashed libgomp).
  EXPECT_NE(override_error("solver.threads=100000").find("key 'solver.threads' = 100000"), std::string::npos);
  EXPECT_NE(override_error("breakage.rule=nope").find("rules: paper"), std::string::npos);
}

struct BadCase {
  const char* text;
  const char* expect;  // a part of the one-line message
};

TEST(SceneFile, BadValuesNameKeyAndValue) {
  const BadCase cases[] = {
      {"[grain]\nvertex = 30\n", "unknown key 'grain.vertex' (did you mean 'grain.vertices'?)"},
      {"[time]\nfriction = 0.3\n", "unknown key 'time.friction' (did you mean 'solver.friction'?)"},
      {"colour = 1\n", "unknown key 'colour'"},
      {"[grains]\ncount = 1\n", "unknown key 'grains'"},
      {"[grain.extra]\nx = 1\n", "unknown key 'grain.extra'"},
      {"grain = 3\n", "key 'grain' = 3: expected a table"},
      {"[time]\ndt = -0.001\n", "key 'time.dt' = -0.001: must be finite and > 0"},
      {"[time]\ndt = 0\n", "key 'time.dt' = 0: must be finite and > 0"},
      {"[time]\ndt = nan\n", "key 'time.dt' = nan"},
      {"[time]\ntheta = 0.3\n", "key 'time.theta' = 0.3: must be in [0.5, 1]"},
      {"[time]\nmax_time = 0.0\n", "key 'time.max_time' = 0.0"},
      {"[time]\nmax_steps = 1.5\n", "key 'time.max_steps' = 1.5: expected an integer"},
      {"[grain]\nhalf_axes = [1.0, nan, 1.0]\n", "key 'grain.half_axes' = [1.0, nan, 1.0]: must be finite and > 0"},
      {"[grain]\nhalf_axes = [1.0, 1.0]\n", "key 'grain.half_axes' = [1.0, 1.0]: expected an array of 3 numbers"},
      {"[grain]\nhalf_axes = 1.0\n", "key 'grain.half_axes' = 1.0: expected an array of 3 numbers"},
      {"[grain]\nvertices = \"thirty\"\n", "key 'grain.vertices' = \"thirty\": expected an integer"},
      {"[grain]\nvertices = 30.0\n", "key 'grain.vertices' = 30.0: expected an integer"},
      {"[grain]\nvertices = 3\n", "key 'grain.vertices' = 3: must be in [4, 100000]"},
      {"[grain]\nvertices = 2147483647\n", "key 'grain.vertices' = 2147483647: must be in [4, 100000]"},
      {"[grain]\nvertices = 10000000000\n", "key 'grain.vertices' = 10000000000"},
      {"[grain]\ncount = 0\n", "key 'grain.count' = 0: must be in [1, 1000000]"},
      {"[grain]\ncount = 2147483647\n", "key 'grain.count' = 2147483647: must be in [1, 1000000]"},
      {"[grain]\nsize_m = -0.01\n", "key 'grain.size_m' = -0.01"},
      {"[grain]\nsize_spread = 1.0\n", "key 'grain.size_spread' = 1.0: must be in [0, 1)"},
      {"[grain]\ndensity = inf\n", "key 'grain.density' = inf"},
      {"[grain]\nshape = \"sphere\"\n", "key 'grain.shape' = \"sphere\": must be one of \"random_hull\", \"cube\", \"box\""},
      {"[grain]\nshape = 1\n", "key 'grain.shape' = 1: expected a string"},
      {"[grain]\nplacement = \"line\"\n", "must be one of \"centre\", \"random\", \"stack\", \"explicit\""},
      {"[grain]\npositions = [1, 2, 3]\n", "key 'grain.positions' = [1, 2, 3]: expected an array of [x, y, z] arrays"},
      {"[grain]\npositions = [[0, 0, inf]]\n", "each coordinate must be finite"},
      {"[grain]\ninitial_velocity = [0, 0, nan]\n", "key 'grain.initial_velocity' = [0, 0, nan]: must be finite"},
      {"[grain]\nrandom_orientation = 1\n", "key 'grain.random_orientation' = 1: expected a boolean"},
      {"[container]\ngravity = [0, 0, -inf]\n", "key 'container.gravity'"},
      {"[container]\ncylinder_radius_m = 0\n", "key 'container.cylinder_radius_m' = 0"},
      {"[container]\nfriction_cylinder = -0.1\n", "key 'container.friction_cylinder' = -0.1: must be finite and >= 0"},
      {"[loading]\nmode = \"speed\"\n", "must be one of \"none\", \"displacement\", \"force\""},
      {"[loading]\nplate_mass_kg = 0\n", "key 'loading.plate_mass_kg' = 0"},
      {"[loading]\nrate = -1\n", "key 'loading.rate' = -1"},
      {"[breakage]\nrule = \"foo\"\n", "key 'breakage.rule' = \"foo\": unknown breakage rule (rules: paper"},
      {"[breakage]\ndiameter = \"volume\"\n", "key 'breakage.diameter' = \"volume\": must be one of \"circumscribed\", \"centroid\""},
      {"[breakage]\npf = 1.0\n", "key 'breakage.pf' = 1.0: must be in (0, 1)"},
      {"[breakage]\nsigma_C = 0\n", "key 'breakage.sigma_C' = 0"},
      {"[breakage]\nweibull_m = -3\n", "key 'breakage.weibull_m' = -3"},
      {"[stop]\nh_m = nan\n", "key 'stop.h_m' = nan: must be finite"},
      {"[stop]\nfirst_break = \"yes\"\n", "key 'stop.first_break' = \"yes\": expected a boolean"},
      {"[output]\ntimeseries_every = 0\n", "key 'output.timeseries_every' = 0"},
      {"[output]\nvtk_every = -1\n", "key 'output.vtk_every' = -1"},
      {"[output]\nsnapshot_h_m = [0.03, -0.01]\n", "key 'output.snapshot_h_m' = [0.03, -0.01]: each value"},
      {"[output]\nsnapshot_force_N = 5\n", "expected an array of numbers"},
      {"[output]\nexport_fclib_steps = [1, -2]\n", "each step must be >= 0"},
      {"[solver]\ngs_tolerance = 0\n", "key 'solver.gs_tolerance' = 0"},
      {"[solver]\nthreads = 0\n", "key 'solver.threads' = 0"},
      {"[solver]\noverlap_recovery = 2\n", "key 'solver.overlap_recovery' = 2: must be in [0, 1]"},
      {"units = \"cgs\"\n", "key 'units' = \"cgs\": must be \"si\""},
      {"seed = -1\n", "key 'seed' = -1"},
      {"name = \"\"\n", "key 'name' = \"\""},
      {"[time\ndt = 1\n", "TOML syntax error at line 1"},
      {"[time]\ndt = 1e-4\ndt = 2e-4\n", "TOML syntax error at line 3"},
  };
  for (const BadCase& c : cases) {
    const std::string e = error_of(c.text);
    EXPECT_NE(e.find(c.expect), std::string::npos) << "input: " << c.text << "\nmessage: " << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
    EXPECT_EQ(e.rfind("scene test.toml: ", 0), 0u) << e;
  }
}

TEST(SceneFile, CrossKeyChecks) {
  Scene s;
  s.grain.placement = Placement::kExplicit;
  s.grain.count = 2;
  s.grain.positions = {Vec3::Zero()};
  EXPECT_THROW(validate_scene(s, "scene x"), SceneError);
  s.grain.positions.push_back(Vec3::UnitZ());
  EXPECT_NO_THROW(validate_scene(s, "scene x"));
  s.grain.positions.push_back(Vec3::UnitX());  // more positions than grains
  EXPECT_THROW(validate_scene(s, "scene x"), SceneError);
  Scene t;
  t.stop.h_m = 0.02;  // a height stop without a plate can never hold
  EXPECT_THROW(validate_scene(t, "scene x"), SceneError);
  t.loading.mode = LoadingMode::kDisplacement;
  EXPECT_NO_THROW(validate_scene(t, "scene x"));
}

TEST(SceneFile, MissingFile) {
  try {
    load_scene_file("/nonexistent/x.toml");
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_STREQ(e.what(), "scene file '/nonexistent/x.toml' not found");
  }
}

TEST(SceneFile, EditDistance) {
  EXPECT_EQ(edit_distance("", ""), 0);
  EXPECT_EQ(edit_distance("abc", ""), 3);
  EXPECT_EQ(edit_distance("grain.vertex", "grain.vertices"), 3);  // x -> i, then insert c, e, s
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3);
}

// The registered rules as the reader lists them (from the registry: a new rule does not break this test).
std::string rule_list() {
  std::string list;
  for (const std::string& r : breakage_rule_names()) list += (list.empty() ? "" : ", ") + r;
  return list;
}

// Through the real binary: exit code 2, exactly one line on stderr naming key and value, and no output
// folder created.
TEST(SceneFileCli, BadInputExitsTwoWithOneLineAndNoOutput) {
  const std::string dir = temp_dir("cli_bad");
  struct Case {
    std::string file_text;  // empty: no file
    std::string extra;
    std::string expect;
  };
  const Case cases[] = {
      {"[grain]\nvertex = 3\n", "", "unknown key 'grain.vertex' (did you mean 'grain.vertices'?)"},
      {"[time]\ndt = -0.001\n", "", "key 'time.dt' = -0.001: must be finite and > 0"},
      {"[grain]\nhalf_axes = [1.0, nan, 1.0]\n", "", "key 'grain.half_axes' = [1.0, nan, 1.0]: must be finite and > 0"},
      {"[grain]\nvertices = \"thirty\"\n", "", "key 'grain.vertices' = \"thirty\": expected an integer"},
      {"units = \"imperial\"\n", "", "key 'units' = \"imperial\": must be \"si\""},
      {"[breakage]\nrule = \"foo\"\n", "", "unknown breakage rule (rules: " + rule_list() + ")"},
      {"[grain]\nshape = \"sphere\"\n", "", "must be one of \"random_hull\", \"cube\", \"box\""},
      {"[time]\ndt = \n", "", "TOML syntax error at line 2"},
      {"", "", "scene file '" + dir + "/case.toml' not found"},
      {"[time]\ndt = 1e-4\n", "--set grain.vertex=3", "--set 'grain.vertex=3': unknown key 'grain.vertex'"},
      {"[time]\ndt = 1e-4\n", "--set time.dt=-1", "key 'time.dt' = -1: must be finite and > 0"},
      {"[time]\ndt = 1e-4\n", "--set breakage.rule=nope", "key 'breakage.rule' = \"nope\": unknown breakage rule"},
      {"[breakage]\nparams = {pf_max = 0.9}\n", "",
       "key 'breakage.params.pf_max' = 0.9: rule \"paper\" declares no parameter 'pf_max' (its parameters: none)"},
      {"[breakage]\nrule = \"random_pf\"\n[breakage.params]\npf_max = 1.5\n", "",
       "key 'breakage.params.pf_max' = 1.5: must be in (0, 1]"},
      {"[breakage]\nrule = \"random_pf\"\n", "--set breakage.params.pf_mx=0.5",
       "key 'breakage.params.pf_mx' = 0.5: rule \"random_pf\" declares no parameter 'pf_mx' (its parameters: pf_min, "
       "pf_max)"},
      {"[breakage]\nrule = \"random_pf\"\n", "--set breakage.params.pf_min=low",
       "key 'breakage.params.pf_min' = low: expected a number"},
      {"[breakage]\nrule = \"random_pf\"\n[breakage.params]\npf_min = 0.6\n", "--set breakage.params.pf_max=0.4",
       "key 'breakage.params' = {pf_max = 0.4, pf_min = 0.6}: pf_min must be below pf_max (rule \"random_pf\")"},
  };
  int k = 0;
  for (const Case& c : cases) {
    const std::string scene = dir + "/case.toml";
    fs::remove(scene);
    if (!c.file_text.empty()) write(dir, "case.toml", c.file_text);
    const std::string out = dir + "/out" + std::to_string(k++);
    const auto r = crush::test::run_crushbench("run " + scene + " --out " + out + " " + c.extra);
    EXPECT_EQ(r.exit_code, 2) << c.expect << "\n" << r.err;
    EXPECT_EQ(crush::test::count_lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << "expected: " << c.expect << "\nstderr: " << r.err;
    EXPECT_FALSE(fs::exists(out)) << "output folder created on bad input: " << out;
  }
}

// [breakage.params]: a table in the file (or dotted --set keys) merges onto the included one; names and
// ranges are those the scene's rule declares, checked once the rule is known (a later key may set it).
TEST(SceneFile, RuleParametersAreCheckedAgainstTheRulesDeclaration) {
  const std::string dir = temp_dir("rule_params");
  write(dir, "base.toml", "[breakage]\nrule = \"random_pf\"\n[breakage.params]\npf_min = 0.2\n");
  const std::string p = write(dir, "s.toml", "include = \"base.toml\"\n[breakage.params]\npf_max = 0.8\n");
  Scene s = resolve_scene(p, {"breakage.params.pf_min=0.25"}, nullptr);
  EXPECT_EQ(s.breakage.params, (std::map<std::string, double>{{"pf_min", 0.25}, {"pf_max", 0.8}}));
  // Round trip through the resolved TOML (checkpoints, records), and omitted when empty.
  Scene back;
  apply_scene_toml(back, scene_to_toml(s), "resolved", "", false);
  EXPECT_EQ(back.breakage.params, s.breakage.params);
  EXPECT_EQ(scene_to_toml(Scene{}).find("params"), std::string::npos);
  EXPECT_EQ(scene_to_json(s)["breakage"]["params"]["pf_max"], 0.8);
  // The rule is set after its parameter: still checked against the final rule.
  EXPECT_NO_THROW(resolve_scene(p, {"breakage.rule=paper", "breakage.rule=random_pf"}, nullptr));
  try {
    resolve_scene(p, {"breakage.rule=paper"}, nullptr);
    FAIL() << "paper declares no parameter";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("key 'breakage.params.pf_max' = 0.8: rule \"paper\" declares no parameter"),
              std::string::npos)
        << e.what();
  }
  // Not a table / not a number / not finite.
  EXPECT_NE(error_of("[breakage]\nparams = 3\n").find("key 'breakage.params' = 3: expected a table"), std::string::npos);
  EXPECT_NE(error_of("[breakage.params]\npf_min = \"x\"\n").find("key 'breakage.params.pf_min' = \"x\": expected a number"),
            std::string::npos);
  EXPECT_NE(error_of("[breakage.params]\npf_min = nan\n").find("must be finite"), std::string::npos);
}

TEST(SceneFile, EveryShippedSceneResolves) {
  // The scenes in data/scenes (and verify/) are what users and the tiers run: each must read without
  // error, and the tiers' beds must keep their published relation (nightly = CI bed at twice the grains
  // and cross-section, the same stress at the stop).
  int n = 0;
  for (const char* sub : {"/data/scenes", "/data/scenes/verify"})
    for (const auto& e : std::filesystem::directory_iterator(std::string(CRUSHBENCH_SOURCE_DIR) + sub)) {
      if (e.path().extension() != ".toml") continue;
      EXPECT_NO_THROW(resolve_scene(e.path().string(), {}, nullptr)) << e.path();
      ++n;
    }
  EXPECT_GE(n, 5);
  const std::string dir = std::string(CRUSHBENCH_SOURCE_DIR) + "/data/scenes/";
  const Scene ci = resolve_scene(dir + "packed_bed_ci.toml", {}, nullptr);
  const Scene nightly = resolve_scene(dir + "packed_bed_nightly.toml", {}, nullptr);
  EXPECT_EQ(nightly.grain.count, 2 * ci.grain.count);
  const double area_ratio = std::pow(nightly.container.cylinder_radius_m / ci.container.cylinder_radius_m, 2);
  EXPECT_NEAR(area_ratio, 2.0, 0.01);
  EXPECT_NEAR(nightly.stop.force_N / ci.stop.force_N, 2.0, 1e-12);
  EXPECT_EQ(nightly.loading.rate, ci.loading.rate);
  EXPECT_EQ(nightly.time.dt, ci.time.dt);
  EXPECT_EQ(nightly.solver.gs_tolerance, ci.solver.gs_tolerance);
  EXPECT_EQ(nightly.solver.gs_max_iterations, ci.solver.gs_max_iterations);
}

}  // namespace
}  // namespace crush::io
