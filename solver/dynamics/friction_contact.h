// The 3D frictional contact problem in the Siconos/FCLIB local form and our nonlinear Gauss-Seidel
// solver for it.
//
//   u = W r + q,  per contact c (order [N, T1, T2]):  r_c in K_mu_c,  u_hat_c = u_c + mu_c |u_cT| e_N in K*_mu_c,
//   r_c . u_hat_c = 0.
//
// Error measure: exactly Siconos 4.4's fc3d_compute_error (libsiconos-numerics 4.4.0, Debian 12) as its
// NSGS solver calls it (fc3d_nsgs passes norm = |q|_2):
//   error = sqrt( sum_c | r_c - P_K(r_c - u_hat_c) |^2 ) / max(|q|_2, |r|_2, |u|_2)
// with u = W r + q recomputed from r, u_hat_c = u_c + mu_c |u_cT| e_N, rho = 1, P_K Siconos'
// projectionOnCone; no division when the max is below DBL_EPSILON. The public source (GitHub master,
// numerics/src/FrictionContact/fc3d_compute_error.c) divides by the norm argument alone, and older
// versions by |q| + 1: the max(|q|, |r|, |u|) of the installed 4.4 was established by calling its
// fc3d_compute_error on cases where each of the three dominates, and tests/reference/siconos_fc3d_test.cpp
// checks our value against the library's to 1e-12 relative.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "solver/common/types.h"
#include "solver/dynamics/local_coulomb.h"

namespace crush {

// A square matrix of 3x3 blocks, CSR by block row: the blocks of block row i are
// blocks[row_start[i] .. row_start[i+1]) with block columns col[...]. Each Mat3 is column-major.
struct BlockSparseMatrix3 {
  int block_rows = 0;
  std::vector<int> row_start;   // block_rows + 1 entries (empty when the matrix is unset)
  std::vector<int> col;
  std::vector<Mat3> blocks;

  bool empty() const { return row_start.empty(); }
  int nonzero_blocks() const { return static_cast<int>(blocks.size()); }
};

// Plain data. W is given densely (3m x 3m, column-major) and/or block-sparse; where both are set they
// must be the same matrix. q has 3m entries, mu m entries.
struct FrictionContactProblem {
  int contacts = 0;
  Eigen::MatrixXd W_dense;      // 0 x 0 when unset
  BlockSparseMatrix3 W_blocks;  // empty when unset
  Eigen::VectorXd q;
  std::vector<double> mu;
};

enum class ProblemStatus : std::uint8_t {
  kOk = 0,
  kBadSize,        // sizes of W, q, mu do not match 3m / m, or the CSR structure is malformed
  kMissingMatrix,  // neither dense nor block-sparse W set
  kNonFinite,      // NaN/inf in W, q or mu, or mu < 0
};
const char* to_string(ProblemStatus s);

ProblemStatus validate(const FrictionContactProblem& problem);

// Block-sparse copy of a dense 3m x 3m matrix; blocks that are exactly zero are dropped, diagonal blocks
// are always kept.
BlockSparseMatrix3 to_block_sparse(const Eigen::MatrixXd& dense);
Eigen::MatrixXd to_dense(const BlockSparseMatrix3& blocks);

// u = W r + q (uses the block-sparse W when set, the dense one otherwise).
void compute_velocity(const FrictionContactProblem& problem, const Eigen::VectorXd& r, Eigen::VectorXd& u);

// Siconos' error measure (see the top of this file). `u_out`, when given, receives u = W r + q.
double fc3d_error(const FrictionContactProblem& problem, const Eigen::VectorXd& r,
                  Eigen::VectorXd* u_out = nullptr);
// The same given an already computed u (no product with W).
double fc3d_error_given_velocity(const FrictionContactProblem& problem, const Eigen::VectorXd& r,
                                 const Eigen::VectorXd& u);

// ------------------------------------------------------------------ nonlinear Gauss-Seidel
struct GaussSeidelOptions {
  double tolerance = 1e-8;     // on fc3d_error
  int max_sweeps = 100000;     // one sweep = one local solve per contact, in order
  bool warm_start = false;     // start from the r passed in (else from r = 0)
  // Over-relaxation r_c <- P_K(omega r_c_new + (1 - omega) r_c_old) (1 = plain Gauss-Seidel, which
  // reproduces Siconos NSGS sweep for sweep). Measured to 1e-8 (sweeps at omega 1 / 1.5): Capsules
  // 2302 / 758, Box_Stacks 32 / 32 (19 at 1.2), PerioBox 34 / 49. Symmetric (forward-backward) sweeps
  // were tried and were worse on all three files (1962, 91, 90 sweeps at omega 1), so they are not offered.
  double relaxation = 1.0;
};

enum class GaussSeidelStatus : std::uint8_t {
  kConverged = 0,     // fc3d_error (recomputed from scratch) <= tolerance
  kMaxSweeps,         // cap reached; r is the last iterate, `error` says how far it is
  kInvalidInput,      // validate() failed or a diagonal block is not SPD/symmetric (see problem_status)
  kNumericalFailure,  // a NaN/inf appeared during the sweeps
};
const char* to_string(GaussSeidelStatus s);

struct GaussSeidelResult {
  GaussSeidelStatus status = GaussSeidelStatus::kInvalidInput;
  ProblemStatus problem_status = ProblemStatus::kOk;
  int sweeps = 0;
  double error = 0.0;               // fc3d_error of the returned r, recomputed from scratch
  int full_error_checks = 0;        // products u = W r + q done to confirm convergence
  long long local_not_converged = 0;  // local solves that hit their cap (their last iterate was used)
  int bad_block = -1;               // first contact whose diagonal block was rejected
};

// Convergence criterion: after every sweep the error is evaluated on the incrementally updated u (cost:
// one cone projection per contact); when that drops to the tolerance, u is recomputed from scratch
// (one product with W) and the sweep only counts as converged if the exact error is <= tolerance too.
// So the reported error is always the exact fc3d_error of the returned r.
//
// Per contact: b = u_c - W_cc r_c, r_c <- solve_local_coulomb(W_cc, b), and u += W_:c (r_c new - old),
// with W_:c read from a block-column copy of W built once (no symmetry assumed).
// r and u are resized to 3m; on return u = W r + q exactly as used for the error.
GaussSeidelResult solve_gauss_seidel(const FrictionContactProblem& problem, const GaussSeidelOptions& options,
                                     Eigen::VectorXd& r, Eigen::VectorXd& u);

}  // namespace crush
