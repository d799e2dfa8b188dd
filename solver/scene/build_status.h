// What building a simulation from a scene can end in: kOk, or the status of the first thing that failed
// with a one-line message naming it (the grain, the placement, the rule, the parameter).
#pragma once

#include <cstdint>
#include <string>
#include <utility>

namespace crush {

enum class BuildStatus : std::uint8_t {
  kOk = 0,
  kBadGrain,         // the grain generator failed (named in the message)
  kPlacementFailed,  // could not place the grains without overlap in the container
  kUnknownRule,      // breakage.rule is not a registered rule
  kBadParameter,     // a parameter out of its range (named in the message)
};
const char* to_string(BuildStatus s);

// The outcome of one step of a build; the result types of the steps derive from it.
struct BuildOutcome {
  BuildStatus status = BuildStatus::kOk;
  std::string message;  // one line; empty when ok
  bool ok() const { return status == BuildStatus::kOk; }
  static BuildOutcome failure(BuildStatus s, std::string why) { return {s, std::move(why)}; }
};

}  // namespace crush
