#include "solver/dynamics/friction_contact.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "solver/common/rng.h"

namespace crush {
namespace {

// A small multibody problem: `bodies` rigid bodies (6 dof, random SPD mass), contacts between random
// pairs or with the fixed ground, each contact a random orthonormal frame at a random lever arm.
// W = H^T M^-1 H (block-sparse: contacts sharing a body couple; singular when contacts exceed dofs).
FrictionContactProblem random_multibody(Rng& rng, int bodies, int contacts, double mu) {
  const int nv = 6 * bodies;
  Eigen::MatrixXd Minv = Eigen::MatrixXd::Zero(nv, nv);
  for (int b = 0; b < bodies; ++b) {
    const double mass = rng.uniform(0.5, 2.0);
    const Mat3 R = rng.rotation().toRotationMatrix();
    const Vec3 inertia(rng.uniform(0.1, 1.0), rng.uniform(0.1, 1.0), rng.uniform(0.1, 1.0));
    Minv.block<3, 3>(6 * b, 6 * b) = Mat3::Identity() / mass;
    Minv.block<3, 3>(6 * b + 3, 6 * b + 3) = R * inertia.cwiseInverse().asDiagonal() * R.transpose();
  }
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(nv, 3 * contacts);
  for (int c = 0; c < contacts; ++c) {
    const int a = static_cast<int>(rng.below(static_cast<std::uint64_t>(bodies)));
    const int other = static_cast<int>(rng.below(static_cast<std::uint64_t>(bodies + 1))) - 1;   // -1: ground
    const Mat3 frame = rng.rotation().toRotationMatrix();   // columns: n, t1, t2
    auto add = [&](int body, double sign) {
      const Vec3 arm = rng.unit_vector() * rng.uniform(0.2, 1.0);
      for (int k = 0; k < 3; ++k) {
        const Vec3 d = sign * frame.col(k);
        H.block<3, 1>(6 * body, 3 * c + k) = d;
        H.block<3, 1>(6 * body + 3, 3 * c + k) = arm.cross(d);
      }
    };
    add(a, 1.0);
    if (other >= 0 && other != a) add(other, -1.0);
  }
  FrictionContactProblem p;
  p.contacts = contacts;
  Eigen::MatrixXd W = H.transpose() * Minv * H;
  W = 0.5 * (W + W.transpose()).eval();
  p.W_blocks = to_block_sparse(W);
  // q = H^T v_free: the free velocities of the bodies seen at the contacts (a q outside the range of H^T
  // can make the problem infeasible). Downward drift (-z) plus a random part.
  Eigen::VectorXd v_free(nv);
  for (int i = 0; i < nv; ++i) v_free(i) = rng.uniform(-1.0, 1.0);
  for (int b = 0; b < bodies; ++b) v_free(6 * b + 2) -= 1.0;
  p.q = H.transpose() * v_free;
  p.mu.assign(static_cast<std::size_t>(contacts), mu);
  return p;
}

TEST(FrictionContact, ErrorMeasureIsZeroOnlyAtSolutions) {
  // One contact, W = I, q = (-1, 0, 0): the solution is r = (1, 0, 0).
  FrictionContactProblem p;
  p.contacts = 1;
  p.W_dense = Eigen::MatrixXd::Identity(3, 3);
  p.q = Eigen::Vector3d(-1.0, 0.0, 0.0);
  p.mu = {0.5};
  ASSERT_EQ(validate(p), ProblemStatus::kOk);
  EXPECT_EQ(fc3d_error(p, Eigen::Vector3d(1.0, 0.0, 0.0)), 0.0);
  // r = 0: u = q, u_hat = (-1, 0, 0), r - P_K(r - u_hat) = -P_K((1, 0, 0)) = (-1, 0, 0): error 1 / |q| = 1.
  EXPECT_DOUBLE_EQ(fc3d_error(p, Eigen::Vector3d::Zero()), 1.0);
  // Normalisation by max(|q|, |r|, |u|): scaling q and r together leaves the error unchanged.
  p.q *= 10.0;
  EXPECT_DOUBLE_EQ(fc3d_error(p, Eigen::Vector3d::Zero()), 1.0);
  // |r| dominates: r = (5, 0, 0), q = (-1, 0, 0), u = (4, 0, 0): x = r - u_hat = (1, 0, 0) is inside K,
  // r - P_K(x) = (4, 0, 0), divided by |r| = 5.
  p.q = Eigen::Vector3d(-1.0, 0.0, 0.0);
  EXPECT_DOUBLE_EQ(fc3d_error(p, Eigen::Vector3d(5.0, 0.0, 0.0)), 0.8);
  // Everything zero: no division (absolute error 0).
  p.q.setZero();
  EXPECT_EQ(fc3d_error(p, Eigen::Vector3d::Zero()), 0.0);
}

TEST(FrictionContact, DenseAndBlockSparseAgree) {
  Rng rng(3);
  FrictionContactProblem p = random_multibody(rng, 4, 12, 0.5);
  const Eigen::MatrixXd W = to_dense(p.W_blocks);
  EXPECT_EQ(to_dense(to_block_sparse(W)), W);
  FrictionContactProblem pd = p;
  pd.W_blocks = BlockSparseMatrix3{};
  pd.W_dense = W;
  const Eigen::VectorXd r = Eigen::VectorXd::Constant(36, 0.1);
  Eigen::VectorXd u1, u2;
  compute_velocity(p, r, u1);
  compute_velocity(pd, r, u2);
  EXPECT_LT((u1 - u2).norm(), 1e-14 * u1.norm());
  EXPECT_NEAR(fc3d_error(p, r), fc3d_error(pd, r), 1e-15);
}

TEST(FrictionContact, GaussSeidelReachesToleranceOnMultibodyProblems) {
  Rng rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    FrictionContactProblem p = random_multibody(rng, 6, 20, rng.uniform(0.1, 1.0));
    GaussSeidelOptions opt;
    opt.tolerance = 1e-10;
    opt.max_sweeps = 20000;
    Eigen::VectorXd r, u;
    const GaussSeidelResult res = solve_gauss_seidel(p, opt, r, u);
    ASSERT_EQ(res.status, GaussSeidelStatus::kConverged) << trial << " error " << res.error;
    EXPECT_LE(res.error, 1e-10);
    // The reported error is the exact one of the returned r.
    EXPECT_DOUBLE_EQ(fc3d_error(p, r), res.error);
    Eigen::VectorXd u_check;
    compute_velocity(p, r, u_check);
    EXPECT_EQ(u, u_check);
    // Every contact satisfies the law: r in K.
    for (int c = 0; c < p.contacts; ++c) {
      EXPECT_LE(std::hypot(r(3 * c + 1), r(3 * c + 2)), p.mu[0] * r(3 * c) * (1 + 1e-12) + 1e-300);
    }
  }
}

// After the first sweep from r = 0 the local form takes the u kept by the updates as exact (no product to
// confirm): it must be W r + q bit for bit, and the error the exact fc3d_error of the returned r, on sparse
// multibody W, dense W (every block coupled), asymmetric W, sweeps that stop at one sweep converged or at
// the cap, every order, with and without relaxation.
TEST(FrictionContact, FirstSweepFromZeroKeepsTheExactVelocity) {
  Rng rng(12);
  int converged = 0, capped = 0;
  for (int trial = 0; trial < 60; ++trial) {
    FrictionContactProblem p = random_multibody(rng, 1 + trial % 5, 1 + trial % 9, rng.uniform(0.0, 1.0));
    if (trial % 3 == 1) {   // dense: every pair of contacts coupled, and slightly asymmetric
      Eigen::MatrixXd W = to_dense(p.W_blocks);
      const Eigen::MatrixXd A = Eigen::MatrixXd::Random(W.rows(), W.cols());
      W = (W + A * A.transpose() + 1e-3 * A).eval();
      p.W_blocks = to_block_sparse(W);
    }
    GaussSeidelOptions opt;
    opt.max_sweeps = 1;
    // Stop at the cap, or converged at the first sweep (just below the error of r = 0).
    opt.tolerance = trial % 2 == 0 ? 0.0 : 0.999 * fc3d_error(p, Eigen::VectorXd::Zero(3 * p.contacts));
    opt.order = trial % 4 < 2 ? SweepOrder::kForward : SweepOrder::kSymmetric;
    opt.relaxation = trial % 5 == 0 ? 1.3 : 1.0;
    Eigen::VectorXd r, u;
    const GaussSeidelResult res = solve_gauss_seidel(p, opt, r, u);
    ASSERT_TRUE(res.status == GaussSeidelStatus::kConverged || res.status == GaussSeidelStatus::kMaxSweeps) << trial;
    if (res.sweeps == 0) continue;   // r = 0 already met the tolerance
    (res.status == GaussSeidelStatus::kConverged ? converged : capped)++;
    Eigen::VectorXd u_check;
    compute_velocity(p, r, u_check);
    EXPECT_EQ(u, u_check) << trial;
    EXPECT_EQ(res.error, fc3d_error(p, r)) << trial;
    EXPECT_EQ(res.full_error_checks, 1) << trial;   // the start's, no confirmation product
  }
  EXPECT_GT(converged, 10);
  EXPECT_GT(capped, 10);
}

// With a block row out of column order the first sweep's u is not in the product's order: the solve
// confirms on the product, and the answer is the same as with the rows sorted.
TEST(FrictionContact, UnsortedRowsAreConfirmedByTheProduct) {
  Rng rng(13);
  FrictionContactProblem p = random_multibody(rng, 2, 4, 0.5);
  Eigen::MatrixXd W = to_dense(p.W_blocks);
  const Eigen::MatrixXd A = Eigen::MatrixXd::Random(W.rows(), W.cols());
  p.W_blocks = to_block_sparse((W + A * A.transpose()).eval());
  FrictionContactProblem unsorted = p;
  BlockSparseMatrix3& B = unsorted.W_blocks;
  const std::size_t a = static_cast<std::size_t>(B.row_start[1]), b = a + 1;
  ASSERT_LT(b, static_cast<std::size_t>(B.row_start[2]));
  std::swap(B.col[a], B.col[b]);
  std::swap(B.blocks[a], B.blocks[b]);
  ASSERT_EQ(to_dense(B), to_dense(p.W_blocks));
  GaussSeidelOptions opt;
  opt.max_sweeps = 1;
  opt.tolerance = 0.0;
  Eigen::VectorXd r1, u1, r2, u2;
  const GaussSeidelResult x = solve_gauss_seidel(p, opt, r1, u1);
  const GaussSeidelResult y = solve_gauss_seidel(unsorted, opt, r2, u2);
  EXPECT_EQ(x.full_error_checks, 1);
  EXPECT_EQ(y.full_error_checks, 2);
  Eigen::VectorXd u_check;
  compute_velocity(unsorted, r2, u_check);
  EXPECT_EQ(u2, u_check);
  EXPECT_EQ(y.error, fc3d_error(unsorted, r2));
  EXPECT_NEAR(x.error, y.error, 1e-14);
}

TEST(FrictionContact, WarmStartFromSolutionConvergesImmediately) {
  Rng rng(21);
  FrictionContactProblem p = random_multibody(rng, 5, 15, 0.4);
  GaussSeidelOptions opt;
  opt.tolerance = 1e-10;
  Eigen::VectorXd r, u;
  const GaussSeidelResult first = solve_gauss_seidel(p, opt, r, u);
  ASSERT_EQ(first.status, GaussSeidelStatus::kConverged);
  ASSERT_GT(first.sweeps, 1);
  opt.warm_start = true;
  const GaussSeidelResult second = solve_gauss_seidel(p, opt, r, u);
  EXPECT_EQ(second.status, GaussSeidelStatus::kConverged);
  EXPECT_EQ(second.sweeps, 0);
}

TEST(FrictionContact, MaxSweepsIsNamedAndErrorIsHonest) {
  Rng rng(31);
  FrictionContactProblem p = random_multibody(rng, 6, 30, 0.8);
  GaussSeidelOptions opt;
  opt.tolerance = 1e-14;
  opt.max_sweeps = 3;
  Eigen::VectorXd r, u;
  const GaussSeidelResult res = solve_gauss_seidel(p, opt, r, u);
  EXPECT_EQ(res.status, GaussSeidelStatus::kMaxSweeps);
  EXPECT_EQ(res.sweeps, 3);
  EXPECT_GT(res.error, 1e-14);
  EXPECT_DOUBLE_EQ(fc3d_error(p, r), res.error);
}

TEST(FrictionContact, OverRelaxationAlsoConverges) {
  Rng rng(41);
  FrictionContactProblem p = random_multibody(rng, 6, 20, 0.5);
  GaussSeidelOptions opt;
  opt.tolerance = 1e-10;
  opt.relaxation = 1.3;
  Eigen::VectorXd r, u;
  const GaussSeidelResult res = solve_gauss_seidel(p, opt, r, u);
  EXPECT_EQ(res.status, GaussSeidelStatus::kConverged);
  EXPECT_LE(fc3d_error(p, r), 1e-10);
}

TEST(FrictionContact, FrictionlessAndSeparatingProblems) {
  Rng rng(51);
  FrictionContactProblem p = random_multibody(rng, 4, 10, 0.0);
  GaussSeidelOptions opt;
  opt.tolerance = 1e-10;
  Eigen::VectorXd r, u;
  EXPECT_EQ(solve_gauss_seidel(p, opt, r, u).status, GaussSeidelStatus::kConverged);
  for (int c = 0; c < p.contacts; ++c) {
    EXPECT_EQ(r(3 * c + 1), 0.0);
    EXPECT_EQ(r(3 * c + 2), 0.0);
  }
  // All contacts separating: r = 0 after one sweep.
  for (int c = 0; c < p.contacts; ++c) p.q(3 * c) = 1.0;
  const GaussSeidelResult res = solve_gauss_seidel(p, opt, r, u);
  EXPECT_EQ(res.status, GaussSeidelStatus::kConverged);
  EXPECT_EQ(r, Eigen::VectorXd::Zero(30));
}

TEST(FrictionContact, InvalidInputIsNamed) {
  Rng rng(61);
  GaussSeidelOptions opt;
  Eigen::VectorXd r, u;
  FrictionContactProblem p = random_multibody(rng, 3, 5, 0.3);
  FrictionContactProblem bad = p;
  bad.q.resize(4);
  EXPECT_EQ(validate(bad), ProblemStatus::kBadSize);
  EXPECT_EQ(solve_gauss_seidel(bad, opt, r, u).status, GaussSeidelStatus::kInvalidInput);
  bad = p;
  bad.mu[2] = -1.0;
  EXPECT_EQ(validate(bad), ProblemStatus::kNonFinite);
  bad = p;
  bad.q(0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(validate(bad), ProblemStatus::kNonFinite);
  bad = p;
  bad.W_blocks = BlockSparseMatrix3{};
  EXPECT_EQ(validate(bad), ProblemStatus::kMissingMatrix);
  bad = p;
  bad.W_blocks.col[0] = 99;
  EXPECT_EQ(validate(bad), ProblemStatus::kBadSize);
  // A diagonal block that is not positive definite.
  bad = p;
  for (int k = bad.W_blocks.row_start[1]; k < bad.W_blocks.row_start[2]; ++k) {
    if (bad.W_blocks.col[static_cast<std::size_t>(k)] == 1) bad.W_blocks.blocks[static_cast<std::size_t>(k)] = -Mat3::Identity();
  }
  const GaussSeidelResult res = solve_gauss_seidel(bad, opt, r, u);
  EXPECT_EQ(res.status, GaussSeidelStatus::kInvalidInput);
  EXPECT_EQ(res.bad_block, 1);
  EXPECT_STREQ(to_string(GaussSeidelStatus::kMaxSweeps), "max_sweeps");
}

// validate() checks the blocks in bulk and falls back to the per-block loop on a failure: the first
// offending block still decides between a bad column (kBadSize) and a non-finite entry (kNonFinite).
TEST(FrictionContact, ValidateNamesTheFirstOffendingBlock) {
  Rng rng(62);
  const FrictionContactProblem p = random_multibody(rng, 3, 6, 0.3);
  ASSERT_EQ(validate(p), ProblemStatus::kOk);
  const int n = p.W_blocks.nonzero_blocks();
  ASSERT_GE(n, 4);
  const double inf = std::numeric_limits<double>::infinity();
  for (int k = 0; k < n; ++k) {
    for (int entry : {0, 4, 8}) {
      FrictionContactProblem bad = p;
      bad.W_blocks.blocks[static_cast<std::size_t>(k)](entry) = entry == 4 ? -inf : std::nan("");
      EXPECT_EQ(validate(bad), ProblemStatus::kNonFinite) << k;
      // A bad column after the non-finite block: still kNonFinite; before it: kBadSize.
      if (k + 1 < n) {
        bad.W_blocks.col[static_cast<std::size_t>(n - 1)] = -1;
        EXPECT_EQ(validate(bad), ProblemStatus::kNonFinite) << k;
      }
      if (k > 0) {
        bad.W_blocks.col[static_cast<std::size_t>(n - 1)] = p.W_blocks.col[static_cast<std::size_t>(n - 1)];
        bad.W_blocks.col[0] = p.contacts;
        EXPECT_EQ(validate(bad), ProblemStatus::kBadSize) << k;
      }
    }
  }
  FrictionContactProblem bad = p;
  bad.q(bad.q.size() - 1) = inf;
  EXPECT_EQ(validate(bad), ProblemStatus::kNonFinite);
  // The largest finite double is finite.
  bad = p;
  bad.W_blocks.blocks[1](3) = std::numeric_limits<double>::max();
  bad.q(1) = -std::numeric_limits<double>::max();
  EXPECT_EQ(validate(bad), ProblemStatus::kOk);
}

// A block row without its diagonal block, or with it twice: kInvalidInput naming the contact.
TEST(FrictionContact, MissingOrDuplicatedDiagonalBlockIsNamed) {
  FrictionContactProblem p;
  p.contacts = 3;
  Eigen::MatrixXd W = Eigen::MatrixXd::Identity(9, 9);
  W.block<3, 3>(0, 3) = W.block<3, 3>(3, 0) = 0.1 * Mat3::Identity();
  p.W_blocks = to_block_sparse(W);
  p.q = -Eigen::VectorXd::Ones(9);
  p.mu = {0.3, 0.3, 0.3};
  GaussSeidelOptions opt;
  Eigen::VectorXd r, u;
  ASSERT_EQ(solve_gauss_seidel(p, opt, r, u).status, GaussSeidelStatus::kConverged);
  // Drop the diagonal block of row 2 (its only block): row 2 becomes empty.
  FrictionContactProblem missing = p;
  BlockSparseMatrix3& B = missing.W_blocks;
  ASSERT_EQ(B.col.back(), 2);
  B.col.pop_back();
  B.blocks.pop_back();
  B.row_start.back() -= 1;
  ASSERT_EQ(validate(missing), ProblemStatus::kOk);
  GaussSeidelResult res = solve_gauss_seidel(missing, opt, r, u);
  EXPECT_EQ(res.status, GaussSeidelStatus::kInvalidInput);
  EXPECT_EQ(res.bad_block, 2);
  // Row 1 holds its diagonal block twice.
  FrictionContactProblem twice = p;
  BlockSparseMatrix3& T = twice.W_blocks;
  const int k = T.row_start[1];
  ASSERT_EQ(T.col[static_cast<std::size_t>(k)], 0);
  T.col[static_cast<std::size_t>(k)] = 1;
  ASSERT_EQ(validate(twice), ProblemStatus::kOk);
  res = solve_gauss_seidel(twice, opt, r, u);
  EXPECT_EQ(res.status, GaussSeidelStatus::kInvalidInput);
  EXPECT_EQ(res.bad_block, 1);
}

TEST(FrictionContact, DeterministicBits) {
  Rng a(71), b(71);
  FrictionContactProblem pa = random_multibody(a, 5, 15, 0.6);
  FrictionContactProblem pb = random_multibody(b, 5, 15, 0.6);
  GaussSeidelOptions opt;
  Eigen::VectorXd ra, ua, rb, ub;
  const GaussSeidelResult x = solve_gauss_seidel(pa, opt, ra, ua);
  const GaussSeidelResult y = solve_gauss_seidel(pb, opt, rb, ub);
  EXPECT_EQ(x.sweeps, y.sweeps);
  EXPECT_EQ(ra, rb);
}

}  // namespace
}  // namespace crush
