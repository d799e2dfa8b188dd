#include "solver/common/rng.h"

#include <cmath>

#include <gtest/gtest.h>

namespace crush {
namespace {

TEST(Rng, UniformInRangeWithRightMean) {
  Rng rng(1);
  const int n = 200000;
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
  }
  // Mean 1/2 with standard error 1/sqrt(12 n); 5 sigma.
  EXPECT_NEAR(sum / n, 0.5, 5.0 / std::sqrt(12.0 * n));
}

TEST(Rng, BelowIsUnbiased) {
  Rng rng(2);
  const int n = 60000;
  int counts[3] = {0, 0, 0};
  for (int i = 0; i < n; ++i) ++counts[rng.below(3)];
  for (int c : counts) EXPECT_NEAR(c, n / 3.0, 5.0 * std::sqrt(n * (1.0 / 3) * (2.0 / 3)));
}

TEST(Rng, UnitVectorsAndRotations) {
  Rng rng(3);
  Vec3 mean = Vec3::Zero();
  const int n = 50000;
  for (int i = 0; i < n; ++i) {
    const Vec3 u = rng.unit_vector();
    ASSERT_NEAR(u.norm(), 1.0, 1e-15);
    mean += u;
    ASSERT_NEAR(rng.rotation().norm(), 1.0, 1e-15);
  }
  // Isotropy: each component of the mean has standard error 1/sqrt(3n).
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(mean[k] / n, 0.0, 5.0 / std::sqrt(3.0 * n));
}

TEST(Rng, SkipReproducesTheStream) {
  Rng a(9), b(9);
  for (int i = 0; i < 17; ++i) a.uniform();
  a.unit_vector();
  const std::uint64_t used = a.draws();
  b.skip(used);
  EXPECT_EQ(a.draws(), b.draws());
  EXPECT_EQ(a.next_u64(), b.next_u64());
}

TEST(Rng, SameSeedSameBits) {
  Rng a(123), b(123), c(124);
  for (int i = 0; i < 100; ++i) {
    const double x = a.uniform();
    EXPECT_EQ(x, b.uniform());
    (void)c;
  }
  Rng d(123);
  EXPECT_NE(d.uniform(), c.uniform());
}

}  // namespace
}  // namespace crush
