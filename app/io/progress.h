// The progress line of `crushbench run`: simulated time, percent to the nearest stop criterion,
// grains, contacts, elapsed and ETA, redrawn in place with \r at most kRedrawsPerSecond times a second
// when stderr is a terminal; in logs and pipes one full line every kLogIntervalSeconds (so a slow run and a
// hung one can be told apart; a run shorter than that prints none).
#pragma once

#include <string>

#include "solver/scene/simulation.h"

namespace crush::io {

// Redraw rate limit. Unit: redraws per second.
inline constexpr double kRedrawsPerSecond = 4.0;
// Interval between progress lines when stderr is not a terminal. Unit: s.
inline constexpr double kLogIntervalSeconds = 60.0;

// Fraction in [0, 1] of the way to the closest stop criterion (plate height, load, step or time limit),
// or a negative value when no criterion gives one (e.g. deposition without a step limit).
double stop_fraction(const Simulation& sim);

// One line of text (no \r, no newline).
std::string progress_text(const Simulation& sim, double elapsed_s);

class ProgressLine {
 public:
  // enabled: draw at all (the caller passes !quiet); terminal: redraw in place (isatty(stderr)), else log lines.
  explicit ProgressLine(bool enabled, bool terminal = true) : enabled_(enabled), terminal_(terminal) {}
  void update(const Simulation& sim, double elapsed_s);
  // Ends the line (a newline) if anything was drawn.
  void finish();

 private:
  bool enabled_;
  bool terminal_;
  bool drawn_ = false;
  double last_draw_s_ = -1.0;
  std::size_t last_width_ = 0;
};

}  // namespace crush::io
