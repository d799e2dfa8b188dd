// Fuzz tests of the two readers of untrusted input: the scene reader (random mutations of every shipped
// scene of data/scenes, read, validated and checked for a run as `crushbench run` does, and the small ones
// built) and the checkpoint reader (random mutations of a real checkpoint, with the stored checksum left
// as it is and recomputed, so that the mutations reach the decoder). Each case must end in the reader's
// clean refusal (SceneError, a CheckpointStatus) or a valid result, never a crash, another exception or a
// hang; the seeds are fixed, so a failure is reproducible from the case number it prints. A few thousand
// cases in a few seconds, also under ASan + UBSan (`make sanitize`: label unit).
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "app/io/checkpoint.h"
#include "app/io/run_checks.h"
#include "app/io/scene_file.h"
#include "solver/common/fnv1a.h"
#include "solver/scene/simulation.h"

namespace {

namespace fs = std::filesystem;
using namespace crush;
using namespace crush::io;

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// Values that have broken readers before: extremes, denormals, non-numbers, wrong types.
const char* const kNasty[] = {"0",     "-1",        "1e308", "-1e308", "1e-320", "nan",  "inf",   "-inf",
                              "2147483647", "9223372036854775807", "-9223372036854775808", "99999999999999999999",
                              "\"\"", "[]",        "[1e308, 0, -1]", "true", "{}", "\"../../etc/passwd\"", "0.5"};

std::string mutate_text(std::string t, std::mt19937_64& rng) {
  auto pick = [&](std::size_t n) { return static_cast<std::size_t>(rng() % std::max<std::size_t>(1, n)); };
  const int edits = 1 + static_cast<int>(rng() % 3);
  for (int e = 0; e < edits && !t.empty(); ++e) {
    switch (rng() % 7) {
      case 0: t[pick(t.size())] = static_cast<char>(rng() % 256); break;          // any byte
      case 1: t.erase(pick(t.size()), 1 + pick(8)); break;                          // delete
      case 2: t.insert(pick(t.size()), 1, "=[]{}\".,#\n0123456789e-+"[pick(24)]); break;
      case 3: {                                                                     // a value -> a nasty one
        const std::size_t eq = t.find('=', pick(t.size()));
        if (eq == std::string::npos) break;
        const std::size_t end = t.find('\n', eq);
        t.replace(eq + 1, (end == std::string::npos ? t.size() : end) - eq - 1,
                  std::string(" ") + kNasty[pick(sizeof kNasty / sizeof kNasty[0])]);
        break;
      }
      case 4: {                                                                     // duplicate a line
        const std::size_t a = t.rfind('\n', pick(t.size()));
        const std::size_t s = a == std::string::npos ? 0 : a + 1;
        const std::size_t b = t.find('\n', s);
        const std::string line = t.substr(s, (b == std::string::npos ? t.size() : b + 1) - s);
        t.insert(pick(t.size()), line);
        break;
      }
      case 5: t.resize(pick(t.size())); break;                                       // truncate
      default: {                                                                     // a digit -> another
        const std::size_t p = pick(t.size());
        if (t[p] >= '0' && t[p] <= '9') t[p] = static_cast<char>('0' + rng() % 10);
        break;
      }
    }
  }
  return t;
}

TEST(Fuzz, SceneReaderNeverCrashes) {
  const fs::path dir = fs::path(CRUSHBENCH_SOURCE_DIR) / "data" / "scenes";
  std::vector<std::pair<std::string, std::string>> scenes;  // folder, text
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().extension() == ".toml") scenes.emplace_back(e.path().parent_path().string(), slurp(e.path().string()));
  ASSERT_GE(scenes.size(), 10u);
  std::mt19937_64 rng(20261218);
  constexpr int kCases = 3000;
  int refused = 0, accepted = 0, built = 0;
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < kCases; ++i) {
    const auto& [folder, original] = scenes[static_cast<std::size_t>(i) % scenes.size()];
    const std::string text = mutate_text(original, rng);
    try {
      Scene s;
      apply_scene_toml(s, text, "fuzz case " + std::to_string(i), folder);
      validate_scene(s, "fuzz");
      check_scene_runnable(s, "fuzz");
      std::string round = scene_to_toml(s);  // what a checkpoint stores must read back
      Scene back;
      apply_scene_toml(back, round, "round trip", "", false);
      EXPECT_TRUE(differing_scene_keys(s, back).empty()) << "case " << i;
      // Building is cheap for small scenes: their geometry checks must hold too.
      if (s.grain.count <= 12 && s.grain.vertices <= 60 && s.grain.placement != Placement::kRandom) {
        BuildResult b = Simulation::build(s);
        if (b.ok()) {
          check_built_geometry(*b.simulation, "fuzz");
          ++built;
        }
      }
      ++accepted;
    } catch (const SceneError& e) {
      ++refused;
      const std::string what = e.what();
      EXPECT_EQ(what.find('\n'), std::string::npos) << "case " << i << ": " << what;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "case " << i << ": not a clean refusal: " << e.what() << "\n" << text;
    }
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("scene fuzz: %d cases, %d refused, %d accepted (%d of them built) in %.2f s\n", kCases, refused, accepted, built, s);
  EXPECT_GT(refused, kCases / 4);  // the mutations reach the checks
  EXPECT_GT(accepted, 0);
}

// A real checkpoint: three cubes on the plate after 30 steps, with their warm-start memory.
std::string real_checkpoint() {
  Scene s;
  s.grain.shape = GrainShape::kCube;
  s.grain.size_m = 0.01;
  s.grain.count = 3;
  s.grain.placement = Placement::kStack;
  s.container.cylinder = false;
  s.deposition.enabled = false;
  s.time.dt = 1e-4;
  s.time.max_steps = 100;
  s.solver.brute_force_pairs = true;
  BuildResult b = Simulation::build(s);
  EXPECT_TRUE(b.ok()) << b.message;
  Simulation& sim = *b.simulation;
  for (int i = 0; i < 30; ++i) sim.step();
  Checkpoint c;
  c.scene_toml = scene_to_toml(s);
  c.sim = sim.state();
  c.world = sim.world().state();
  c.bodies = sim.world().bodies();
  c.events = sim.breaks();
  c.warm = sim.world().warm_start_state();
  c.runner.loop.last_row_step = 30;
  c.runner.timeseries_rows = 3;
  return encode_checkpoint(c);
}

// The stored checksum recomputed over the mutated contents (layout: magic, version, endian marker,
// contents, FNV-1a of the contents).
void fix_checksum(std::string& bytes) {
  constexpr std::size_t kHeader = 8 + 2 * sizeof(std::uint32_t);
  if (bytes.size() < kHeader + sizeof(std::uint64_t)) return;
  const std::size_t end = bytes.size() - sizeof(std::uint64_t);
  const std::uint64_t h = fnv1a(bytes.data() + kHeader, end - kHeader);
  std::memcpy(&bytes[end], &h, sizeof h);
}

TEST(Fuzz, CheckpointReaderNeverCrashes) {
  const std::string original = real_checkpoint();
  {
    Checkpoint c;
    std::string why;
    ASSERT_EQ(decode_checkpoint(original, c, why), CheckpointStatus::kOk) << why;
  }
  std::mt19937_64 rng(16);
  constexpr int kCases = 3000;
  int by_status[16] = {};
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < kCases; ++i) {
    std::string bytes = original;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits; ++e) {
      const std::size_t p = rng() % bytes.size();
      switch (rng() % 5) {
        case 0: bytes[p] = static_cast<char>(rng() % 256); break;
        case 1: bytes[p] = static_cast<char>(bytes[p] ^ (1 << (rng() % 8))); break;
        case 2: bytes.erase(p, 1 + rng() % 16); break;
        case 3: bytes.insert(p, 1 + rng() % 16, static_cast<char>(rng() % 256)); break;
        default: {  // a 64-bit field -> an extreme value (counts, ids, draws)
          const std::uint64_t v = (rng() % 2) ? ~std::uint64_t{0} >> (rng() % 64) : std::uint64_t{1} << (rng() % 64);
          if (p + sizeof v <= bytes.size()) std::memcpy(&bytes[p], &v, sizeof v);
        }
      }
    }
    if (i % 4 != 0) fix_checksum(bytes);  // most reach the decoder past the checksum
    Checkpoint c;
    std::string why;
    try {
      const CheckpointStatus st = decode_checkpoint(bytes, c, why);
      ++by_status[static_cast<int>(st)];
      EXPECT_EQ(why.find('\n'), std::string::npos) << "case " << i;
      if (st == CheckpointStatus::kOk) {  // the resume reads its scene next
        try {
          Scene s;
          apply_scene_toml(s, c.scene_toml, "checkpoint", "", false);
          validate_scene(s, "checkpoint");
        } catch (const SceneError&) {
        }
      }
    } catch (const std::exception& e) {
      ADD_FAILURE() << "case " << i << ": not a clean refusal: " << e.what();
    }
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("checkpoint fuzz: %d cases in %.2f s: ok %d, truncated %d, checksum %d, corrupt %d\n", kCases, s,
              by_status[static_cast<int>(CheckpointStatus::kOk)], by_status[static_cast<int>(CheckpointStatus::kTruncated)],
              by_status[static_cast<int>(CheckpointStatus::kChecksum)], by_status[static_cast<int>(CheckpointStatus::kCorrupt)]);
  EXPECT_GT(by_status[static_cast<int>(CheckpointStatus::kCorrupt)] + by_status[static_cast<int>(CheckpointStatus::kTruncated)],
            kCases / 4);
}

}  // namespace
