// FNV-1a, 64 bit (Fowler, Noll, Vo): h = offset basis; for each byte: h ^= byte, h *= prime, with the
// offset basis 0xcbf29ce484222325 and the prime 0x100000001b3 (mod 2^64). A fast, non-cryptographic
// fingerprint: the checkpoint's payload check, the scene benchmarks' state hash, contact-check's pair hash.
//
// Integers and the raw IEEE 754 bits of doubles are fed least significant byte first, so a value does not
// depend on the host's byte order; raw bits mean -0.0 and +0.0 hash differently (a bit-identity check).
// Header-only, no I/O.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace crush {

inline constexpr std::uint64_t kFnv1aOffsetBasis = 0xcbf29ce484222325ULL;
inline constexpr std::uint64_t kFnv1aPrime = 0x100000001b3ULL;

class Fnv1a64 {
 public:
  void add_bytes(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) {
      h_ ^= static_cast<std::uint64_t>(p[i]);
      h_ *= kFnv1aPrime;
    }
  }
  void add_u64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) {
      const auto byte = static_cast<unsigned char>((v >> (8 * i)) & 0xffU);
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
  std::uint64_t value() const { return h_; }

 private:
  std::uint64_t h_ = kFnv1aOffsetBasis;
};

// FNV-1a of n bytes.
inline std::uint64_t fnv1a(const void* data, std::size_t n) {
  Fnv1a64 h;
  h.add_bytes(data, n);
  return h.value();
}

}  // namespace crush
