#include "solver/scene/run_loop.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <numeric>
#include <utility>

namespace crush {

std::string height_tag(double h_m) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "h%.4fm", h_m);
  return buf;
}

std::string load_tag(double load_N) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "F%.0fN", load_N);
  return buf;
}

std::vector<std::string> snapshot_tags(const std::vector<double>& values, bool height) {
  std::vector<std::string> tags;
  for (double v : values) tags.push_back(height ? height_tag(v) : load_tag(v));
  for (std::size_t i = 0; i < values.size(); ++i) {
    bool shared = false;  // with another value (an equal value is the same snapshot)
    for (std::size_t j = 0; j < values.size(); ++j)
      shared = shared || (values[j] != values[i] && (height ? height_tag(values[j]) : load_tag(values[j])) == tags[i]);
    if (!shared) continue;
    // The fewest significant digits that read back as the value itself.
    char buf[64];
    for (int p = 1; p <= 17; ++p) {
      std::snprintf(buf, sizeof buf, "%.*g", p, values[i]);
      if (std::strtod(buf, nullptr) == values[i]) break;
    }
    tags[i] = std::string(height ? "h" : "F") + buf + (height ? "m" : "N");
  }
  return tags;
}

namespace {

// Indices of `values` ordered by value (stable: equal values keep the scene's order).
template <class Less>
std::vector<std::size_t> order_of(const std::vector<double>& values, Less less) {
  std::vector<std::size_t> idx(values.size());
  std::iota(idx.begin(), idx.end(), std::size_t{0});
  std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return less(values[a], values[b]); });
  return idx;
}

}  // namespace

RunLoop::RunLoop(Simulation& sim, int row_every) : RunLoop(sim, row_every, RunLoopState{}) {}

RunLoop::RunLoop(Simulation& sim, int row_every, RunLoopState state)
    : sim_(sim), row_every_(std::max(1, row_every)), state_(std::move(state)) {
  const OutputSpec& out = sim.scene().output;
  height_order_ = order_of(out.snapshot_h_m, [](double a, double b) { return a > b; });
  height_tags_ = snapshot_tags(out.snapshot_h_m, true);
  load_tags_ = snapshot_tags(out.snapshot_force_N, false);
  load_order_ = order_of(out.snapshot_force_N, [](double a, double b) { return a < b; });
  state_.height_done.resize(out.snapshot_h_m.size(), 0);
  state_.load_done.resize(out.snapshot_force_N.size(), 0);
}

bool RunLoop::fits(const Scene& scene, const RunLoopState& state) {
  return state.height_done.size() == scene.output.snapshot_h_m.size() &&
         state.load_done.size() == scene.output.snapshot_force_N.size();
}

void RunLoop::count(const SimulationStepInfo& info) {
  StepCounters& k = state_.counters;
  if (info.stats.status != StepStatus::kNonFiniteState) {
    ++k.steps;
    k.total_gs_iterations += info.stats.iterations;
    k.max_gs_iterations = std::max<std::int64_t>(k.max_gs_iterations, info.stats.iterations);
    const FrictionSolveStatus s = info.stats.solver_status;
    k.unconverged_steps += s != FrictionSolveStatus::kConverged ? 1 : 0;
    k.capped_steps += s == FrictionSolveStatus::kMaxSweeps || s == FrictionSolveStatus::kMaxNewtonIterations ? 1 : 0;
    k.stalled_steps += s == FrictionSolveStatus::kLineSearchStalled ? 1 : 0;
    k.failed_steps += s == FrictionSolveStatus::kFactorisationFailed || s == FrictionSolveStatus::kNumericalFailure ||
                              s == FrictionSolveStatus::kInvalidInput
                          ? 1
                          : 0;
    k.total_newton_iterations += info.stats.newton_iterations;
    if (info.stats.residual > k.max_residual) k.max_residual = info.stats.residual;
    k.total_contacts += info.stats.contacts;
  }
  k.contact_failures += info.stats.contact_failures;
  k.removed_grains += info.removed;
}

bool RunLoop::row_on_schedule() const {
  const std::int64_t n = sim_.run_phase() == Phase::kDeposition ? sim_.world().step_count() : sim_.loading_steps();
  return n % row_every_ == 0;
}

void RunLoop::emit_row(RunListener& listener, const SimulationStepInfo& info) {
  state_.last_row_step = sim_.world().step_count();
  listener.row_due(sim_, info);
}

void RunLoop::emit_crossed(RunListener& listener) {
  if (sim_.run_phase() != Phase::kLoading) return;
  const OutputSpec& out = sim_.scene().output;
  const double h = sim_.plate_height();  // NaN without a top plate: crosses nothing
  for (std::size_t k : height_order_)
    if (!state_.height_done[k] && h <= out.snapshot_h_m[k]) {
      state_.height_done[k] = 1;
      const double h_k = out.snapshot_h_m[k];
      listener.snapshot_crossed(sim_, {SnapshotMark::Kind::kHeight, h_k, height_tags_[k]});
    }
  const double load = sim_.plate_load();
  for (std::size_t k : load_order_)
    if (!state_.load_done[k] && load >= out.snapshot_force_N[k]) {
      state_.load_done[k] = 1;
      const double f_k = out.snapshot_force_N[k];
      listener.snapshot_crossed(sim_, {SnapshotMark::Kind::kLoad, f_k, load_tags_[k]});
    }
}

void RunLoop::emit_stop(RunListener& listener, const SimulationStepInfo& info) {
  if (state_.last_row_step != sim_.world().step_count()) emit_row(listener, info);
  listener.snapshot_crossed(sim_, {SnapshotMark::Kind::kFinal, 0.0, "final"});
  listener.stopped(sim_, info);
}

bool RunLoop::run(RunListener& listener, const std::function<bool()>& interrupt) {
  SimulationStepInfo info;
  while (!is_stopped(sim_.status())) {
    if (interrupt && interrupt()) return false;
    info = sim_.step();
    count(info);
    if (sim_.status() == RunStatus::kNonFiniteState) break;
    if (row_on_schedule()) emit_row(listener, info);
    emit_crossed(listener);
    listener.step_done(sim_, info);
  }
  emit_stop(listener, info);
  return true;
}

}  // namespace crush
