#include "app/io/runner.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <memory>

#include "app/io/checkpoint.h"
#include "app/io/progress.h"
#include "app/io/scene_file.h"
#include "app/io/vtk_writer.h"
#include "app/io/writers.h"
#include "solver/scene/run_loop.h"

namespace crush::io {
namespace {

namespace fs = std::filesystem;

volatile std::sig_atomic_t g_signal = 0;

extern "C" void on_signal(int sig) { g_signal = sig; }

// Installs SIGINT/SIGTERM handlers that only set a flag (the loop checks it between steps), and puts
// the previous handlers back when the run ends. A signal during the input checks and the build (before
// the loop) is handled the same way: the loop then stops before its first step.
class SignalGuard {
 public:
  SignalGuard() {
    g_signal = 0;
    struct sigaction sa;
    std::memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    // SA_RESETHAND: a second Ctrl-C (while the checkpoint is being written) ends the process at once;
    // the atomic writes keep the previous checkpoint and summary intact then.
    sa.sa_flags = SA_RESTART | SA_RESETHAND;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~SignalGuard() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  SignalGuard(const SignalGuard&) = delete;
  SignalGuard& operator=(const SignalGuard&) = delete;

 private:
  struct sigaction old_int_ {};
  struct sigaction old_term_ {};
};

void check_io(IoStatus s, const std::string& what) {
  if (s != IoStatus::kOk) throw std::runtime_error("cannot write " + what + ": " + to_string(s));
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
  void vtk_frame();
  void checkpoint();
  void export_fclib();
  void write_summary(const std::string& status, bool complete);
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
  TimeseriesWriter ts_;
  std::unique_ptr<ProgressLine> progress_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

void Run::prepare_fresh() {
  if (opt_.out_dir.empty()) throw InputError("--out DIR is required");
  scene_ = resolve_scene(opt_.scene_path, opt_.overrides, opt_.has_seed ? &opt_.seed : nullptr);
  if (scene_.output.export_fclib && !opt_.write_fclib)
    throw InputError("output.export_fclib: this build has no FCLIB writer");
  sim_ = build_or_throw(scene_, "scene " + opt_.scene_path);
  dir_ = opt_.out_dir;
  // Input is valid: only now touch the output folder.
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec || !fs::is_directory(dir_)) throw InputError("cannot create output folder '" + dir_ + "'");
  // Outputs of an earlier run in the same folder would otherwise be passed off as this run's.
  for (const char* f : {"summary.json", "checkpoint.bin", "series.pvd"}) fs::remove(fs::path(dir_) / f, ec);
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
  for (const std::string& o : opt_.overrides) apply_override(scene, o);
  validate_scene(scene, source);
  scene_ = scene;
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
  rs_ = ck.runner;
  loop_ = std::make_unique<RunLoop>(*sim_, scene_.output.timeseries_every, ck.runner.loop);
  last_checkpoint_step_ = ck.world.steps;
  std::error_code ec;
  fs::remove(fs::path(dir_) / "summary.json", ec);
  check_io(ts_.resume(dir_ + "/timeseries.csv", rs_.timeseries_rows), dir_ + "/timeseries.csv");
  rs_.timeseries_rows = ts_.rows();
}

void Run::row_due(const Simulation& sim, const SimulationStepInfo& info) {
  check_io(ts_.write(make_timeseries_row(sim, info)), dir_ + "/timeseries.csv");
  rs_.timeseries_rows = ts_.rows();
}

void Run::snapshot_crossed(const Simulation& sim, const SnapshotMark& mark) {
  const bool last = mark.kind == SnapshotMark::Kind::kFinal;
  check_io(write_snapshot(dir_, mark.tag, sim.world()), last ? "final snapshot" : "snapshot");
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
    throw std::runtime_error("cannot write " + dir_ + "/checkpoint.bin");
  last_checkpoint_step_ = sim_->world().step_count();
}

void Run::export_fclib() {
  std::error_code ec;
  fs::create_directories(dir_ + "/fclib", ec);
  char name[64];
  std::snprintf(name, sizeof name, "/fclib/step_%08lld.hdf5", static_cast<long long>(sim_->world().step_count()));
  const std::string why = opt_.write_fclib(sim_->world().last_problem(), dir_ + name);
  if (!why.empty()) throw std::runtime_error("cannot write " + dir_ + name + ": " + why);
}

void Run::write_summary(const std::string& status, bool complete) {
  SummaryInfo info;
  info.scene = scene_to_json(scene_);
  info.version = opt_.version;
  info.wall_time_s = rs_.wall_time_s + elapsed();
  info.status = status;
  info.complete = complete;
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
  SignalGuard guard;
  if (opt_.resume_dir.empty()) prepare_fresh();
  else prepare_resume();

  progress_ = std::make_unique<ProgressLine>(!opt_.quiet && ::isatty(STDERR_FILENO) == 1);
  const bool done = loop_->run(*this, [] { return g_signal != 0; });
  progress_->finish();

  if (!done) {  // interrupted
    const int sig = g_signal;
    checkpoint();
    write_summary("interrupted", false);
    std::cerr << "crushbench run: interrupted by " << (sig == SIGTERM ? "SIGTERM" : "SIGINT") << " at step "
              << sim_->world().step_count() << "; resume with: crushbench run --resume " << dir_ << "\n";
    return sig == SIGTERM ? kExitInterruptedTerm : kExitInterruptedInt;
  }
  // A runaway rule (breakage.max_fragments) is not a finished run: complete false, exit 1, and why.
  const bool runaway = sim_->status() == RunStatus::kFragmentLimit;
  write_summary(to_string(sim_->status()), !runaway);
  if (runaway) {
    std::cerr << "crushbench run: " << sim_->stop_detail() << "; the run stopped\n";
    return 1;
  }
  if (sim_->status() == RunStatus::kNonFiniteState) {
    std::cerr << "crushbench run: non-finite state (NaN/inf) at step " << sim_->world().step_count()
              << "; the run stopped\n";
    return 1;
  }
  return 0;
}

}  // namespace

int run_scene(const RunOptions& options) {
  Run run(options);
  return run.execute();
}

}  // namespace crush::io
