#include "solver/dynamics/local_coulomb.h"

#include <cmath>
#include <cstdio>
#include <limits>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "solver/common/rng.h"

namespace crush {
namespace {

// Single-contact Siconos error normalised like fc3d_compute_error for one contact: / |b|.
double relative_error(const Mat3& W, const Vec3& b, double mu, const Vec3& r) {
  const Vec3 u = W * r + b;
  return std::sqrt(local_coulomb_error_squared(r, u, mu)) / b.norm();
}

// Random SPD block with eigenvalues in [lo, hi] (log-uniform) and a random orientation, so normal and
// tangential directions are strongly coupled.
Mat3 random_spd(Rng& rng, double lo, double hi) {
  const Mat3 Q = rng.rotation().toRotationMatrix();
  Vec3 ev;
  for (int i = 0; i < 3; ++i) ev(i) = lo * std::pow(hi / lo, rng.uniform());
  return Q * ev.asDiagonal() * Q.transpose();
}

// Brute-force check of the law itself (not through the error measure): r in K, u_hat in K*, r.u_hat = 0.
void expect_law_holds(const Mat3& W, const Vec3& b, double mu, const Vec3& r, double tol) {
  const Vec3 u = W * r + b;
  const double scale_r = (W.inverse() * b).norm() + 1e-300;
  const double scale_u = b.norm();
  const double rt = std::hypot(r(1), r(2));
  const double ut = std::hypot(u(1), u(2));
  EXPECT_LE(rt, mu * r(0) + tol * scale_r);                       // r in K
  EXPECT_GE(r(0), -tol * scale_r);
  const double uhat_n = u(0) + mu * ut;
  EXPECT_LE(mu * ut, uhat_n + tol * scale_u);                     // u_hat in K*
  EXPECT_LE(std::fabs(r(0) * uhat_n + r(1) * u(1) + r(2) * u(2)), tol * scale_r * scale_u);   // r . u_hat = 0
}

TEST(LocalCoulomb, TakeOffWhenNormalVelocityNonNegative) {
  const Mat3 W = Vec3(2.0, 1.0, 3.0).asDiagonal();
  Vec3 r(9, 9, 9);
  EXPECT_EQ(solve_local_coulomb(W, Vec3(0.5, -3.0, 7.0), 0.3, r), LocalStatus::kSeparated);
  EXPECT_EQ(r, Vec3::Zero());
  EXPECT_EQ(solve_local_coulomb(W, Vec3(0.0, 1.0, 1.0), 0.3, r), LocalStatus::kSeparated);
  EXPECT_EQ(r, Vec3::Zero());
}

TEST(LocalCoulomb, StickGivesMinusWInverseB) {
  Mat3 W;
  W << 2.0, 0.3, -0.2, 0.3, 1.5, 0.1, -0.2, 0.1, 1.0;
  const Vec3 b(-1.0, 0.01, -0.02);
  Vec3 r;
  ASSERT_EQ(solve_local_coulomb(W, b, 0.5, r), LocalStatus::kStick);
  const Vec3 expected = -W.inverse() * b;
  EXPECT_NEAR((r - expected).norm(), 0.0, 1e-15 * expected.norm());
  EXPECT_LT((W * r + b).norm(), 1e-15 * b.norm());
}

// Isotropic diagonal W = diag(wn, wt, wt): the classic closed form. Slide iff |b_T| wn > mu wt |b_N|... in
// reactions: r_N = -b_N / wn, and r_T = -b_T / wt if |b_T| / wt <= mu r_N, else r_T = -mu r_N b_T / |b_T|.
TEST(LocalCoulomb, IsotropicDiagonalMatchesProjectionFormula) {
  Rng rng(7);
  for (int k = 0; k < 2000; ++k) {
    const double wn = rng.uniform(0.1, 10.0);
    const double wt = rng.uniform(0.1, 10.0);
    const double mu = rng.uniform(0.0, 2.0);
    const Vec3 b(rng.uniform(-5.0, 0.0) - 1e-3, rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0));
    const Mat3 W = Vec3(wn, wt, wt).asDiagonal();
    const double rn = -b(0) / wn;
    Vec3 expected(rn, -b(1) / wt, -b(2) / wt);
    const double bt = std::hypot(b(1), b(2));
    const bool slide = bt / wt > mu * rn;
    if (slide) expected.tail<2>() = -mu * rn * b.tail<2>() / bt;
    Vec3 r;
    const LocalStatus s = solve_local_coulomb(W, b, mu, r);
    EXPECT_EQ(s, slide || mu == 0.0 ? LocalStatus::kSlide : LocalStatus::kStick) << k;
    EXPECT_LT((r - expected).norm(), 1e-13 * expected.norm()) << k;
  }
}

// Diagonal but anisotropic tangential stiffness: slide direction is not -b_T. Check u_T anti-parallel
// to r_T and |r_T| = mu r_N exactly.
TEST(LocalCoulomb, AnisotropicSlideIsOnTheConeAndAntiParallel) {
  const Mat3 W = Vec3(1.0, 0.2, 5.0).asDiagonal();
  const Vec3 b(-1.0, 3.0, 2.0);
  const double mu = 0.4;
  Vec3 r;
  int it = 0;
  ASSERT_EQ(solve_local_coulomb(W, b, mu, r, &it), LocalStatus::kSlide);
  EXPECT_GT(it, 0);
  EXPECT_LE(it, 60);
  const Vec3 u = W * r + b;
  EXPECT_NEAR(u(0), 0.0, 1e-15);
  EXPECT_NEAR(std::hypot(r(1), r(2)), mu * r(0), 1e-15);
  const double cross = r(1) * u(2) - r(2) * u(1);
  EXPECT_NEAR(cross, 0.0, 1e-14);
  EXPECT_LT(r(1) * u(1) + r(2) * u(2), 0.0);   // anti-parallel, not parallel
  EXPECT_LT(relative_error(W, b, mu, r), 1e-15);
}

TEST(LocalCoulomb, FrictionlessGivesNormalReactionOnly) {
  Mat3 W;
  W << 2.0, 0.5, 0.3, 0.5, 1.0, 0.2, 0.3, 0.2, 1.5;
  const Vec3 b(-2.0, 1.0, -1.0);
  Vec3 r;
  ASSERT_EQ(solve_local_coulomb(W, b, 0.0, r), LocalStatus::kSlide);
  EXPECT_DOUBLE_EQ(r(0), 1.0);
  EXPECT_EQ(r(1), 0.0);
  EXPECT_EQ(r(2), 0.0);
  EXPECT_EQ(relative_error(W, b, 0.0, r), 0.0);
}

// Thousands of random SPD blocks (condition up to 1e3, random orientation: strong N-T coupling), random
// b and mu in [0, 2]: the Siconos error measure of the exact solution must be at rounding level.
// Tolerance 1e-12: even an exact r leaves a residual u = W r + b of about eps |W| |r| <= eps cond(W) |b|
// (2e-13 here); for cond 1e4 the worst case measured was 1.2e-12, i.e. that bound, not a solver error.
TEST(LocalCoulomb, RandomBlocksSatisfyTheLawToRounding) {
  Rng rng(12345);
  int counts[5] = {0, 0, 0, 0, 0};
  double worst = 0.0;
  for (int k = 0; k < 20000; ++k) {
    const Mat3 W = random_spd(rng, 1e-1, 1e2);
    const double mu = k % 10 == 0 ? 0.0 : rng.uniform(0.0, 2.0);
    const Vec3 b = rng.unit_vector() * rng.uniform(1e-3, 1e3);
    Vec3 r;
    const LocalStatus s = solve_local_coulomb(W, b, mu, r);
    ++counts[static_cast<int>(s)];
    ASSERT_NE(s, LocalStatus::kNotConverged) << k;
    ASSERT_NE(s, LocalStatus::kInvalidInput) << k;
    const double e = relative_error(W, b, mu, r);
    worst = std::max(worst, e);
    ASSERT_LT(e, 1e-12) << "block " << k << " status " << to_string(s);
    expect_law_holds(W, b, mu, r, 1e-10);
  }
  // All three regimes must actually occur in the sample, or the test proves little.
  EXPECT_GT(counts[static_cast<int>(LocalStatus::kSeparated)], 1000);
  EXPECT_GT(counts[static_cast<int>(LocalStatus::kStick)], 1000);
  EXPECT_GT(counts[static_cast<int>(LocalStatus::kSlide)], 1000);
  RecordProperty("worst_relative_error", std::to_string(worst));
  std::printf("worst relative error %.3e\n", worst);
}

// Extreme sliding speeds: |b_T| / |b_N| from 1e-8 to 1e8 (the root in sigma spans 16 decades).
TEST(LocalCoulomb, SlowAndFastSlidingToRounding) {
  Rng rng(99);
  Mat3 W;
  W << 1.0, 0.4, -0.3, 0.4, 0.8, 0.25, -0.3, 0.25, 1.2;
  for (int k = 0; k < 2000; ++k) {
    const double ratio = std::pow(10.0, rng.uniform(-8.0, 8.0));
    const Vec3 dir = rng.unit_vector();
    const Vec3 b(-1.0, ratio * dir(0), ratio * dir(1));
    const double mu = rng.uniform(0.01, 1.5);
    Vec3 r;
    const LocalStatus s = solve_local_coulomb(W, b, mu, r);
    ASSERT_TRUE(s == LocalStatus::kSlide || s == LocalStatus::kStick) << k << " " << to_string(s);
    ASSERT_LT(relative_error(W, b, mu, r), 1e-13) << k;
  }
}

// Nearly singular blocks (condition 1e10): the answer can only be as good as cond(W) * eps, so the bound is
// scaled by the condition number; it must still be a valid solution, not kNotConverged.
TEST(LocalCoulomb, NearlySingularBlocks) {
  Rng rng(2024);
  for (int k = 0; k < 2000; ++k) {
    const Mat3 Q = rng.rotation().toRotationMatrix();
    const Mat3 W = Q * Vec3(1.0, 0.5, 1e-10).asDiagonal() * Q.transpose();
    const Vec3 b = rng.unit_vector();
    const double mu = rng.uniform(0.0, 1.0);
    Vec3 r;
    const LocalStatus s = solve_local_coulomb(W, b, mu, r);
    ASSERT_NE(s, LocalStatus::kNotConverged) << k;
    ASSERT_NE(s, LocalStatus::kInvalidInput) << k;
    ASSERT_LT(relative_error(W, b, mu, r), 1e10 * 1e-14) << k;
  }
}

// Slightly asymmetric blocks, as in FCLIB's Capsules (diagonal blocks asymmetric by ~1%): the solver is
// exact for any W with a positive definite symmetric part.
TEST(LocalCoulomb, AsymmetricBlocksToRounding) {
  Rng rng(404);
  for (int k = 0; k < 5000; ++k) {
    Mat3 W = random_spd(rng, 0.1, 10.0);
    Mat3 skew = Mat3::Zero();
    skew(0, 1) = rng.uniform(-0.01, 0.01) * W.cwiseAbs().maxCoeff();
    skew(0, 2) = rng.uniform(-0.01, 0.01) * W.cwiseAbs().maxCoeff();
    skew(1, 2) = rng.uniform(-0.01, 0.01) * W.cwiseAbs().maxCoeff();
    W += skew - skew.transpose();
    const Vec3 b = rng.unit_vector();
    const double mu = rng.uniform(0.0, 1.5);
    Vec3 r;
    const LocalStatus s = solve_local_coulomb(W, b, mu, r);
    ASSERT_NE(s, LocalStatus::kNotConverged) << k;
    ASSERT_NE(s, LocalStatus::kInvalidInput) << k;
    ASSERT_LT(relative_error(W, b, mu, r), 1e-12) << k << " " << to_string(s);
  }
}

TEST(LocalCoulomb, StrongCouplingLargeFriction) {
  // W_NT large against W_NN: W_NN + mu W_NT d changes sign over the tangential circle.
  Mat3 W;
  W << 1.0, 0.9, 0.0, 0.9, 1.0, 0.0, 0.0, 0.0, 1.0;
  Rng rng(5);
  for (int k = 0; k < 2000; ++k) {
    const Vec3 b(-rng.uniform(0.01, 1.0), rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0));
    const double mu = rng.uniform(0.5, 5.0);
    Vec3 r;
    const LocalStatus s = solve_local_coulomb(W, b, mu, r);
    ASSERT_NE(s, LocalStatus::kNotConverged);
    ASSERT_LT(relative_error(W, b, mu, r), 1e-13) << k;
  }
}

// The sigma hint changes the work, not the answer: absurd hints (1e-300, 1e300) and a good one give the
// same solution to rounding, and a good hint needs fewer evaluations.
TEST(LocalCoulomb, SigmaHintChangesWorkNotAnswer) {
  Rng rng(808);
  long cold_evals = 0, warm_evals = 0;
  for (int k = 0; k < 2000; ++k) {
    const Mat3 W = random_spd(rng, 0.1, 10.0);
    const Vec3 b(-1.0, rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0));
    const double mu = rng.uniform(0.05, 1.0);
    Vec3 r_cold;
    int it_cold = 0;
    double sigma = 0.0;
    const LocalStatus s = solve_local_coulomb(W, b, mu, r_cold, &it_cold);
    if (s != LocalStatus::kSlide) continue;
    LocalCoulombBlock blk;
    prepare_local_coulomb(W, mu, blk);
    Vec3 r;
    ASSERT_EQ(solve_local_coulomb(blk, b, r, nullptr, &sigma), LocalStatus::kSlide);
    ASSERT_GT(sigma, 0.0);
    for (double hint : {1e-300, 1e300, sigma * (1.0 + 1e-3)}) {
      double h = hint;
      int it = 0;
      Vec3 r_hint;
      ASSERT_EQ(solve_local_coulomb(blk, b, r_hint, &it, &h), LocalStatus::kSlide) << hint;
      EXPECT_LT((r_hint - r_cold).norm(), 1e-12 * r_cold.norm()) << k << " hint " << hint;
      if (hint == sigma * (1.0 + 1e-3)) {
        warm_evals += it;
        cold_evals += it_cold;
      }
    }
  }
  EXPECT_LT(warm_evals, cold_evals);
}

// The Brent fallback alone gives the same solutions as the Newton path, on random coupled blocks and
// over 16 decades of sliding speed.
TEST(LocalCoulomb, BrentFallbackAgreesWithNewton) {
  Rng rng(909);
  int slides = 0;
  for (int k = 0; k < 5000; ++k) {
    const Mat3 W = random_spd(rng, 0.1, 100.0);
    const double ratio = std::pow(10.0, rng.uniform(-8.0, 8.0));
    const Vec3 d = rng.unit_vector();
    const Vec3 b(-1.0, ratio * d(0), ratio * d(1));
    const double mu = rng.uniform(0.01, 1.5);
    LocalCoulombBlock blk;
    ASSERT_NE(prepare_local_coulomb(W, mu, blk), LocalStatus::kInvalidInput);
    Vec3 rn, rb;
    int it_b = 0;
    const LocalStatus sn = solve_local_coulomb(blk, b, rn);
    const LocalStatus sb = solve_local_coulomb_brent(blk, b, rb, &it_b);
    ASSERT_EQ(sn, sb) << k;
    if (sb == LocalStatus::kSlide) {
      ++slides;
      EXPECT_LE(it_b, 100);
      ASSERT_LT(relative_error(W, b, mu, rb), 1e-12) << k;
      EXPECT_LT((rn - rb).norm(), 1e-10 * rb.norm()) << k;
    }
  }
  EXPECT_GT(slides, 1000);
}

TEST(LocalCoulomb, InvalidInputIsNamed) {
  Vec3 r;
  const Mat3 I = Mat3::Identity();
  EXPECT_EQ(solve_local_coulomb(I, Vec3(-1, 0, 0), -0.1, r), LocalStatus::kInvalidInput);
  EXPECT_EQ(solve_local_coulomb(I, Vec3(-1, 0, 0), std::numeric_limits<double>::quiet_NaN(), r),
            LocalStatus::kInvalidInput);
  EXPECT_EQ(solve_local_coulomb(I, Vec3(std::numeric_limits<double>::infinity(), 0, 0), 0.3, r),
            LocalStatus::kInvalidInput);
  Mat3 asym = I;
  asym(0, 1) = 0.5;
  EXPECT_EQ(solve_local_coulomb(asym, Vec3(-1, 0, 0), 0.3, r), LocalStatus::kInvalidInput);
  EXPECT_EQ(solve_local_coulomb(Vec3(1.0, -1.0, 1.0).asDiagonal(), Vec3(-1, 0, 0), 0.3, r),
            LocalStatus::kInvalidInput);
  EXPECT_EQ(solve_local_coulomb(Mat3::Zero(), Vec3(-1, 0, 0), 0.3, r), LocalStatus::kInvalidInput);
  Mat3 nan_w = I;
  nan_w(2, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(solve_local_coulomb(nan_w, Vec3(-1, 0, 0), 0.3, r), LocalStatus::kInvalidInput);
  EXPECT_STREQ(to_string(LocalStatus::kSlide), "slide");
}

// prepare_local_coulomb accepts a block by a cheap LDL^T test and falls back to the eigen solver only when
// that is inconclusive: the decision must be the eigenvalue rule's (lambda_min > kLocalBlockMinEigenRatio
// lambda_max of the symmetric part) on every block, well conditioned, near the threshold and indefinite,
// asymmetric and with scales far from 1.
TEST(LocalCoulomb, PrepareAcceptsExactlyByTheEigenvalueRule) {
  Rng rng(4242);
  int accepted = 0, rejected = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const double scale = std::pow(10.0, rng.uniform(-200.0, 200.0) * (trial % 4 == 0 ? 1.0 : 0.05));
    const Mat3 Q = rng.rotation().toRotationMatrix();
    // Condition numbers from 1 to 1e18 (log-uniform), a few with a negative or zero eigenvalue.
    Vec3 ev(1.0, std::pow(10.0, -rng.uniform(0.0, 18.0)), std::pow(10.0, -rng.uniform(0.0, 3.0)));
    if (trial % 10 == 1) ev(1) = -ev(1);
    if (trial % 50 == 3) ev(1) = 0.0;
    Mat3 W = scale * (Q * ev.asDiagonal() * Q.transpose());
    if (trial % 3 == 2) {   // asymmetric by up to 1% of the largest entry
      Mat3 noise;
      for (int i = 0; i < 9; ++i) noise(i) = rng.uniform(-0.01, 0.01);
      W += W.cwiseAbs().maxCoeff() * noise;
    }
    const Mat3 sym = 0.5 * (W + W.transpose());
    const Eigen::SelfAdjointEigenSolver<Mat3> eig(sym, Eigen::EigenvaluesOnly);
    const bool by_rule = eig.eigenvalues()(0) > 1e-14 * eig.eigenvalues()(2) && W.inverse().allFinite();
    LocalCoulombBlock blk;
    const bool ok = prepare_local_coulomb(W, 0.3, blk) != LocalStatus::kInvalidInput;
    ASSERT_EQ(ok, by_rule) << "trial " << trial << " scale " << scale << " ev " << eig.eigenvalues().transpose();
    ASSERT_EQ(ok, blk.valid);
    (ok ? accepted : rejected)++;
  }
  EXPECT_GT(accepted, 5000);
  EXPECT_GT(rejected, 2000);
}

TEST(LocalCoulomb, DeterministicBits) {
  Rng a(77), b(77);
  for (int k = 0; k < 200; ++k) {
    const Mat3 Wa = random_spd(a, 0.1, 10.0), Wb = random_spd(b, 0.1, 10.0);
    const Vec3 ba = a.unit_vector(), bb = b.unit_vector();
    Vec3 ra, rb;
    solve_local_coulomb(Wa, ba, 0.7, ra);
    solve_local_coulomb(Wb, bb, 0.7, rb);
    ASSERT_EQ(ra, rb);
  }
}

TEST(LocalCoulomb, ProjectionOnConeRegimes) {
  EXPECT_EQ(project_on_coulomb_cone(Vec3(1.0, 0.1, 0.1), 0.5), Vec3(1.0, 0.1, 0.1));   // inside
  EXPECT_EQ(project_on_coulomb_cone(Vec3(-1.0, 0.1, 0.0), 0.5), Vec3::Zero());          // polar cone
  const Vec3 p = project_on_coulomb_cone(Vec3(0.0, 1.0, 0.0), 1.0);                     // boundary
  EXPECT_NEAR(p(0), 0.5, 1e-16);
  EXPECT_NEAR(p(1), 0.5, 1e-16);
}

}  // namespace
}  // namespace crush
