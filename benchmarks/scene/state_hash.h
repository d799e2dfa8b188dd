// A hash of a simulation's state, printed beside each scene benchmark's speed so that speed and
// determinism are read together: the same benchmark, built from the same sources and run twice on this
// machine, must print the same hash (the solver is deterministic: crush::Rng streams, fixed contact order,
// no thread-dependent sums; see WorldParams::threads). A different hash after a change says the change
// altered the trajectory, not only the speed.
//
// FNV-1a, 64 bit (solver/common/fnv1a.h), over the raw IEEE 754 bits of every body's id, generation,
// centroid, orientation quaternion (w, x, y, z), velocity and angular velocity, in body order; the world
// hash adds time, step count and the top plate (z, velocity). Integers and the bits of doubles are fed
// least significant byte first (the value does not depend on the host's byte order); raw bits: -0.0 and
// +0.0 hash differently, as they should for a bit-identity check.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "solver/common/fnv1a.h"
#include "solver/common/types.h"
#include "solver/dynamics/body.h"
#include "solver/dynamics/world.h"

namespace crush::bench {

inline void add_vec3(Fnv1a64& h, const Vec3& v) {
  h.add_double(v.x());
  h.add_double(v.y());
  h.add_double(v.z());
}

inline void add_quat(Fnv1a64& h, const Quat& q) {
  h.add_double(q.w());
  h.add_double(q.x());
  h.add_double(q.y());
  h.add_double(q.z());
}

inline void add_body(Fnv1a64& h, const Body& b) {
  h.add_i64(b.id);
  h.add_i64(b.generation);
  add_vec3(h, b.pose.translation);
  add_quat(h, b.pose.rotation);
  add_vec3(h, b.velocity);
  add_vec3(h, b.angular_velocity);
}

// The bodies alone (count first, so that a removed body never hashes like a shorter prefix).
inline std::uint64_t hash_bodies(const std::vector<Body>& bodies) {
  Fnv1a64 h;
  h.add_u64(static_cast<std::uint64_t>(bodies.size()));
  for (const Body& b : bodies) add_body(h, b);
  return h.value();
}

// Bodies, time, step count and the top plate.
inline std::uint64_t hash_world(const World& w) {
  Fnv1a64 h;
  h.add_u64(static_cast<std::uint64_t>(w.bodies().size()));
  for (const Body& b : w.bodies()) add_body(h, b);
  h.add_double(w.time());
  h.add_i64(w.step_count());
  h.add_double(w.top_z());
  h.add_double(w.top_velocity());
  return h.value();
}

// 16 lower-case hex digits.
inline std::string hash_hex(std::uint64_t v) {
  static const char* const kDigits = "0123456789abcdef";
  std::string s(16, '0');
  for (int i = 15; i >= 0; --i) {
    s[static_cast<std::size_t>(i)] = kDigits[v & 0xfU];
    v >>= 4;
  }
  return s;
}

}  // namespace crush::bench
