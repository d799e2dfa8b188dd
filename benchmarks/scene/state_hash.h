// A hash of a simulation's state, printed beside each scene benchmark's speed so that speed and
// determinism are read together: the same benchmark, built from the same sources and run twice on this
// machine, must print the same hash (the solver is deterministic: crush::Rng streams, fixed contact order,
// no thread-dependent sums; see WorldParams::threads). A different hash after a change says the change
// altered the trajectory, not only the speed.
//
// FNV-1a, 64 bit (Fowler, Noll, Vo: offset basis 0xcbf29ce484222325, prime 0x100000001b3), over the raw
// IEEE 754 bits of every body's id, generation, centroid, orientation quaternion (w, x, y, z), velocity and
// angular velocity, in body order; the world hash adds time, step count and the top plate (z, velocity).
// Integers and the bits of doubles are fed byte by byte, least significant first, so the value does not
// depend on the host's byte order. Raw bits: -0.0 and +0.0 hash differently, as they should for a
// bit-identity check.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "solver/common/types.h"
#include "solver/dynamics/body.h"
#include "solver/dynamics/world.h"

namespace crush::bench {

inline constexpr std::uint64_t kFnvOffsetBasis = 0xcbf29ce484222325ULL;
inline constexpr std::uint64_t kFnvPrime = 0x100000001b3ULL;

class Fnv1a64 {
 public:
  void add_bytes(const void* data, std::size_t n) {
    const unsigned char* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) {
      h_ ^= static_cast<std::uint64_t>(p[i]);
      h_ *= kFnvPrime;
    }
  }
  void add_u64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) {
      const unsigned char byte = static_cast<unsigned char>((v >> (8 * i)) & 0xffU);
      add_bytes(&byte, 1);
    }
  }
  void add_i64(std::int64_t v) { add_u64(static_cast<std::uint64_t>(v)); }
  void add_double(double x) {
    std::uint64_t bits = 0;
    static_assert(sizeof bits == sizeof x, "double must be 64 bit");
    std::memcpy(&bits, &x, sizeof bits);
    add_u64(bits);
  }
  void add_vec3(const Vec3& v) {
    add_double(v.x());
    add_double(v.y());
    add_double(v.z());
  }
  void add_quat(const Quat& q) {
    add_double(q.w());
    add_double(q.x());
    add_double(q.y());
    add_double(q.z());
  }
  std::uint64_t value() const { return h_; }

 private:
  std::uint64_t h_ = kFnvOffsetBasis;
};

inline void add_body(Fnv1a64& h, const Body& b) {
  h.add_i64(b.id);
  h.add_i64(b.generation);
  h.add_vec3(b.pose.translation);
  h.add_quat(b.pose.rotation);
  h.add_vec3(b.velocity);
  h.add_vec3(b.angular_velocity);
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
