// `crushbench run`: from a scene file (or a checkpoint) to a finished run on disk.
//
//   crushbench run SCENE --out DIR [--set key=value ...] [--seed N] [--quiet]
//   crushbench run --resume DIR [--set key=value ...] [--quiet]
//
// Writes into DIR: timeseries.csv, fragments_<tag>.csv / contacts_<tag>.csv snapshots (and _final),
// vtk/*.vtp + series.pvd (output.vtk_every > 0), checkpoint.bin (output.checkpoint_every > 0, and on
// SIGINT/SIGTERM), fclib/step_<n>.hdf5 (output.export_fclib), scene.toml (the resolved scene, first) and
// summary.json last (atomically).
//
// Exit codes: 0 the run completed (any stop criterion, also a step or time limit, or no grains left), or
// a --resume of a finished run (one line "already complete", every output left as it was); 1 a failure of
// the run: NaN/inf in the state or a grain outside the container (summary.json: complete false, status and
// stop_reason non_finite_state / grain_outside_container, failure the reason; the last checkpoint stays),
// or an internal failure (an output could not be written); 2 bad input, detected before DIR is created
// or touched (no summary.json): also a scene refused by app/io/run_checks.h, or a checkpoint of another
// scene than DIR/scene.toml; 130 / 143 interrupted by SIGINT / SIGTERM (checkpoint.bin written,
// summary.json with complete: false and status "interrupted"; a second signal while that is written ends
// the process at once, leaving the previous checkpoint and summary intact; during the build, or inside a
// step that does not end within 5 s, the process ends then without writing: see runner.cpp).
#pragma once

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace crush {
struct FrictionContactProblem;
}

namespace crush::io {

// Bad command-line input (not a scene key): one line, exit code 2.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// An output that could not be written (disk full, read-only folder, a folder in the way): one line naming
// the path and the reason, exit code 1 (the input was fine; the run could not keep its results).
struct OutputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct RunOptions {
  std::string scene_path;               // empty with resume
  std::string out_dir;                  // may be empty with resume (= resume_dir)
  std::vector<std::string> overrides;   // key=value
  bool has_seed = false;
  std::uint64_t seed = 0;
  std::string resume_dir;
  bool quiet = false;
  std::string version = "unknown";
  // Writes one friction-contact problem as an FCLIB file; returns "" or a one-line reason. Set by the
  // command line (the FCLIB writer lives in reference/, which app/io does not link). Used for
  // output.export_fclib: the problem of each step listed in output.export_fclib_steps (of the last
  // step when the list is empty) goes to DIR/fclib/step_<n>.hdf5. Unset: exporting is refused (exit 2).
  std::function<std::string(const FrictionContactProblem&, const std::string& path)> write_fclib;
};

// The exit codes of an interrupted run, kExitInterruptedInt (130) and kExitInterruptedTerm (143), are
// signal_guard.h's.

// Runs; returns the exit code. Throws SceneError / InputError for bad input (exit 2 in the caller).
int run_scene(const RunOptions& options);

}  // namespace crush::io
