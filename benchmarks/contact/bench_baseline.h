// The in-run baseline of a tracked benchmark: in every iteration the measured code and a baseline on the same
// input (libccd MPR on the same pairs, the uniform grid on the same boxes) are both timed with this thread's
// CPU clock, and the benchmark reports
//   ratio        = measured CPU time / baseline CPU time, summed over the iterations of the run (repetition),
//   baseline_ns  = the baseline's CPU time per item (pair or grain), information only.
// A slower or busier machine slows both alike, so the ratio is what scripts/bench-compare tracks across days and
// machines; absolute times are shown as information. The caller pauses the benchmark's timer around the
// baseline, so the benchmark's own time stays the measured code's alone.
#pragma once

#include <benchmark/benchmark.h>

#include <time.h>

namespace crush::bench {

class BaselineRatio {
 public:
  void start_measured() { t0_ = now(); }
  void stop_measured() { measured_ += now() - t0_; }
  void start_baseline() { t0_ = now(); }
  void stop_baseline() { baseline_ += now() - t0_; }

  // items: items processed in the run (pairs or grains), for baseline_ns.
  void set_counters(benchmark::State& state, double items) const {
    state.counters["ratio"] = baseline_ > 0.0 ? measured_ / baseline_ : 0.0;
    state.counters["baseline_ns"] = items > 0.0 ? 1e9 * baseline_ / items : 0.0;
  }

 private:
  static double now() {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
  }
  double t0_ = 0.0;
  double measured_ = 0.0;
  double baseline_ = 0.0;
};

}  // namespace crush::bench
