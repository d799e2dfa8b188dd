#include "app/io/runner.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <regex>
#include <iostream>
#include <memory>
#include <thread>

#include "app/io/checkpoint.h"
#include "app/io/progress.h"
#include "app/io/run_checks.h"
#include "app/io/scene_file.h"
#include "app/io/signal_guard.h"
#include "app/io/vtk_writer.h"
#include "app/io/writers.h"
#include "solver/scene/containment.h"
#include "solver/scene/run_loop.h"

namespace crush::io {
namespace {

namespace fs = std::filesystem;

// Temporary files of write_file_atomic ("<name>.tmp.<pid>") left by a process that was killed (kill -9)
// in `dir` and its vtk/ and fclib/: removed when a run starts or resumes there. Those of a process still
// alive (another run writing into the same folder) are left alone.
void remove_stale_temporaries(const std::string& dir) {
  static const std::regex tmp_name(R"(.+\.tmp\.([0-9]{1,10}))");
  std::error_code ec;
  for (const std::string sub : {"", "/vtk", "/fclib"}) {
    if (!fs::is_directory(dir + sub, ec)) continue;
    for (const auto& e : fs::directory_iterator(dir + sub, ec)) {
      std::smatch m;
      const std::string name = e.path().filename().string();
      if (!std::regex_match(name, m, tmp_name)) continue;
      const long long pid = std::stoll(m[1].str());
      const bool alive = pid > 0 && pid != ::getpid() && pid <= 0x7fffffff &&
                         (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM);
      if (!alive) fs::remove(e.path(), ec);
    }
  }
}

// What a run writes into its folder (see README, "Output folder"): a fresh run first removes these, and
// only these, so that no output of an earlier run in the same folder (its snapshots, ParaView frames,
// FCLIB problems) is left beside the new summary; any other file in the folder is kept. A link is
// removed itself, never its target.
void clear_run_outputs(const std::string& dir) {
  static const std::regex top(R"((summary\.json|checkpoint\.bin|series\.pvd|timeseries\.csv|scene\.toml|)"
                              R"((fragments|contacts)_.+\.csv))");
  static const std::regex vtk(R"((grains|forces)_[0-9]{8,}\.vtp)");
  static const std::regex fclib(R"(step_[0-9]{8,}\.hdf5)");
  std::error_code ec;
  const auto clear = [&](const std::string& folder, const std::regex& names, bool remove_if_empty) {
    if (!fs::is_directory(fs::symlink_status(folder, ec))) return;
    std::vector<fs::path> owned;
    for (const auto& e : fs::directory_iterator(folder, ec))
      if (std::regex_match(e.path().filename().string(), names) && !e.is_directory(ec)) owned.push_back(e.path());
    for (const fs::path& f : owned) fs::remove(f, ec);
    if (remove_if_empty && fs::is_empty(folder, ec)) fs::remove(folder, ec);
  };
  clear(dir, top, false);
  clear(dir + "/vtk", vtk, true);
  clear(dir + "/fclib", fclib, true);
}

// Where the run is, for the watchdog below: building (nothing of this run on disk yet that a stop must
// keep), stepping (the loop checks the flag between steps), or writing the last checkpoint and summary.
enum class Stage : int { kPreparing = 0, kStepping = 1, kFinishing = 2 };
std::atomic<int> g_stage{0};

// A signal is acted on between steps; the build and a single step can take minutes. A thread watches
// the flag: a signal during the input checks and the build ends the process at once (exit 128 + signal:
// no output of this run is complete yet, the folder's earlier files are as they were); one during a step
// that has not ended kStepGraceSeconds later ends it then, leaving the last checkpoint (written
// atomically) to resume from and no summary.json. While the final files are written it waits (a second
// signal still ends the process at once: SA_RESETHAND).
constexpr double kStepGraceSeconds = 5.0;

class SignalWatchdog {
 public:
  SignalWatchdog() : thread_([this] { watch(); }) {}
  ~SignalWatchdog() {
    done_ = true;
    thread_.join();
  }
  SignalWatchdog(const SignalWatchdog&) = delete;
  SignalWatchdog& operator=(const SignalWatchdog&) = delete;

 private:
  void watch() {
    using clock = std::chrono::steady_clock;
    clock::time_point seen{};
    bool pending = false;
    while (!done_) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      const int sig = pending_signal();
      if (sig == 0) continue;
      const int stage = g_stage.load();
      if (stage == static_cast<int>(Stage::kFinishing)) continue;
      if (!pending) {
        pending = true;
        seen = clock::now();
      }
      const bool late = std::chrono::duration<double>(clock::now() - seen).count() >= kStepGraceSeconds;
      if (stage == static_cast<int>(Stage::kPreparing) || late) {
        const char* msg = stage == static_cast<int>(Stage::kPreparing)
                              ? "crushbench run: interrupted while preparing the run; nothing written\n"
                              : "crushbench run: interrupted inside a step that did not end within 5 s; resume from "
                                "the last checkpoint (if any) with --resume\n";
        if (::write(STDERR_FILENO, msg, std::strlen(msg)) < 0) {
        }
        std::_Exit(128 + sig);
      }
    }
  }
  std::atomic<bool> done_{false};
  std::thread thread_;
};

void check_io(IoStatus s, const std::string& what) {
  if (s != IoStatus::kOk) throw OutputError("cannot write " + what + ": " + to_string(s));
}

std::string read_text_file(const std::string& path) {
  std::string s;
  if (read_whole_file(path, s) != IoStatus::kOk) throw InputError("cannot read '" + path + "'");
  return s;
}

bool same_bits(const Vec3& a, const Vec3& b) { return std::memcmp(a.data(), b.data(), 3 * sizeof(double)) == 0; }

// True when `shape` has exactly the stored vertices and planes (bit for bit).
bool shape_matches(const ConvexPolyhedron& shape, const ConvexPolyhedron& rebuilt, const StoredPlanes& planes) {
  if (shape.vertex_count() != rebuilt.vertex_count() || shape.face_count() != rebuilt.face_count()) return false;
  for (int i = 0; i < shape.vertex_count(); ++i)
    if (!same_bits(shape.vertex(i), rebuilt.vertex(i))) return false;
  if (shape.face_lists() != rebuilt.face_lists()) return false;
  for (int f = 0; f < shape.face_count(); ++f) {
    const auto fi = static_cast<std::size_t>(f);
    if (!same_bits(shape.face_normal(f), planes.normals[fi])) return false;
    const double a = shape.face_offset(f), b = planes.offsets[fi];
    if (std::memcmp(&a, &b, sizeof a) != 0) return false;
  }
  return true;
}

std::unique_ptr<Simulation> build_or_throw(const Scene& scene, const std::string& source) {
  BuildResult built = Simulation::build(scene);
  if (!built.ok())
    throw SceneError(source + ": cannot build the simulation (" + std::string(to_string(built.status)) + "): " +
                     built.message);
  return std::move(built.simulation);
}

// `crushbench run` as a listener of the run loop (solver/scene/run_loop.h): rows to timeseries.csv,
// snapshots to fragments_/contacts_<tag>.csv, and per step the ParaView frames, FCLIB exports and
// checkpoints; summary.json when the run stops or is interrupted.
class Run final : public RunListener {
 public:
  explicit Run(const RunOptions& o) : opt_(o) {}
  int execute();

  void row_due(const Simulation& sim, const SimulationStepInfo& info) override;
  void snapshot_crossed(const Simulation& sim, const SnapshotMark& mark) override;
  void step_done(const Simulation& sim, const SimulationStepInfo& info) override;
  void stopped(const Simulation& sim, const SimulationStepInfo& last) override;

 private:
  void prepare_fresh();
  void prepare_resume();
  void clamp_threads();
  void refuse_other_run(const Scene& checkpoint_scene, const std::string& source) const;
  void vtk_frame();
  void checkpoint();
  void export_fclib();
  void write_summary(const std::string& status, bool complete, const std::string& failure = {});
  double elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

  RunOptions opt_;
  std::string dir_;
  Scene scene_;
  std::unique_ptr<Simulation> sim_;
  std::unique_ptr<RunLoop> loop_;
  RunnerState rs_;   // the files' bookkeeping; rs_.loop is filled from loop_ when a checkpoint is written
  std::int64_t last_checkpoint_step_ = -1;
  bool already_complete_ = false;
  TimeseriesWriter ts_;
  std::unique_ptr<ProgressLine> progress_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

void Run::prepare_fresh() {
  if (opt_.out_dir.empty()) throw InputError("--out DIR is required");
  scene_ = resolve_scene(opt_.scene_path, opt_.overrides, opt_.has_seed ? &opt_.seed : nullptr);
  if (scene_.output.export_fclib && !opt_.write_fclib)
    throw InputError("output.export_fclib: this build has no FCLIB writer");
  check_scene_runnable(scene_, "scene " + opt_.scene_path);
  clamp_threads();
  sim_ = build_or_throw(scene_, "scene " + opt_.scene_path);
  check_built_geometry(*sim_, "scene " + opt_.scene_path);
  dir_ = opt_.out_dir;
  // Input is valid: only now touch the output folder. From here a signal is acted on between steps (the
  // loop stops before its first step), not by ending the process while files are being written.
  g_stage = static_cast<int>(Stage::kStepping);
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec || !fs::is_directory(dir_)) throw InputError("cannot create output folder '" + dir_ + "'");
  // Outputs of an earlier run in the same folder would otherwise be passed off as this run's.
  remove_stale_temporaries(dir_);
  clear_run_outputs(dir_);
  // The folder's scene: a --resume compares the checkpoint's with it (a checkpoint of another run is refused).
  check_io(write_file_atomic(dir_ + "/scene.toml", scene_to_toml(scene_)), dir_ + "/scene.toml");
  loop_ = std::make_unique<RunLoop>(*sim_, scene_.output.timeseries_every);
  check_io(ts_.create(dir_ + "/timeseries.csv"), dir_ + "/timeseries.csv");
}

void Run::prepare_resume() {
  if (!opt_.scene_path.empty()) throw InputError("give either SCENE or --resume DIR, not both (the checkpoint holds the scene)");
  if (opt_.has_seed) throw InputError("--seed cannot be changed on --resume (the checkpoint holds the seed)");
  dir_ = opt_.resume_dir;
  if (!opt_.out_dir.empty() && fs::path(opt_.out_dir).lexically_normal() != fs::path(dir_).lexically_normal())
    throw InputError("--out '" + opt_.out_dir + "' differs from --resume '" + dir_ + "' (a resumed run continues in its folder)");
  const std::string path = dir_ + "/checkpoint.bin";
  Checkpoint ck;
  std::string why;
  const CheckpointStatus cs = read_checkpoint(path, ck, why);
  if (cs != CheckpointStatus::kOk)
    throw InputError("checkpoint '" + path + "': " + std::string(to_string(cs)) + (why.empty() ? "" : ": " + why));
  const std::string source = "checkpoint " + path;
  Scene scene;
  apply_scene_toml(scene, ck.scene_toml, source, "", false);
  refuse_other_run(scene, source);
  for (const std::string& o : opt_.overrides) apply_override(scene, o);
  validate_scene(scene, source);
  scene_ = scene;
  clamp_threads();
  sim_ = build_or_throw(scene_, source);
  if (!RunLoop::fits(scene_, ck.runner.loop))
    throw InputError(source + ": output.snapshot_h_m / snapshot_force_N cannot change on --resume");

  // Shapes: the rebuilt ones are exact unless their planes came from a rotation (make_body). The initial
  // grains of the fresh build are the same objects as before the checkpoint: use them where they match.
  int inexact = 0;
  for (std::size_t i = 0; i < ck.bodies.size(); ++i) {
    if (ck.planes_exact[i]) continue;
    bool found = false;
    for (const Body& b : sim_->world().bodies())
      if (b.id == ck.bodies[i].id && shape_matches(*b.shape, *ck.bodies[i].shape, ck.stored_planes[i])) {
        ck.bodies[i].shape = b.shape;
        found = true;
        break;
      }
    inexact += found ? 0 : 1;
  }
  if (inexact > 0)
    std::cerr << "crushbench run: warning: " << inexact
              << " bodies (split fragments) restored with face planes recomputed from their vertices; the resumed "
                 "run may differ from an uninterrupted one in the last bits\n";

  // A run stopped by a step or time limit continues if the (overridden) limit allows it (restore says so).
  sim_->restore(ck.sim, ck.world, std::move(ck.bodies), std::move(ck.events));
  sim_->mutable_world().restore_warm_start(ck.warm);
  // A finished run (its stop, or a limit this resume does not raise): its outputs stay as they are. Its
  // final snapshot, row and summary were written from the world after its last step, which the checkpoint
  // does not hold in full (the contacts of that step); writing them again would lose them.
  if (is_stopped(sim_->status())) {
    std::string status;
    bool complete = false;
    try {
      const nlohmann::json j = nlohmann::json::parse(read_text_file(dir_ + "/summary.json"));
      status = j.at("status").get<std::string>();
      complete = j.at("complete").get<bool>() || is_failure(sim_->status());
    } catch (const std::exception&) {
      complete = false;
    }
    if (status != to_string(sim_->status()) || !complete)
      throw InputError(source + ": the checkpoint is of a finished run (" + std::string(to_string(sim_->status())) +
                       ") but " + dir_ + "/summary.json is missing or of another state: its outputs cannot be "
                       "rebuilt from the checkpoint; run the scene again");
    already_complete_ = true;
    return;
  }
  rs_ = ck.runner;
  loop_ = std::make_unique<RunLoop>(*sim_, scene_.output.timeseries_every, ck.runner.loop);
  last_checkpoint_step_ = ck.world.steps;
  g_stage = static_cast<int>(Stage::kStepping);  // the folder is touched from here (see prepare_fresh)
  std::error_code ec;
  remove_stale_temporaries(dir_);
  fs::remove(fs::path(dir_) / "summary.json", ec);
  check_io(write_file_atomic(dir_ + "/scene.toml", scene_to_toml(scene_)), dir_ + "/scene.toml");
  check_io(ts_.resume(dir_ + "/timeseries.csv", rs_.timeseries_rows), dir_ + "/timeseries.csv");
  rs_.timeseries_rows = ts_.rows();
}

void Run::row_due(const Simulation& sim, const SimulationStepInfo& info) {
  check_io(ts_.write(make_timeseries_row(sim, info)), dir_ + "/timeseries.csv");
  rs_.timeseries_rows = ts_.rows();
}

void Run::snapshot_crossed(const Simulation& sim, const SnapshotMark& mark) {
  const bool last = mark.kind == SnapshotMark::Kind::kFinal;
  check_io(write_snapshot(dir_, mark.tag, sim.world()),
           std::string(last ? "final snapshot " : "snapshot ") + dir_ + "/{fragments,contacts}_" + mark.tag + ".csv");
}

void Run::vtk_frame() {
  const World& w = sim_->world();
  if (!rs_.vtk_frames.empty() && rs_.vtk_frames.back().frame == w.step_count()) return;
  check_io(write_vtk_frame(dir_, w.step_count(), w), "vtk frame");
  rs_.vtk_frames.push_back({w.step_count(), w.time()});
  check_io(write_series_pvd(dir_, rs_.vtk_frames), dir_ + "/series.pvd");
}

void Run::checkpoint() {
  Checkpoint ck;
  ck.scene_toml = scene_to_toml(scene_);
  ck.sim = sim_->state();
  ck.world = sim_->world().state();
  ck.bodies = sim_->world().bodies();
  ck.events = sim_->breaks();
  ck.warm = sim_->world().warm_start_state();
  ck.runner = rs_;
  ck.runner.loop = loop_->state();
  ck.runner.wall_time_s = rs_.wall_time_s + elapsed();
  if (write_checkpoint(dir_ + "/checkpoint.bin", ck) != CheckpointStatus::kOk)
    throw OutputError("cannot write " + dir_ + "/checkpoint.bin");
  last_checkpoint_step_ = sim_->world().step_count();
}

void Run::export_fclib() {
  std::error_code ec;
  fs::create_directories(dir_ + "/fclib", ec);
  char name[64];
  std::snprintf(name, sizeof name, "/fclib/step_%08lld.hdf5", static_cast<long long>(sim_->world().step_count()));
  const std::string why = opt_.write_fclib(sim_->world().last_problem(), dir_ + name);
  if (!why.empty()) throw OutputError("cannot write " + dir_ + name + ": " + why);
}

void Run::clamp_threads() {
  std::string note;
  scene_.solver.threads = usable_threads(scene_.solver.threads, note);
  if (!note.empty()) std::cerr << "crushbench run: note: " << note << "\n";
}

void Run::refuse_other_run(const Scene& checkpoint_scene, const std::string& source) const {
  const std::string scene_path = dir_ + "/scene.toml";
  std::error_code ec;
  if (!fs::exists(scene_path, ec)) return;  // a folder of an older version: nothing to compare with
  Scene folder;
  apply_scene_toml(folder, read_text_file(scene_path), "scene " + scene_path, "", false);
  std::string keys;
  for (const std::string& k : differing_scene_keys(folder, checkpoint_scene)) {
    // Limits may be raised by --set on resume; the thread count does not change results.
    if (k == "time.max_steps" || k == "time.max_time" || k == "solver.threads") continue;
    keys += (keys.empty() ? "" : ", ") + k;
  }
  if (!keys.empty())
    throw InputError(source + ": the checkpoint is of another scene than the run in " + dir_ +
                     " (differing keys: " + keys + "); refused, the outputs would mix two runs");
}

void Run::write_summary(const std::string& status, bool complete, const std::string& failure) {
  SummaryInfo info;
  info.scene = scene_to_json(scene_);
  info.version = opt_.version;
  info.wall_time_s = rs_.wall_time_s + elapsed();
  info.status = status;
  info.complete = complete;
  info.failure = failure;
  info.counters = loop_->state().counters;
  const std::string text = make_summary(*sim_, info).dump(2) + "\n";
  check_io(write_file_atomic(dir_ + "/summary.json", text), dir_ + "/summary.json");
}

void Run::step_done(const Simulation& sim, const SimulationStepInfo& /*info*/) {
  const std::int64_t step = sim.world().step_count();
  const OutputSpec& out = scene_.output;
  if (out.vtk_every > 0 && step % out.vtk_every == 0) vtk_frame();
  if (out.export_fclib && std::find(out.export_fclib_steps.begin(), out.export_fclib_steps.end(), step) !=
                              out.export_fclib_steps.end())
    export_fclib();
  // Every checkpoint_every steps, and at a stop (so that a run stopped by a step or time limit can be
  // extended), before the stop's final row: a resume with a larger limit drops that row and continues.
  const bool stop_checkpoint = is_stopped(sim.status()) && last_checkpoint_step_ != step;
  if (out.checkpoint_every > 0 && (step % out.checkpoint_every == 0 || stop_checkpoint)) checkpoint();
  progress_->update(sim, elapsed());
}

void Run::stopped(const Simulation& sim, const SimulationStepInfo& /*last*/) {
  const bool non_finite = sim.status() == RunStatus::kNonFiniteState;
  if (scene_.output.vtk_every > 0) vtk_frame();
  if (scene_.output.export_fclib && scene_.output.export_fclib_steps.empty() && !non_finite) export_fclib();
}

int Run::execute() {
  // SIGINT/SIGTERM only set a flag (signal_guard.h), which the loop checks between steps; a signal during
  // the input checks and the build ends the process (SignalWatchdog); one after the output folder is first
  // touched stops the loop before its first step.
  SignalGuard guard;
  g_stage = static_cast<int>(Stage::kPreparing);
  SignalWatchdog watchdog;
  if (opt_.resume_dir.empty()) prepare_fresh();
  else prepare_resume();
  if (already_complete_) {
    const bool failed = is_failure(sim_->status());
    std::cerr << "crushbench run: " << dir_ << ": the run "
              << (failed ? "has already ended in a failure (" : "is already complete (") << to_string(sim_->status())
              << (sim_->stop_detail().empty() ? "" : ": " + sim_->stop_detail())
              << "); its outputs are left as they are\n";
    return failed ? 1 : 0;
  }

  progress_ = std::make_unique<ProgressLine>(!opt_.quiet, ::isatty(STDERR_FILENO) == 1);
  g_stage = static_cast<int>(Stage::kStepping);
  const bool done = loop_->run(*this, [] { return pending_signal() != 0; });
  g_stage = static_cast<int>(Stage::kFinishing);
  progress_->finish();

  if (!done) {  // interrupted
    const int sig = pending_signal();
    checkpoint();
    write_summary("interrupted", false);
    std::cerr << "crushbench run: interrupted by " << signal_name(sig) << " at step "
              << sim_->world().step_count() << "; resume with: crushbench run --resume " << dir_ << "\n";
    return interrupted_exit_code(sig);
  }
  if (is_failure(sim_->status())) {
    std::string why;
    if (sim_->status() == RunStatus::kNonFiniteState)
      why = "non-finite state (NaN/inf) at step " + std::to_string(sim_->world().step_count());
    else if (sim_->status() == RunStatus::kFragmentLimit)
      why = sim_->stop_detail();   // a runaway rule (breakage.max_fragments): which rule and grain
    else
      why = describe_grain_outside(sim_->world());
    write_summary(to_string(sim_->status()), false, why);
    std::cerr << "crushbench run: failed: " << why << "; the run stopped\n";
    return 1;
  }
  write_summary(to_string(sim_->status()), true);
  return 0;
}

}  // namespace

int run_scene(const RunOptions& options) {
  Run run(options);
  return run.execute();
}

}  // namespace crush::io
