// SIGINT/SIGTERM as a flag that a long command checks between its steps (crushbench run, solve-replay).
// While a SignalGuard lives, the two signals only set the flag; the previous handlers come back when it
// ends. SA_RESETHAND: a second signal (while the last files are written) ends the process at once, and the
// atomic writes (atomic_file.h) keep the previous files intact then.
#pragma once

namespace crush::io {

class SignalGuard {
 public:
  SignalGuard();   // clears the flag
  ~SignalGuard();
  SignalGuard(const SignalGuard&) = delete;
  SignalGuard& operator=(const SignalGuard&) = delete;
};

// The signal received since the last SignalGuard was made (SIGINT or SIGTERM), or 0. Async-signal-safe to
// read from any thread.
int pending_signal();

// 128 + the signal: the exit code of a command stopped by it (130 SIGINT, 143 SIGTERM).
inline int exit_code_of_signal(int sig) { return 128 + sig; }

}  // namespace crush::io
