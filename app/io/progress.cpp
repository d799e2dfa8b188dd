#include "app/io/progress.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace crush::io {

namespace {
// time.max_time at or above this is the "no limit" default and gives no progress fraction. Unit: s.
constexpr double kNoTimeLimit = 1e8;

std::string hms(double s) {
  if (!std::isfinite(s) || s < 0) return "--:--";
  const long t = static_cast<long>(s + 0.5);
  char buf[32];
  if (t >= 3600) std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  else std::snprintf(buf, sizeof buf, "%02ld:%02ld", t / 60, t % 60);
  return buf;
}
}  // namespace

double stop_fraction(const Simulation& sim) {
  const Scene& sc = sim.scene();
  const World& w = sim.world();
  double f = -1.0;
  if (sc.time.max_steps > 0) f = std::max(f, static_cast<double>(w.step_count()) / static_cast<double>(sc.time.max_steps));
  if (sim.phase() == Phase::kLoading) {
    if (sc.time.max_time < kNoTimeLimit) f = std::max(f, (w.time() - sim.load_start_time()) / sc.time.max_time);
    if (sc.stop.h_m > 0.0 && w.walls().top_mode != TopPlateMode::kOff) {
      const double span = sim.plate_start_height() - sc.stop.h_m;
      if (span > 0.0) f = std::max(f, (sim.plate_start_height() - sim.plate_height()) / span);
    }
    if (sc.stop.force_N > 0.0 && sc.loading.mode == LoadingMode::kForce) f = std::max(f, sim.applied_load() / sc.stop.force_N);
  }
  return f < 0.0 ? f : std::min(1.0, f);
}

std::string progress_text(const Simulation& sim, double elapsed_s) {
  const double f = stop_fraction(sim);
  char buf[256];
  const std::string pct = f >= 0.0 ? std::to_string(static_cast<int>(100.0 * f)) + "%" : "--%";
  const double eta = f > 0.0 ? elapsed_s * (1.0 - f) / f : -1.0;
  std::snprintf(buf, sizeof buf, "%s t=%.5g s  %s  grains %zu  contacts %zu  elapsed %s  ETA %s", to_string(sim.phase()),
                sim.world().time(), pct.c_str(), sim.world().bodies().size(), sim.world().contacts().size(),
                hms(elapsed_s).c_str(), hms(eta).c_str());
  return buf;
}

void ProgressLine::update(const Simulation& sim, double elapsed_s) {
  if (!enabled_) return;
  if (!terminal_) {
    if (elapsed_s - (last_draw_s_ < 0.0 ? 0.0 : last_draw_s_) < kLogIntervalSeconds) return;
    last_draw_s_ = elapsed_s;
    std::fprintf(stderr, "crushbench run: %s\n", progress_text(sim, elapsed_s).c_str());
    std::fflush(stderr);
    return;
  }
  if (last_draw_s_ >= 0.0 && elapsed_s - last_draw_s_ < 1.0 / kRedrawsPerSecond) return;
  last_draw_s_ = elapsed_s;
  std::string line = progress_text(sim, elapsed_s);
  const std::size_t width = line.size();
  if (width < last_width_) line.append(last_width_ - width, ' ');  // erase the longer previous line
  last_width_ = width;
  std::fprintf(stderr, "\r%s", line.c_str());
  std::fflush(stderr);
  drawn_ = true;
}

void ProgressLine::finish() {
  if (drawn_) std::fprintf(stderr, "\n");
  drawn_ = false;
}

}  // namespace crush::io
