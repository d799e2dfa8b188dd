#include "solver/dynamics/alart_curnier.h"

#include <cmath>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "solver/common/rng.h"
#include "solver/dynamics/local_coulomb.h"

namespace crush {
namespace {

// A random 3x3 Delassus block (symmetric positive definite, anisotropic).
Mat3 random_block(Rng& rng) {
  Mat3 A;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) A(i, j) = rng.uniform(-1.0, 1.0);
  return A * A.transpose() + 0.3 * Mat3::Identity();
}

TEST(AlartCurnier, ZeroExactlyAtTheLocalSolution) {
  // The exact single-contact solution (local_coulomb.h) of u = W r + b makes Phi vanish for any rho, in
  // all three regimes; tolerance: rounding of the local solve (1e-12 of |r| + |u|).
  Rng rng(5);
  int seen[3] = {0, 0, 0};
  for (int trial = 0; trial < 300; ++trial) {
    const Mat3 W = random_block(rng);
    const Vec3 b(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0));
    const double mu = rng.uniform(0.1, 1.0);
    Vec3 r;
    const LocalStatus s = solve_local_coulomb(W, b, mu, r);
    ASSERT_NE(s, LocalStatus::kNotConverged);
    const Vec3 u = W * r + b;
    for (double rho : {0.1, 1.0, 7.0}) {
      const AlartCurnierValue v = alart_curnier(r, u, mu, rho, rho);
      EXPECT_LE(v.phi.norm(), 1e-12 * (1.0 + r.norm() + rho * u.norm())) << trial << " " << to_string(s);
      EXPECT_EQ(v.phi, alart_curnier_phi(r, u, mu, rho, rho));
    }
    const AlartCurnierValue v = alart_curnier(r, u, mu, 1.0, 1.0);
    ++seen[static_cast<int>(v.regime)];
  }
  // The random set covers every regime.
  EXPECT_GT(seen[0], 10);
  EXPECT_GT(seen[1], 10);
  EXPECT_GT(seen[2], 10);
}

TEST(AlartCurnier, NonZeroAwayFromSolutions) {
  // r outside the cone, or r_N > 0 with u_N != 0, is not a solution.
  EXPECT_GT(alart_curnier_phi(Vec3(1.0, 2.0, 0.0), Vec3::Zero(), 0.5, 1.0, 1.0).norm(), 0.5);
  EXPECT_GT(alart_curnier_phi(Vec3(1.0, 0.0, 0.0), Vec3(0.3, 0.0, 0.0), 0.5, 1.0, 1.0).norm(), 0.2);
  // Separated with r = 0 and u_N > 0: a solution.
  EXPECT_EQ(alart_curnier_phi(Vec3::Zero(), Vec3(0.3, 0.1, -0.2), 0.5, 1.0, 1.0), Vec3::Zero());
}

TEST(AlartCurnier, JacobianMatchesFiniteDifferencesAwayFromKinks) {
  // Central differences with step 1e-7: agreement to 1e-6 (truncation ~h^2, rounding ~eps/h).
  Rng rng(9);
  int checked = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const Vec3 r(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0));
    const Vec3 u(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0));
    const double mu = rng.uniform(0.1, 1.0), rn = rng.uniform(0.3, 3.0), rt = rng.uniform(0.3, 3.0);
    // Skip points within 1e-3 of a kink (p_N = 0, |z| = s), where the regime could change.
    const double pn = r(0) - rn * u(0);
    const double nz = std::hypot(r(1) - rt * u(1), r(2) - rt * u(2));
    if (std::abs(pn) < 1e-3 || std::abs(nz - mu * std::max(pn, 0.0)) < 1e-3) continue;
    const AlartCurnierValue v = alart_curnier(r, u, mu, rn, rt);
    constexpr double h = 1e-7;
    for (int k = 0; k < 3; ++k) {
      const Vec3 e = Vec3::Unit(k) * h;
      const Vec3 dA = (alart_curnier_phi(r + e, u, mu, rn, rt) - alart_curnier_phi(r - e, u, mu, rn, rt)) / (2 * h);
      const Vec3 dB = (alart_curnier_phi(r, u + e, mu, rn, rt) - alart_curnier_phi(r, u - e, mu, rn, rt)) / (2 * h);
      EXPECT_LE((dA - v.A.col(k)).norm(), 1e-6) << trial;
      EXPECT_LE((dB - v.B.col(k)).norm(), 1e-6) << trial;
    }
    ++checked;
  }
  EXPECT_GT(checked, 300);
}

TEST(ConeProjection, JacobianIsSymmetricContractiveAndMatchesDifferences) {
  Rng rng(13);
  int boundary = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const Vec3 x(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0));
    const double mu = rng.uniform(0.1, 1.5);
    Mat3 D;
    const Vec3 p = project_on_coulomb_cone(x, mu, D);
    EXPECT_EQ(p, project_on_coulomb_cone(x, mu));
    EXPECT_LE((D - D.transpose()).cwiseAbs().maxCoeff(), 1e-15);
    const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Mat3>(D).eigenvalues();
    EXPECT_GE(ev.minCoeff(), -1e-14);
    EXPECT_LE(ev.maxCoeff(), 1.0 + 1e-14);
    const double nt = std::hypot(x(1), x(2));
    if (std::abs(nt - mu * x(0)) < 1e-3 || std::abs(mu * nt + x(0)) < 1e-3) continue;   // near a kink
    constexpr double h = 1e-7;
    for (int k = 0; k < 3; ++k) {
      const Vec3 e = Vec3::Unit(k) * h;
      const Vec3 d = (project_on_coulomb_cone(x + e, mu) - project_on_coulomb_cone(x - e, mu)) / (2 * h);
      EXPECT_LE((d - D.col(k)).norm(), 1e-6) << trial;
    }
    if (nt > mu * x(0) && mu * nt > -x(0)) ++boundary;
  }
  EXPECT_GT(boundary, 100);
}

}  // namespace
}  // namespace crush
