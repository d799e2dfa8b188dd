// The output of every narrow-phase query (the in-house common plane and, through reference/, FCL,
// libccd, Bullet and the oracle), so that tests, contact-check and benchmarks treat all alike.
#pragma once

#include <array>
#include <cstdint>

#include "solver/common/types.h"

namespace crush {

enum class ContactStatus : std::uint8_t {
  kOk = 0,          // result valid (gap may be positive: separated, with the exact distance)
  kNotConverged,    // iteration cap reached; result is the last iterate, not to be trusted
  kDegenerate,      // degenerate geometry (zero-volume shape, coincident centres with no direction)
  kInvalidInput,    // NaN/inf in a pose or shape
  kMethodFailed,    // a reference library reported failure or returned NaN
  kMissedOverlap,   // a method reported no collision for a pair the caller knows overlaps (set by callers)
};
const char* to_string(ContactStatus s);

enum class ContactType : std::uint8_t {
  kNone = 0,   // no contact points (far apart, or a method without manifold returning nothing)
  kPoint,      // vertex-face, edge-edge (crossing): one point
  kLine,       // edge-face, parallel edges: two points
  kArea,       // face-face: the clipped overlap polygon, several points
};
const char* to_string(ContactType t);

struct ContactPoint {
  Vec3 position = Vec3::Zero();  // world frame, midway between the two surfaces along the normal
  double gap = 0.0;              // signed distance along the normal at this point (negative = overlap)
};

inline constexpr int kMaxContactPoints = 16;

struct ContactResult {
  ContactStatus status = ContactStatus::kDegenerate;
  ContactType type = ContactType::kNone;
  // Unit common normal, pointing from body A towards body B (B is pushed along +normal).
  Vec3 normal = Vec3::UnitZ();
  // Signed gap: the exact distance when separated (> 0), minus the penetration depth (minimum
  // translation distance) when overlapping (< 0).
  double gap = 0.0;
  int point_count = 0;
  std::array<ContactPoint, kMaxContactPoints> points{};
  int iterations = 0;   // method's own iteration count (search steps, GJK/EPA iterations)

  void add_point(const Vec3& x, double g) {
    if (point_count < kMaxContactPoints) points[static_cast<std::size_t>(point_count++)] = {x, g};
  }
};

}  // namespace crush
