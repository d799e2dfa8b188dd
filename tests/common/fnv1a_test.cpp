// FNV-1a (solver/common/fnv1a.h): the published 64-bit FNV-1a test vectors, byte order of integers and
// doubles, and the one-shot function against the incremental one.
#include "solver/common/fnv1a.h"

#include <gtest/gtest.h>

#include <cstring>
#include <string>

namespace crush {
namespace {

std::uint64_t fnv_of(const std::string& s) { return fnv1a(s.data(), s.size()); }

// Test vectors of the FNV reference (Noll, "FNV hash" test suite, 64-bit FNV-1a).
TEST(Fnv1a, PublishedTestVectors) {
  EXPECT_EQ(fnv_of(""), 0xcbf29ce484222325ULL);
  EXPECT_EQ(fnv_of("a"), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(fnv_of("b"), 0xaf63df4c8601f1a5ULL);
  EXPECT_EQ(fnv_of("foobar"), 0x85944171f73967e8ULL);
}

TEST(Fnv1a, IncrementalEqualsOneShot) {
  const std::string s = "crushbench checkpoint payload";
  Fnv1a64 h;
  h.add_bytes(s.data(), 10);
  h.add_bytes(s.data() + 10, s.size() - 10);
  EXPECT_EQ(h.value(), fnv_of(s));
  Fnv1a64 empty;
  empty.add_bytes(nullptr, 0);
  EXPECT_EQ(empty.value(), kFnv1aOffsetBasis);
}

TEST(Fnv1a, IntegersAreFedLeastSignificantByteFirst) {
  Fnv1a64 a, b;
  a.add_u64(0x0807060504030201ULL);
  const unsigned char bytes[8] = {1, 2, 3, 4, 5, 6, 7, 8};
  b.add_bytes(bytes, sizeof bytes);
  EXPECT_EQ(a.value(), b.value());
  Fnv1a64 c, d;
  c.add_i64(-1);
  d.add_u64(~0ULL);
  EXPECT_EQ(c.value(), d.value());
}

TEST(Fnv1a, DoublesAreTheirRawBitsLeastSignificantByteFirst) {
  const double x = 1.0 / 3.0;
  std::uint64_t bits = 0;
  std::memcpy(&bits, &x, sizeof bits);
  Fnv1a64 a, b;
  a.add_double(x);
  b.add_u64(bits);
  EXPECT_EQ(a.value(), b.value());
  Fnv1a64 plus, minus;
  plus.add_double(0.0);
  minus.add_double(-0.0);
  EXPECT_NE(plus.value(), minus.value());  // raw bits: a bit-identity check, not a numeric one
}

}  // namespace
}  // namespace crush
