#include "reference/child_process.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/time.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <new>
#include <thread>

#ifdef _OPENMP
#include <omp.h>
#endif

#if defined(__SANITIZE_ADDRESS__)
#define CRUSH_CHILD_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define CRUSH_CHILD_ASAN 1
#endif
#endif

namespace crush {

const char* to_string(ChildStatus s) {
  switch (s) {
    case ChildStatus::kOk: return "ok";
    case ChildStatus::kStartFailed: return "start_failed";
    case ChildStatus::kExited: return "exited";
    case ChildStatus::kSignalled: return "signalled";
    case ChildStatus::kCpuLimit: return "cpu_limit";
    case ChildStatus::kWallTimeout: return "wall_timeout";
    case ChildStatus::kOutOfMemory: return "out_of_memory";
    case ChildStatus::kException: return "exception";
  }
  return "unknown";
}

namespace {

// Frame tags of the result pipe: one tag byte, 8 bytes of length, the bytes.
constexpr char kTagResult = 'R';
constexpr char kTagBadAlloc = 'M';
constexpr char kTagException = 'E';

const char* signal_name(int sig) {
  switch (sig) {
    case SIGSEGV: return "SIGSEGV";
    case SIGABRT: return "SIGABRT";
    case SIGBUS: return "SIGBUS";
    case SIGFPE: return "SIGFPE";
    case SIGILL: return "SIGILL";
    case SIGKILL: return "SIGKILL";
    case SIGTERM: return "SIGTERM";
    case SIGXCPU: return "SIGXCPU";
    case SIGPIPE: return "SIGPIPE";
    default: return "signal";
  }
}

bool write_all(int fd, const char* data, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, data, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    data += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

void write_frame(int fd, char tag, const std::string& bytes) {
  const std::uint64_t len = bytes.size();
  char header[9];
  header[0] = tag;
  std::memcpy(header + 1, &len, sizeof len);
  if (write_all(fd, header, sizeof header)) write_all(fd, bytes.data(), bytes.size());
}

void set_limit(int resource, rlim_t value) {
  struct rlimit rl;
  rl.rlim_cur = value;
  rl.rlim_max = value;
  ::setrlimit(resource, &rl);
}

[[noreturn]] void child_main(const std::function<std::string()>& work, const ChildLimits& limits, int result_fd,
                             int output_fd) {
  ::dup2(output_fd, STDOUT_FILENO);
  ::dup2(output_fd, STDERR_FILENO);
  if (output_fd != STDOUT_FILENO && output_fd != STDERR_FILENO) ::close(output_fd);
  set_limit(RLIMIT_CORE, 0);
#ifndef CRUSH_CHILD_ASAN
  if (limits.memory_bytes > 0) set_limit(RLIMIT_AS, static_cast<rlim_t>(limits.memory_bytes));
#endif
  if (limits.cpu_seconds > 0.0) {
    const rlim_t soft = static_cast<rlim_t>(std::max(1.0, std::ceil(limits.cpu_seconds)));
    struct rlimit rl;
    rl.rlim_cur = soft;       // SIGXCPU
    rl.rlim_max = soft + 1;   // SIGKILL one second later if SIGXCPU is caught or ignored
    ::setrlimit(RLIMIT_CPU, &rl);
  }
#ifdef _OPENMP
  omp_set_num_threads(1);
#endif
  try {
    const std::string out = work();
    write_frame(result_fd, kTagResult, out);
  } catch (const std::bad_alloc& e) {
    write_frame(result_fd, kTagBadAlloc, e.what());
  } catch (const std::exception& e) {
    write_frame(result_fd, kTagException, e.what());
  } catch (...) {
    write_frame(result_fd, kTagException, "unknown exception");
  }
  std::fflush(stdout);
  std::fflush(stderr);
  ::close(result_fd);
  ::_exit(0);
}

std::string last_line(const std::string& text) {
  std::size_t end = text.find_last_not_of(" \t\r\n");
  if (end == std::string::npos) return "";
  std::size_t start = text.find_last_of('\n', end);
  start = start == std::string::npos ? 0 : start + 1;
  std::string line = text.substr(start, end - start + 1);
  if (line.size() > 200) line = line.substr(0, 200) + "...";
  return line;
}

std::string format_seconds(double s) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g s", s);
  return buf;
}

}  // namespace

std::string ChildOutcome::reason() const {
  std::string r;
  switch (status) {
    case ChildStatus::kOk: r = "ok"; break;
    case ChildStatus::kStartFailed: r = "could not start a child process (pipe/fork failed)"; break;
    case ChildStatus::kExited: r = "child exited with code " + std::to_string(exit_code) + " without a result"; break;
    case ChildStatus::kSignalled:
      r = "child ended by signal " + std::to_string(signal) + " (" + signal_name(signal) + ")";
      break;
    case ChildStatus::kCpuLimit: r = "CPU-time limit reached"; break;
    case ChildStatus::kWallTimeout: r = "wall-time limit reached, killed after " + format_seconds(wall_seconds); break;
    case ChildStatus::kOutOfMemory: r = "out of memory (std::bad_alloc: " + exception_what + ")"; break;
    case ChildStatus::kException: r = "exception: " + exception_what; break;
  }
  if (status != ChildStatus::kOk) {
    const std::string line = last_line(output_tail);
    if (!line.empty()) r += "; last output: " + line;
  }
  return r;
}

ChildOutcome run_in_child(const std::function<std::string()>& work, const ChildLimits& limits) {
  ChildOutcome out;
  int result_pipe[2];
  int output_pipe[2];
  if (::pipe(result_pipe) != 0) return out;
  if (::pipe(output_pipe) != 0) {
    ::close(result_pipe[0]);
    ::close(result_pipe[1]);
    return out;
  }
  std::fflush(nullptr);
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid < 0) {
    for (int fd : {result_pipe[0], result_pipe[1], output_pipe[0], output_pipe[1]}) ::close(fd);
    return out;
  }
  if (pid == 0) {
    ::close(result_pipe[0]);
    ::close(output_pipe[0]);
    child_main(work, limits, result_pipe[1], output_pipe[1]);
  }
  ::close(result_pipe[1]);
  ::close(output_pipe[1]);

  std::string result_bytes;
  std::string output;
  const std::size_t keep = std::max<std::size_t>(limits.output_tail_bytes, 1);
  int fds[2] = {result_pipe[0], output_pipe[0]};
  const bool has_deadline = limits.wall_seconds > 0.0;
  const auto deadline = t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                 std::chrono::duration<double>(has_deadline ? limits.wall_seconds : 0.0));
  bool timed_out = false;
  int wstatus = 0;
  bool reaped = false;
  struct rusage usage {};
  char buf[65536];
  for (;;) {
    int timeout_ms = 100;
    if (has_deadline) {
      // Rounded up: a truncated remainder (under 1 ms left) would end the wait before the deadline, and the
      // reported wall time would fall short of the limit (measured: 0.49995 s for a 0.5 s limit).
      const auto now = std::chrono::steady_clock::now();
      if (now >= deadline) {
        timed_out = true;
        break;
      }
      const auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline - now);
      timeout_ms = static_cast<int>(std::min<long long>(left.count(), 100));
    }
    struct pollfd pfd[2];
    int nfds = 0;
    for (int k = 0; k < 2; ++k) {
      if (fds[k] >= 0) {
        pfd[nfds].fd = fds[k];
        pfd[nfds].events = POLLIN;
        pfd[nfds].revents = 0;
        ++nfds;
      }
    }
    if (nfds == 0) {
      // Both pipes closed: the child is ending; reap it (or keep waiting until the deadline).
      const pid_t w = ::wait4(pid, &wstatus, WNOHANG, &usage);
      if (w == pid) {
        reaped = true;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      continue;
    }
    const int rc = ::poll(pfd, static_cast<nfds_t>(nfds), timeout_ms);
    if (rc < 0 && errno != EINTR) break;
    if (rc <= 0) continue;
    for (int k = 0; k < nfds; ++k) {
      if ((pfd[k].revents & (POLLIN | POLLHUP | POLLERR)) == 0) continue;
      const ssize_t n = ::read(pfd[k].fd, buf, sizeof buf);
      if (n < 0 && errno == EINTR) continue;
      const bool is_result = pfd[k].fd == result_pipe[0];
      if (n <= 0) {
        ::close(pfd[k].fd);
        fds[is_result ? 0 : 1] = -1;
        continue;
      }
      if (is_result) {
        result_bytes.append(buf, static_cast<std::size_t>(n));
      } else {
        output.append(buf, static_cast<std::size_t>(n));
        if (output.size() > 2 * keep) output.erase(0, output.size() - keep);
      }
    }
  }
  if (!reaped) {
    if (timed_out) ::kill(pid, SIGKILL);
    ::wait4(pid, &wstatus, 0, &usage);
  }
  for (int fd : fds) {
    if (fd >= 0) ::close(fd);
  }
  out.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.output_tail = output.size() > keep ? output.substr(output.size() - keep) : output;

  if (timed_out) {
    out.status = ChildStatus::kWallTimeout;
    return out;
  }
  if (WIFSIGNALED(wstatus)) {
    out.signal = WTERMSIG(wstatus);
    const double cpu = static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
                       1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
    const bool cpu_kill = limits.cpu_seconds > 0.0 &&
                          (out.signal == SIGXCPU || (out.signal == SIGKILL && cpu >= std::ceil(limits.cpu_seconds)));
    out.status = cpu_kill ? ChildStatus::kCpuLimit : ChildStatus::kSignalled;
    return out;
  }
  out.exit_code = WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : -1;
  // A complete frame: tag + length + that many bytes.
  bool complete = false;
  char tag = 0;
  if (result_bytes.size() >= 9) {
    std::uint64_t len = 0;
    std::memcpy(&len, result_bytes.data() + 1, sizeof len);
    if (result_bytes.size() == 9 + len) {
      complete = true;
      tag = result_bytes[0];
    }
  }
  if (out.exit_code != 0 || !complete) {
    out.status = ChildStatus::kExited;
    return out;
  }
  std::string bytes = result_bytes.substr(9);
  if (tag == kTagResult) {
    out.status = ChildStatus::kOk;
    out.payload = std::move(bytes);
  } else if (tag == kTagBadAlloc) {
    out.status = ChildStatus::kOutOfMemory;
    out.exception_what = std::move(bytes);
  } else {
    out.status = ChildStatus::kException;
    out.exception_what = std::move(bytes);
  }
  return out;
}

}  // namespace crush
