// Subcommands of the crushbench program register themselves here (one file app/cmd_<name>.cpp each),
// so adding a subcommand touches no other file.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace crush::app {

// Exit codes of every subcommand.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;    // the run worked but a check failed (validate, tests of results)
inline constexpr int kExitUsage = 2;      // bad flags, bad scene keys or values, missing files

// Thrown by a subcommand for bad input: main prints "crushbench <cmd>: error: <what>" on one line and exits 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// One seed range everywhere: the scene key `seed`, `--seed` of run, ensemble, grain, contact-check and
// contact-stability, and every realisation seed an ensemble assigns (S + k) are integers in [0, 2^63 - 1].
// A value outside it is refused (exit 2), never clamped or wrapped.
inline constexpr std::uint64_t kMaxSeed = 9223372036854775807ULL;

// CLI11 check of a --seed value on its text, before any conversion: decimal digits only, at most kMaxSeed.
inline CLI::Validator seed_range() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        bool ok = !text.empty() && text.size() <= 19;
        for (char c : text) ok = ok && c >= '0' && c <= '9';
        if (ok && std::stoull(text) > kMaxSeed) ok = false;
        return ok ? std::string() : "'" + text + "': a seed is an integer in [0, " + std::to_string(kMaxSeed) + "]";
      },
      "SEED in [0, 2^63-1]");
}

struct CommandSpec {
  std::string name;
  std::string description;
  // Adds the subcommand's options to `sub` and returns the function that runs it (its exit code).
  std::function<std::function<int()>(CLI::App& sub)> setup;
};

// Called from a static initialiser in each cmd_*.cpp. Returns true so it can initialise a bool.
bool register_command(CommandSpec spec);
const std::vector<CommandSpec>& registered_commands();

}  // namespace crush::app
