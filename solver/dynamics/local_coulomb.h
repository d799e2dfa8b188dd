// The exact solution of the single-contact Coulomb friction problem (Siconos/FCLIB local form):
//
//   u = W r + b,   r in K_mu = {r : |r_T| <= mu r_N},   u_hat = u + mu |u_T| e_N in K_mu^*,   r . u_hat = 0,
//
// per contact the order [N, T1, T2], W a 3x3 positive definite block (general: neither diagonal nor
// isotropic; not even exactly symmetric - the Capsules FCLIB problem has diagonal blocks asymmetric by 1%:
// what is required is x^T W x > 0), mu >= 0. No penalty, no regularisation. The three regimes:
//   take-off  r = 0                    iff b_N >= 0;
//   stick     r = -W^-1 b              iff that r lies in K_mu (then u = 0);
//   slide     r on the cone boundary, |r_T| = mu r_N, u_N = 0, u_T = -sigma r_T with sigma > 0.
//
// Slide as a 1-D root find. For sigma >= 0 let r(sigma) = -(W + sigma P_T)^-1 b with P_T = diag(0, 1, 1).
// By construction u_N = 0 and u_T = -sigma r_T, so r(sigma) is a slide solution iff
//   h(sigma) = mu r_N(sigma) - |r_T(sigma)| = 0 with sigma > 0.
// W + sigma P_T has a positive definite symmetric part for all sigma >= 0, so it is invertible, its Schur
// complement on N is > 0 and r(sigma) is continuous; h(0) < 0 exactly when stick fails (b_N < 0), and
// h(sigma -> inf) = -mu b_N / W_NN > 0. So a root always exists in (0, inf): an existence proof and a
// bracket at once. The root is found to machine precision by a safeguarded Newton method on
// psi(sigma) = mu r_N / |r_T| - 1 (same root; exactly linear in sigma for an isotropic block, so Newton is
// nearly one-step), kept inside the shrinking bracket by bisection, and started from the contact's root
// of the previous Gauss-Seidel sweep when given (2-4 evaluations). Should Newton fail (NaN, step cap),
// Brent's method takes over on sigma in [0, s] or on kappa = 1/sigma in [0, 1/s] (s the mean tangential
// stiffness), so that the root variable keeps full relative precision for slow and fast sliding alike.
// One evaluation (a 2x2 inverse and a Schur complement) costs about 40-60 flops.
// When the problem has several slide solutions (large mu with strong N-T coupling), one of them is returned.
#pragma once

#include <cstdint>

#include "solver/common/types.h"

namespace crush {

enum class LocalStatus : std::uint8_t {
  kSeparated = 0,   // take-off: b_N >= 0, r = 0
  kStick,           // r = -W^-1 b inside the cone, u = 0
  kSlide,           // r on the cone boundary (for mu = 0: r_T = 0, frictionless), u_N = 0
  kNotConverged,    // the root find hit its cap; r is the last iterate, not to be trusted
  kInvalidInput,    // NaN/inf, mu < 0, W far from symmetric or its symmetric part not positive definite
};
const char* to_string(LocalStatus s);

// Everything about one contact that does not depend on b: computed once per block and reused by every
// Gauss-Seidel sweep (the Delassus blocks do not change during a solve).
struct LocalCoulombBlock {
  Mat3 W = Mat3::Identity();
  Mat3 W_inverse = Mat3::Identity();
  double mu = 0.0;
  double split = 1.0;   // sigma at which the root find switches from sigma to kappa = 1/sigma
  bool valid = false;   // false: the block failed the checks of prepare_local_coulomb
};

// Checks and factorises one block. Returns kInvalidInput (block.valid = false) for NaN/inf, mu < 0 or
// mu not finite, a W far from symmetric (tol::kLocalBlockAsymmetry) or one whose symmetric part is not
// positive definite (tol::kLocalBlockMinEigenRatio); otherwise kStick as a plain "ok".
LocalStatus prepare_local_coulomb(const Mat3& W, double mu, LocalCoulombBlock& block);

// Solves u = W r + b for one prepared block. `iterations` (optional) receives the number of evaluations
// of the slide equation (0 for take-off and stick). `sigma_hint` (optional, in/out): a previous slide
// root sigma of the same contact (0: none) to start from; on a slide it receives the new root, otherwise
// it is left as it was. It changes only the work done, not the answer (beyond rounding).
LocalStatus solve_local_coulomb(const LocalCoulombBlock& block, const Vec3& b, Vec3& r,
                                int* iterations = nullptr, double* sigma_hint = nullptr);

// The same with Brent's bracketing method alone for the slide root (the fallback of the Newton path):
// slower, kept callable so that tests can compare the two paths.
LocalStatus solve_local_coulomb_brent(const LocalCoulombBlock& block, const Vec3& b, Vec3& r,
                                      int* iterations = nullptr);

// One-shot form: prepare and solve.
LocalStatus solve_local_coulomb(const Mat3& W, const Vec3& b, double mu, Vec3& r, int* iterations = nullptr);

// Siconos' per-contact error term (fc3d_unitary_compute_and_add_error): |r - P_K(r - u_hat)|^2 with
// u_hat = u + mu |u_T| e_N, rho = 1. Summed over contacts and square-rooted it is the unnormalised
// global error.
double local_coulomb_error_squared(const Vec3& r, const Vec3& u, double mu);

// Euclidean projection onto K_mu = {|x_T| <= mu x_N}, exactly as Siconos' projectionOnCone.
Vec3 project_on_coulomb_cone(const Vec3& x, double mu);

// The same with its (generalized) Jacobian D = dP/dx: I inside the cone, 0 in its polar, and on the way to
// the boundary, with n = (mu |x_T| + x_N) / (1 + mu^2) and h = x_T / |x_T|:
//   D = [ 1, mu h^T ; mu h, mu^2 h h^T + (1 + mu^2) (mu n / |x_T|) (I - h h^T) ] / (1 + mu^2),
// symmetric with eigenvalues in [0, 1]. Used by the Newton methods (prox_newton.h).
Vec3 project_on_coulomb_cone(const Vec3& x, double mu, Mat3& D);

}  // namespace crush
