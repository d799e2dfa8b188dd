// A seeded random generator whose samples are the same bits on every platform.
//
// std::mt19937_64's raw output is fixed by the C++ standard, but std::uniform_real_distribution and
// std::normal_distribution are not (each library implements them differently). So every sample here
// is derived from the raw 64-bit engine output with +, *, / and sqrt only, which IEEE 754 rounds
// exactly the same everywhere. No trigonometry or logarithms from libm, whose last bits vary.
#pragma once

#include <cstdint>
#include <random>

#include "solver/common/types.h"

namespace crush {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}

  std::uint64_t next_u64() {
    ++draws_;
    return engine_();
  }

  // Uniform in [0, 1): the top 53 bits of one engine draw, scaled by 2^-53.
  double uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }

  // Raw engine draws so far; a generator re-seeded and advanced by skip(draws()) continues identically
  // (checkpoints store seed and draw count instead of the engine's state).
  std::uint64_t draws() const { return draws_; }
  void skip(std::uint64_t n) {
    engine_.discard(n);
    draws_ += n;
  }

  // Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

  // Uniform integer in [0, n) without modulo bias (rejection on the top of the range). n > 0.
  std::uint64_t below(std::uint64_t n);

  // Uniform direction on the unit sphere: Marsaglia (1972) rejection, no trigonometry.
  Vec3 unit_vector();

  // Uniform rotation (unit quaternion) from four normals via Marsaglia's two-disc method.
  Quat rotation();

  // Standard normal by the Marsaglia polar method. Uses std::log (libm): close to, but not
  // guaranteed, bit-identical across libm implementations; geometry generation never calls it.
  double normal();

 private:
  std::mt19937_64 engine_;
  std::uint64_t draws_ = 0;
};

}  // namespace crush
