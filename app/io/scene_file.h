// Scene files: TOML in, crush::Scene out, with strict validation; and the resolved scene back out as
// TOML (checkpoints: a resume rebuilds the same scene) and JSON (summary.json).
//
// A scene file says only what differs from the defaults of solver/scene/scene.h. Keys map 1:1 to the
// Scene struct (table [grain] -> Scene::grain, ...). Resolution order, later wins:
//   defaults -> the file named by a top-level `include = "base.toml"` (relative to the including file;
//   one level, the base may not include) -> the file itself -> each `--set key=value` in order
//   -> `--seed N`.
// Every error is ONE line naming the source, the key and the offending value, e.g.
//   scene data/x.toml: key 'time.dt' = -0.001: must be > 0
// and is thrown as SceneError (the command line maps it to exit code 2). The per-key rules are the key
// table of scene_file.cpp (`crushbench keys` prints it; docs/scene_keys.md).
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "solver/scene/scene.h"

namespace crush::io {

// Bad scene input (file missing, syntax, unknown key, wrong type, out-of-range value). One line.
struct SceneError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Reads the scene file at `path` (with its include) onto the defaults. Throws SceneError.
Scene load_scene_file(const std::string& path);

// Parses TOML text onto `scene` (defaults or an already loaded scene). `source` names the text in error
// messages ("scene x.toml"); `base_dir` resolves an include (empty: includes are refused).
void apply_scene_toml(Scene& scene, const std::string& text, const std::string& source, const std::string& base_dir,
                      bool allow_include = true);

// Applies one `key=value` override; the value is a TOML literal (1e-4, [1.0, 2.0, 3.0], "text", true),
// or, if it is not one, taken as a bare string. Throws SceneError (unknown key, type, range).
void apply_override(Scene& scene, const std::string& assignment);

// Cross-key checks that need the whole resolved scene (placement "explicit" vs positions, ...).
// `source` prefixes the message. Throws SceneError.
void validate_scene(const Scene& scene, const std::string& source);

// load_scene_file + overrides + seed + validate_scene: what `crushbench run` resolves.
Scene resolve_scene(const std::string& path, const std::vector<std::string>& overrides, const std::uint64_t* seed);

// The resolved scene, every key (defaults included), as a TOML document. Doubles are written with 17
// significant digits (and inf/nan as TOML's inf/nan), so apply_scene_toml(to_toml(s)) gives s bit for bit.
std::string scene_to_toml(const Scene& scene);
// The same keys as JSON (nested objects per table). Non-finite doubles become null (JSON has none).
nlohmann::json scene_to_json(const Scene& scene);

// Every accepted dotted key ("grain.vertices", ...), in table order, as the documentation shows it.
struct SceneKeyDoc {
  std::string key;
  std::string type;           // number, integer, boolean, string, [x, y, z], array of ...
  std::string default_value;  // the Scene default as TOML
  std::string accepted;       // the values the reader accepts
  std::string unit;           // SI unit, "-" for a pure number or a flag
  std::string meaning;        // one line
};
std::vector<SceneKeyDoc> scene_keys();
// The key reference as Markdown (one table per scene table): what `crushbench keys` prints and
// docs/scene_keys.md holds.
std::string scene_keys_markdown();

// Levenshtein distance (for "did you mean" suggestions).
int edit_distance(const std::string& a, const std::string& b);

}  // namespace crush::io
