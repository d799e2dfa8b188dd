// Crash containment (reference/child_process.h): a child that returns, exits, aborts, segfaults, loops,
// burns CPU, runs out of memory or throws is reported with the matching status, the parent goes on, and
// the next child runs normally.
#include "reference/child_process.h"

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace crush {
namespace {

// AddressSanitizer catches SIGSEGV itself and, with abort_on_error=1 (make sanitize), ends the process
// with SIGABRT after its report: the crash is contained all the same, under another signal.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kAsan = true;
#else
constexpr bool kAsan = false;
#endif

ChildLimits quick_limits() {
  ChildLimits l;
  l.wall_seconds = 10.0;
  l.cpu_seconds = 5.0;
  l.memory_bytes = std::size_t{1} << 30;
  return l;
}

TEST(ChildProcess, ReturnsThePayload) {
  const ChildOutcome o = run_in_child([] { return std::string("result bytes"); }, quick_limits());
  EXPECT_EQ(o.status, ChildStatus::kOk) << o.reason();
  EXPECT_EQ(o.payload, "result bytes");
  EXPECT_EQ(o.exit_code, 0);
  EXPECT_EQ(o.reason(), "ok");
}

TEST(ChildProcess, LargePayloadArrivesWhole) {
  // Far beyond a pipe's buffer (64 KiB): the parent must read while the child writes.
  std::string big(10 * 1024 * 1024 + 7, 'x');
  for (std::size_t i = 0; i < big.size(); i += 4097) big[i] = static_cast<char>('a' + i % 26);
  const ChildOutcome o = run_in_child([&] { return big; }, quick_limits());
  ASSERT_EQ(o.status, ChildStatus::kOk) << o.reason();
  EXPECT_EQ(o.payload, big);
}

TEST(ChildProcess, ExitInsideTheWorkIsReported) {
  const ChildOutcome o = run_in_child(
      []() -> std::string {
        std::printf("Numerics error: something is wrong\n");
        std::exit(3);
      },
      quick_limits());
  EXPECT_EQ(o.status, ChildStatus::kExited);
  EXPECT_EQ(o.exit_code, 3);
  EXPECT_NE(o.reason().find("code 3"), std::string::npos) << o.reason();
  EXPECT_NE(o.reason().find("Numerics error"), std::string::npos) << o.reason();   // the child's last line
}

TEST(ChildProcess, AbortIsASignal) {
  const ChildOutcome o = run_in_child([]() -> std::string { std::abort(); }, quick_limits());
  EXPECT_EQ(o.status, ChildStatus::kSignalled);
  EXPECT_EQ(o.signal, SIGABRT);
  EXPECT_NE(o.reason().find("SIGABRT"), std::string::npos) << o.reason();
}

TEST(ChildProcess, SegfaultIsASignalAndTheNextChildRuns) {
  const ChildOutcome crash = run_in_child(
      []() -> std::string {
        ::raise(SIGSEGV);
        return "not reached";
      },
      quick_limits());
  EXPECT_EQ(crash.status, ChildStatus::kSignalled);
  if (kAsan && crash.signal == SIGABRT) {
    EXPECT_NE(crash.output_tail.find("AddressSanitizer"), std::string::npos) << crash.output_tail;
  } else {
    EXPECT_EQ(crash.signal, SIGSEGV);
    EXPECT_NE(crash.reason().find("SIGSEGV"), std::string::npos);
  }
  const ChildOutcome next = run_in_child([] { return std::string("fine"); }, quick_limits());
  EXPECT_EQ(next.status, ChildStatus::kOk);
  EXPECT_EQ(next.payload, "fine");
}

TEST(ChildProcess, WallTimeLimitKillsASleeper) {
  ChildLimits l = quick_limits();
  l.wall_seconds = 0.5;
  const auto t0 = std::chrono::steady_clock::now();
  const ChildOutcome o = run_in_child(
      []() -> std::string {
        std::this_thread::sleep_for(std::chrono::seconds(30));
        return "late";
      },
      l);
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(o.status, ChildStatus::kWallTimeout);
  EXPECT_GE(o.wall_seconds, 0.5);
  EXPECT_LT(elapsed, 10.0);   // killed near 0.5 s, not after the 30 s sleep (generous for a loaded machine)
  EXPECT_NE(o.reason().find("wall-time"), std::string::npos);
}

TEST(ChildProcess, CpuTimeLimitStopsABusyLoop) {
  ChildLimits l = quick_limits();
  l.cpu_seconds = 1.0;
  l.wall_seconds = 60.0;
  const ChildOutcome o = run_in_child(
      []() -> std::string {
        volatile double x = 0.0;
        for (;;) x = x + 1.0;
      },
      l);
  EXPECT_EQ(o.status, ChildStatus::kCpuLimit) << o.reason();
}

TEST(ChildProcess, AddressSpaceLimitGivesOutOfMemory) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "no address-space limit under AddressSanitizer";
#endif
  ChildLimits l = quick_limits();
  l.memory_bytes = std::size_t{512} << 20;
  const ChildOutcome o = run_in_child(
      []() -> std::string {
        std::vector<double> v(std::size_t{1} << 28);   // 2 GiB
        v[v.size() - 1] = 1.0;
        return std::to_string(v.back());
      },
      l);
  EXPECT_EQ(o.status, ChildStatus::kOutOfMemory) << o.reason();
}

TEST(ChildProcess, ExceptionIsReportedWithItsMessage) {
  const ChildOutcome o =
      run_in_child([]() -> std::string { throw std::runtime_error("the work failed"); }, quick_limits());
  EXPECT_EQ(o.status, ChildStatus::kException);
  EXPECT_NE(o.reason().find("the work failed"), std::string::npos);
}

TEST(ChildProcess, ChildOutputDoesNotReachTheParentsStdout) {
  testing::internal::CaptureStdout();
  const ChildOutcome o = run_in_child(
      [] {
        std::printf("chatter of a peer library\n");
        return std::string("ok");
      },
      quick_limits());
  const std::string parent_out = testing::internal::GetCapturedStdout();
  EXPECT_EQ(o.status, ChildStatus::kOk);
  EXPECT_EQ(parent_out.find("chatter"), std::string::npos);
  EXPECT_NE(o.output_tail.find("chatter of a peer library"), std::string::npos);
}

}  // namespace
}  // namespace crush
