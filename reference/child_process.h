// Runs a piece of work in a forked child process with bounded address space, CPU time and wall time,
// and brings its result back through a pipe. Used where a peer library may end the process (exit(),
// abort()), crash, loop or grow without bound: Siconos numerics' readers and solvers
// (design/references.md: PROX ended a run with SIGABRT; a probe grew past 16 GB).
//
// The child: core dumps off (RLIMIT_CORE 0), RLIMIT_AS and RLIMIT_CPU set from the limits, stdout and
// stderr sent to a pipe whose last bytes the parent keeps (Siconos prints its own messages there), OpenMP
// set to one thread. It runs `work`, writes the returned bytes framed with their length, and ends with
// _exit (no atexit handlers, no flush of inherited buffers). A std::bad_alloc in the work is reported as
// kOutOfMemory, another exception as kException (its what() in the reason).
//
// The parent waits with poll() until the wall limit, kills the child (SIGKILL) past it, and reaps it.
//
// Requirements on the caller: the calling process must be single-threaded at the fork (fork copies only
// the calling thread; a lock held by another thread would stay locked in the child) and must not have run
// an OpenMP parallel region with more than one thread before (GNU libgomp's thread pool does not survive
// fork: the child hangs in its next parallel region; measured here). stdio buffers are flushed before
// the fork so that nothing buffered is written twice.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

namespace crush {

struct ChildLimits {
  double wall_seconds = 0.0;      // the parent kills the child after this long; 0 = no limit
  double cpu_seconds = 0.0;       // RLIMIT_CPU (rounded up to whole seconds, at least 1); 0 = no limit
  std::size_t memory_bytes = 0;   // RLIMIT_AS of the child; 0 = no limit. Not applied under
                                  // AddressSanitizer (its shadow memory needs terabytes of address space).
  std::size_t output_tail_bytes = 2048;   // how much of the child's stdout/stderr to keep (the end)
};

enum class ChildStatus : std::uint8_t {
  kOk = 0,          // the work returned and its bytes arrived complete; the child exited 0
  kStartFailed,     // pipe() or fork() failed in the parent
  kExited,          // the child ended with a non-zero code (e.g. exit(1) inside the library) or without
                    // a complete report
  kSignalled,       // the child was ended by a signal (SIGSEGV, SIGABRT, ...) other than the limits'
  kCpuLimit,        // SIGXCPU (or SIGKILL past the hard CPU limit): RLIMIT_CPU reached
  kWallTimeout,     // the parent killed it at the wall limit
  kOutOfMemory,     // std::bad_alloc in the work (the address-space limit, or real exhaustion)
  kException,       // another C++ exception escaped the work
};
const char* to_string(ChildStatus s);

struct ChildOutcome {
  ChildStatus status = ChildStatus::kStartFailed;
  int exit_code = -1;          // when the child exited
  int signal = 0;              // when a signal ended it
  std::string payload;         // the work's bytes (kOk only)
  std::string output_tail;     // the last bytes the child wrote to stdout/stderr
  std::string exception_what;  // kException / kOutOfMemory
  double wall_seconds = 0.0;   // from fork to reaping, as seen by the parent

  // One line: "ok", "exit code 1", "signal 11 (SIGSEGV)", "wall-time limit 5 s", ... followed by the last
  // line the child printed, when there is one.
  std::string reason() const;
};

// Runs work() in a child under `limits` (see the top of this file).
ChildOutcome run_in_child(const std::function<std::string()>& work, const ChildLimits& limits);

}  // namespace crush
