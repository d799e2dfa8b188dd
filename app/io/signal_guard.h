// SIGINT/SIGTERM as a flag that a long command checks between its steps (crushbench run, solve-replay).
// While a SignalGuard lives, the two signals only set the flag; the previous handlers come back when it
// ends. SA_RESETHAND: a second signal (while the last files are written) ends the process at once, and the
// atomic writes (atomic_file.h) keep the previous files intact then.
#pragma once

#include <signal.h>

namespace crush::io {

class SignalGuard {
 public:
  SignalGuard();   // clears the flag
  ~SignalGuard();
  SignalGuard(const SignalGuard&) = delete;
  SignalGuard& operator=(const SignalGuard&) = delete;

 private:
  struct sigaction old_int_ {};
  struct sigaction old_term_ {};
};

// The signal received since the last SignalGuard was made (SIGINT or SIGTERM), or 0. Async-signal-safe to
// read from any thread.
int pending_signal();

// The exit code of a command stopped by the signal (128 + signal), and the signal's name.
inline constexpr int kExitInterruptedInt = 130;   // 128 + SIGINT
inline constexpr int kExitInterruptedTerm = 143;  // 128 + SIGTERM
inline int interrupted_exit_code(int sig) { return sig == SIGTERM ? kExitInterruptedTerm : kExitInterruptedInt; }
inline const char* signal_name(int sig) { return sig == SIGTERM ? "SIGTERM" : "SIGINT"; }

}  // namespace crush::io
