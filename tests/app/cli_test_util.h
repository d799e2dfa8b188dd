// Runs the crushbench program from tests and captures its exit code, stdout and stderr.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

extern char** environ;

namespace crush::test {

struct CliResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

inline std::string read_file(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// Runs COMMAND through the shell (pasted verbatim: quote as in a shell) and captures exit code, stdout, stderr.
inline CliResult run_command(const std::string& command) {
  static int counter = 0;
  const std::string base = std::string(CRUSHBENCH_BINARY_DIR) + "/cli_test_" + std::to_string(::getpid()) + "_" +
                           std::to_string(counter++);
  const std::string cmd = command + " >" + base + ".out 2>" + base + ".err </dev/null";
  const int status = std::system(cmd.c_str());
  CliResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_file(base + ".out");
  r.err = read_file(base + ".err");
  std::remove((base + ".out").c_str());
  std::remove((base + ".err").c_str());
  return r;
}

// Runs `build/crushbench ARGS` through the shell; ARGS is pasted verbatim (quote as in a shell).
inline CliResult run_crushbench(const std::string& args) {
  return run_command(std::string(CRUSHBENCH_BINARY_DIR) + "/crushbench " + args);
}

inline int count_lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

// A bad invocation and a word its error must name (the flag, the key or the value).
struct BadFlag {
  const char* args;
  const char* must_mention;
};

// The CLI's contract for bad input: exit code 2, one line on stderr naming the culprit, nothing on stdout.
inline void expect_one_line_usage_error(const BadFlag& f) {
  const CliResult r = run_crushbench(f.args);
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(f.must_mention), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

// A crushbench process started in the background (signal tests): stdout and stderr go to LOG.out / LOG.err.
struct Spawned {
  pid_t pid = -1;
};

inline Spawned spawn_crushbench(const std::vector<std::string>& args, const std::string& log) {
  std::vector<std::string> all = {std::string(CRUSHBENCH_BINARY_DIR) + "/crushbench"};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, (log + ".out").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, (log + ".err").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  Spawned s;
  if (posix_spawn(&s.pid, argv[0], &fa, nullptr, argv.data(), environ) != 0) s.pid = -1;
  posix_spawn_file_actions_destroy(&fa);
  return s;
}

// Waits up to `seconds` for the child; returns its wait status, or -1 (and kills it) on timeout.
inline int wait_for(pid_t pid, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  int status = 0;
  while (std::chrono::steady_clock::now() < end) {
    if (waitpid(pid, &status, WNOHANG) == pid) return status;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(pid, SIGKILL);
  waitpid(pid, &status, 0);
  return -1;
}

}  // namespace crush::test
