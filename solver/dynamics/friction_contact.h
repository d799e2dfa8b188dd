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

#include <array>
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

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Mat36 = Eigen::Matrix<double, 3, 6>;
using Mat63 = Eigen::Matrix<double, 6, 3>;

// W = H M^-1 H^T in factored form, as the world assembles it (the FCLIB global form with a block-diagonal
// M): bodies with 6 velocity coordinates each and a symmetric positive definite 6x6 inverse mass, and per
// contact c at most two bodies with their 3x6 Jacobian blocks, so that the local velocity is
//   u_c = J_c0 v_{body_c0} + J_c1 v_{body_c1} + q_c,   v_k = M_k^-1 sum_{c at k} J_ck^T r_c
// (v: the velocity change the impulses make). body_c1 = -1 (and J_c1 unused) for a contact with a fixed
// wall. A body with fewer than 6 free coordinates (the top plate moves along z only) has zero Jacobian
// columns for the others and any positive mass there.
struct BodyForm {
  int bodies = 0;
  std::vector<Mat6> inverse_mass;              // per body
  std::vector<std::array<int, 2>> body;        // per contact: its bodies (-1: none)
  std::vector<std::array<Mat36, 2>> jacobian;  // per contact: the blocks for body[c][0], body[c][1]

  bool empty() const { return body.empty() && bodies == 0; }
};

// Plain data. W is given densely (3m x 3m, column-major), block-sparse and/or in body form; where more
// than one is set they must be the same matrix (the solvers use the body form when it is set, else the
// block-sparse W, else the dense one). q has 3m entries, mu m entries.
struct FrictionContactProblem {
  int contacts = 0;
  Eigen::MatrixXd W_dense;      // 0 x 0 when unset
  BlockSparseMatrix3 W_blocks;  // empty when unset
  BodyForm body_form;           // empty when unset
  Eigen::VectorXd q;
  std::vector<double> mu;
};

enum class ProblemStatus : std::uint8_t {
  kOk = 0,
  kBadSize,        // sizes of W, q, mu do not match 3m / m, or the CSR structure is malformed
  kMissingMatrix,  // no form of W set
  kNonFinite,      // NaN/inf in W, q or mu, or mu < 0
  kBadInverseMass, // body form: an inverse mass that is not symmetric positive definite
};
const char* to_string(ProblemStatus s);

ProblemStatus validate(const FrictionContactProblem& problem);

// Block-sparse copy of a dense 3m x 3m matrix; blocks that are exactly zero are dropped, diagonal blocks
// are always kept.
BlockSparseMatrix3 to_block_sparse(const Eigen::MatrixXd& dense);
Eigen::MatrixXd to_dense(const BlockSparseMatrix3& blocks);
// W = H M^-1 H^T of a body form as block-sparse (blocks of contacts that share a body; diagonal always).
BlockSparseMatrix3 to_block_sparse(const BodyForm& form, int contacts);

// u = W r + q (uses the body form when set, else the block-sparse W, else the dense one).
void compute_velocity(const FrictionContactProblem& problem, const Eigen::VectorXd& r, Eigen::VectorXd& u);

// Siconos' error measure (see the top of this file). `u_out`, when given, receives u = W r + q.
double fc3d_error(const FrictionContactProblem& problem, const Eigen::VectorXd& r,
                  Eigen::VectorXd* u_out = nullptr);
// The same given an already computed u (no product with W).
double fc3d_error_given_velocity(const FrictionContactProblem& problem, const Eigen::VectorXd& r,
                                 const Eigen::VectorXd& u);

// ------------------------------------------------------------------ nonlinear Gauss-Seidel
// The order of the contacts within a sweep.
enum class SweepOrder : std::uint8_t {
  kForward = 0,   // 0, 1, ..., m-1 every sweep (Siconos NSGS)
  kSymmetric,     // forward and backward sweeps alternate (load travels both ways along a chain)
  // Body form: the contacts by colours of the body-conflict graph (contact_colouring.h), the contacts of
  // one colour touching disjoint bodies, so each colour's local solves run on `threads` OpenMP threads;
  // the contacts of hub bodies (the plates) first, serially. The sequence (overflow set, colour 0, 1, ...)
  // is run backwards on odd sweeps, as kSymmetric does. The same bits for any thread count. The local form
  // has no body information: there kColoured runs the kSymmetric order, serially.
  kColoured,
};
const char* to_string(SweepOrder o);

struct GaussSeidelOptions {
  double tolerance = 1e-8;     // on fc3d_error
  int max_sweeps = 100000;     // one sweep = one local solve per contact, in order
  bool warm_start = false;     // start from the r passed in (else from r = 0)
  // Over-relaxation r_c <- P_K(omega r_c_new + (1 - omega) r_c_old) (1 = plain Gauss-Seidel, which
  // reproduces Siconos NSGS sweep for sweep). Measured to 1e-8 (sweeps at omega 1 / 1.5): Capsules
  // 2302 / 758, Box_Stacks 32 / 32 (19 at 1.2), PerioBox 34 / 49.
  double relaxation = 1.0;
  // Symmetric sweeps were worse on all three FCLIB files (1962, 91, 90 sweeps at omega 1, against 2302, 32,
  // 34 forward); offered for the world's chains of grains, where they are measured separately.
  SweepOrder order = SweepOrder::kForward;
  // OpenMP threads of the kColoured sweeps (body form); the other orders and the local form run serially.
  // The result does not depend on it.
  int threads = 1;
  // kColoured: bodies with more contacts than this are hubs, their contacts solved serially
  // (contact_colouring.h; the world always uses kColouringHubDegree = 64). 0 puts every contact on a body
  // in the overflow set: the kSymmetric order run by the coloured code (tests and benchmarks).
  int colouring_hub_degree = 64;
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
  int full_error_checks = 0;        // errors evaluated on u = W r + q from scratch (the start: u = q from r = 0)
  long long local_not_converged = 0;  // local solves that hit their cap (their last iterate was used)
  int bad_block = -1;               // first contact whose diagonal block was rejected
  // kColoured on a body form: the colours and the contacts of the serial overflow set (else 0).
  int colours = 0;
  int overflow_contacts = 0;
};

// Convergence criterion: after every sweep the error is evaluated on the current u (local form: kept up to
// date by the updates; body form: recomputed from the body velocities, about a third of a sweep; either
// way one cone projection per contact); when that drops to the tolerance, u is recomputed from scratch
// (one product with W) and the sweep only counts as converged if the exact error is <= tolerance too.
// So the reported error is always the exact fc3d_error of the returned r. (One exception, with the same
// result: in the local form, after the first sweep from r = 0 with the block rows in column order, the u
// of the updates is bit for bit the product's, so it is not recomputed; see gauss_seidel().)
//
// Per contact: b = u_c - W_cc r_c, r_c <- solve_local_coulomb(W_cc, b), then the change is applied: in the
// local form u += W_:c (r_c new - old) with W_:c read from a block-column copy of W built once (no
// symmetry assumed); in the body form v_k += M_k^-1 J_ck^T (r_c new - old) for the (at most two) bodies of
// c, and u_c = J_c v + q_c is read when needed. The two forms of the same problem give the same iterates
// up to rounding.
// r and u are resized to 3m; on return u = W r + q exactly as used for the error.
GaussSeidelResult solve_gauss_seidel(const FrictionContactProblem& problem, const GaussSeidelOptions& options,
                                     Eigen::VectorXd& r, Eigen::VectorXd& u);

}  // namespace crush
