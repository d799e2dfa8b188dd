// The progress line of `crushbench run`: simulated time, percent to the nearest stop criterion,
// grains, contacts, elapsed and ETA, redrawn in place with \r at most kRedrawsPerSecond times a second,
// on stderr only when stderr is a terminal (never in logs or pipes).
#pragma once

#include <string>

#include "solver/scene/simulation.h"

namespace crush::io {

// Redraw rate limit. Unit: redraws per second.
inline constexpr double kRedrawsPerSecond = 4.0;

// Fraction in [0, 1] of the way to the closest stop criterion (plate height, load, step or time limit),
// or a negative value when no criterion gives one (e.g. deposition without a step limit).
double stop_fraction(const Simulation& sim);

// One line of text (no \r, no newline).
std::string progress_text(const Simulation& sim, double elapsed_s);

class ProgressLine {
 public:
  // enabled: draw at all (the caller passes !quiet && isatty(stderr)).
  explicit ProgressLine(bool enabled) : enabled_(enabled) {}
  void update(const Simulation& sim, double elapsed_s);
  // Ends the line (a newline) if anything was drawn.
  void finish();

 private:
  bool enabled_;
  bool drawn_ = false;
  double last_draw_s_ = -1.0;
  std::size_t last_width_ = 0;
};

}  // namespace crush::io
