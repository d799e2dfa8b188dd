#include "solver/dynamics/local_coulomb.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "solver/dynamics/friction_tolerances.h"

namespace crush {

const char* to_string(LocalStatus s) {
  switch (s) {
    case LocalStatus::kSeparated: return "separated";
    case LocalStatus::kStick: return "stick";
    case LocalStatus::kSlide: return "slide";
    case LocalStatus::kNotConverged: return "not_converged";
    case LocalStatus::kInvalidInput: return "invalid_input";
  }
  return "unknown";
}

namespace {

// r(sigma) = -(W + sigma P_T)^-1 b by block elimination: with A = W_TT + sigma I (2x2, general),
//   S = W_NN - W_NT A^-1 W_TN > 0,  r_N = -(b_N - W_NT A^-1 b_T) / S,  r_T = -A^-1 (W_TN r_N + b_T).
// A^-1 is passed as its four entries (ai00, ai01, ai10, ai11), computed from sigma or from kappa = 1/sigma.
struct SlideEval {
  double h;     // mu r_N - |r_T|
  double r_n;
  double r_t1, r_t2;
};

inline SlideEval evaluate_slide(const LocalCoulombBlock& blk, const Vec3& b, double ai00, double ai01, double ai10,
                                double ai11) {
  const Mat3& W = blk.W;
  // x = A^-1 W_TN, y = A^-1 b_T
  const double x1 = ai00 * W(1, 0) + ai01 * W(2, 0);
  const double x2 = ai10 * W(1, 0) + ai11 * W(2, 0);
  const double y1 = ai00 * b(1) + ai01 * b(2);
  const double y2 = ai10 * b(1) + ai11 * b(2);
  const double schur = W(0, 0) - (W(0, 1) * x1 + W(0, 2) * x2);
  SlideEval e{};
  e.r_n = -(b(0) - (W(0, 1) * y1 + W(0, 2) * y2)) / schur;
  e.r_t1 = -(x1 * e.r_n + y1);
  e.r_t2 = -(x2 * e.r_n + y2);
  e.h = blk.mu * e.r_n - std::sqrt(e.r_t1 * e.r_t1 + e.r_t2 * e.r_t2);
  return e;
}

// The root variable x is sigma (use_kappa = false) or kappa = 1/sigma (use_kappa = true). For kappa,
// A^-1 = kappa (I + kappa W_TT)^-1, exact down to kappa = 0 (sigma = inf).
inline SlideEval evaluate_at(const LocalCoulombBlock& blk, const Vec3& b, double x, bool use_kappa) {
  const Mat3& W = blk.W;
  double a00, a01, a10, a11, scale;
  if (use_kappa) {
    a00 = 1.0 + x * W(1, 1);
    a01 = x * W(1, 2);
    a10 = x * W(2, 1);
    a11 = 1.0 + x * W(2, 2);
    scale = x;
  } else {
    a00 = W(1, 1) + x;
    a01 = W(1, 2);
    a10 = W(2, 1);
    a11 = W(2, 2) + x;
    scale = 1.0;
  }
  const double f = scale / (a00 * a11 - a01 * a10);
  return evaluate_slide(blk, b, f * a11, -f * a01, -f * a10, f * a00);
}

inline Vec3 assemble(const SlideEval& e) { return Vec3(e.r_n, e.r_t1, e.r_t2); }

// Newton's variable: psi(sigma) = mu r_N / |r_T| - 1, zero exactly where h is, increasing, and exactly
// linear in sigma for an isotropic diagonal W (then |r_T| = |b_T| / (w_T + sigma)), so Newton is nearly
// one-step. Its derivative uses dr/dsigma = -(W + sigma P_T)^-1 P_T r, i.e. the same elimination with
// right-hand side (0, r_T).
struct NewtonEval {
  double psi;
  double dpsi;
  double r_n, r_t1, r_t2;
};

inline NewtonEval evaluate_newton(const LocalCoulombBlock& blk, const Vec3& b, double sigma) {
  const Mat3& W = blk.W;
  const double a00 = W(1, 1) + sigma, a01 = W(1, 2), a10 = W(2, 1), a11 = W(2, 2) + sigma;
  const double f = 1.0 / (a00 * a11 - a01 * a10);
  const double i00 = f * a11, i01 = -f * a01, i10 = -f * a10, i11 = f * a00;
  const double x1 = i00 * W(1, 0) + i01 * W(2, 0);
  const double x2 = i10 * W(1, 0) + i11 * W(2, 0);
  const double y1 = i00 * b(1) + i01 * b(2);
  const double y2 = i10 * b(1) + i11 * b(2);
  const double inv_schur = 1.0 / (W(0, 0) - (W(0, 1) * x1 + W(0, 2) * x2));
  NewtonEval e{};
  e.r_n = -(b(0) - (W(0, 1) * y1 + W(0, 2) * y2)) * inv_schur;
  e.r_t1 = -(x1 * e.r_n + y1);
  e.r_t2 = -(x2 * e.r_n + y2);
  // d = dr/dsigma = -(W + sigma P_T)^-1 (0, r_T)
  const double z1 = i00 * e.r_t1 + i01 * e.r_t2;
  const double z2 = i10 * e.r_t1 + i11 * e.r_t2;
  const double d_n = (W(0, 1) * z1 + W(0, 2) * z2) * inv_schur;
  const double d_t1 = -(x1 * d_n + z1);
  const double d_t2 = -(x2 * d_n + z2);
  const double t2 = e.r_t1 * e.r_t1 + e.r_t2 * e.r_t2;
  const double t = std::sqrt(t2);
  e.psi = blk.mu * e.r_n / t - 1.0;
  e.dpsi = blk.mu * (d_n - e.r_n * (e.r_t1 * d_t1 + e.r_t2 * d_t2) / t2) / t;
  return e;
}

// Safeguarded Newton on psi(sigma) over the bracket (lo, hi) = (0, inf), psi(0) < 0 < psi(inf), started at
// `start` (a previous root, or the tangential stiffness scale). A Newton step leaving the bracket is
// replaced by bisection (geometric once both ends are positive and far apart, quadrupling while hi is
// infinite). Stops when the step or the bracket is within a few ulps of sigma. Returns false (caller
// falls back to Brent) on a NaN or after tol::kLocalMaxNewtonSteps steps.
inline bool newton_slide(const LocalCoulombBlock& blk, const Vec3& b, double start, Vec3& r, double& sigma_out,
                         int& evals) {
  double lo = 0.0;
  double hi = std::numeric_limits<double>::infinity();
  double x = start;
  for (int it = 0; it < tol::kLocalMaxNewtonSteps; ++it) {
    const NewtonEval e = evaluate_newton(blk, b, x);
    ++evals;
    if (!std::isfinite(e.psi)) return false;
    r = Vec3(e.r_n, e.r_t1, e.r_t2);
    sigma_out = x;
    if (e.psi == 0.0) return true;
    if (e.psi < 0.0) lo = x; else hi = x;
    double next = e.dpsi > 0.0 ? x - e.psi / e.dpsi : std::numeric_limits<double>::quiet_NaN();
    if (!(next > lo && next < hi)) {
      if (hi == std::numeric_limits<double>::infinity()) {
        next = 4.0 * x;
      } else if (lo == 0.0) {
        next = 0.25 * hi;
      } else {
        next = hi > 4.0 * lo ? std::sqrt(lo * hi) : 0.5 * (lo + hi);
      }
    }
    if (std::fabs(next - x) <= tol::kLocalRootRelTol * x) return true;
    if (hi < std::numeric_limits<double>::infinity() && hi - lo <= tol::kLocalRootRelTol * hi) return true;
    x = next;
  }
  return false;
}

// Slide by Brent's method (Brent 1973, "Algorithms for minimization without derivatives", ch. 4) on
// h = mu r_N - |r_T|, bracketed on sigma in [0, split] or kappa = 1/sigma in [0, 1/split]. r0 = -W^-1 b
// (outside the cone). `evals` is incremented per evaluation.
LocalStatus slide_by_brent(const LocalCoulombBlock& blk, const Vec3& b, const Vec3& r0, Vec3& r, int& evals) {
  const double b_n = b(0);
  const SlideEval at_zero{blk.mu * r0(0) - std::sqrt(r0(1) * r0(1) + r0(2) * r0(2)), r0(0), r0(1), r0(2)};

  // Slide: bracket the root of h. h(0) < 0 and h(inf) = -mu b_N / W_NN > 0.
  const SlideEval at_split = evaluate_at(blk, b, blk.split, false);
  const bool use_kappa = at_split.h < 0.0;   // root beyond the split: fast sliding, solve in kappa = 1/sigma
  double xa, xb, fa, fb;
  if (use_kappa) {
    xa = 0.0;   // sigma = inf
    fa = blk.mu * (-b_n / blk.W(0, 0));
    xb = 1.0 / blk.split;
    fb = at_split.h;
  } else {
    xa = 0.0;   // sigma = 0
    fa = at_zero.h;
    xb = blk.split;
    fb = at_split.h;
  }
  if (fb == 0.0) {
    r = assemble(at_split);
    return LocalStatus::kSlide;
  }

  // Stop at machine precision in the root variable.
  double xc = xa, fc = fa;
  double d = xb - xa, e = d;
  SlideEval best = at_split;
  bool converged = false;
  while (evals < tol::kLocalMaxIterations) {
    if ((fb > 0.0 && fc > 0.0) || (fb < 0.0 && fc < 0.0)) {
      xc = xa;
      fc = fa;
      d = xb - xa;
      e = d;
    }
    if (std::fabs(fc) < std::fabs(fb)) {
      xa = xb;
      xb = xc;
      xc = xa;
      fa = fb;
      fb = fc;
      fc = fa;
    }
    const double tol1 = tol::kLocalRootRelTol * std::fabs(xb) + std::numeric_limits<double>::min();
    const double xm = 0.5 * (xc - xb);
    if (std::fabs(xm) <= tol1 || fb == 0.0) {
      converged = true;
      break;
    }
    if (std::fabs(e) >= tol1 && std::fabs(fa) > std::fabs(fb)) {
      double p, q;
      const double s = fb / fa;
      if (xa == xc) {
        p = 2.0 * xm * s;   // secant
        q = 1.0 - s;
      } else {
        const double qq = fa / fc;   // inverse quadratic interpolation
        const double rr = fb / fc;
        p = s * (2.0 * xm * qq * (qq - rr) - (xb - xa) * (rr - 1.0));
        q = (qq - 1.0) * (rr - 1.0) * (s - 1.0);
      }
      if (p > 0.0) q = -q; else p = -p;
      if (2.0 * p < std::min(3.0 * xm * q - std::fabs(tol1 * q), std::fabs(e * q))) {
        e = d;
        d = p / q;
      } else {
        d = xm;
        e = d;
      }
    } else {
      d = xm;
      e = d;
    }
    xa = xb;
    fa = fb;
    xb += std::fabs(d) > tol1 ? d : (xm > 0.0 ? tol1 : -tol1);
    best = evaluate_at(blk, b, xb, use_kappa);
    fb = best.h;
    ++evals;
    if (!std::isfinite(fb)) break;
  }
  // xb is the best end of the final bracket; `best` may belong to the other end after a swap.
  best = evaluate_at(blk, b, xb, use_kappa);
  r = assemble(best);
  if (!converged || !r.allFinite()) return LocalStatus::kNotConverged;
  return LocalStatus::kSlide;
}

// A cheap sufficient test for the eigenvalue check of prepare_local_coulomb (lambda_min > kLocalBlockMinEigenRatio
// lambda_max of the symmetric S), which the 3x3 eigen solver made the most expensive part of a tiny solve
// (~1700 instructions a block, 40% of a one-sweep solve of a 4-contact problem). With the LDL^T pivots
// d1, d2, d3 of S (no pivoting): all positive makes S positive definite, then lambda_max <= tr S and
// lambda_min >= det S / lambda_max^2 >= d1 d2 d3 / (tr S)^2, so d1 d2 d3 >= kClearRatio (tr S)^3 gives
// lambda_min / lambda_max >= kClearRatio. The computed pivots are those of S + E with |E| of a few ulps of
// tr S (LDL^T of a positive definite matrix is backward stable), far below the 1e4 margin kClearRatio
// leaves over kLocalBlockMinEigenRatio, and the eigen solver's eigenvalues carry errors of the same size:
// so where this says true the eigen solver would have accepted the block too. Where it says false (a
// pivot <= 0, or a condition beyond 1 / kClearRatio) the eigen solver decides, as before.
inline bool clearly_well_conditioned(const Mat3& S) {
  constexpr double kClearRatio = 1e4 * tol::kLocalBlockMinEigenRatio;
  const double d1 = S(0, 0);
  if (!(d1 > 0.0)) return false;
  const double l10 = S(1, 0) / d1, l20 = S(2, 0) / d1;
  const double d2 = S(1, 1) - l10 * S(1, 0);
  if (!(d2 > 0.0)) return false;
  const double s21 = S(2, 1) - l20 * S(1, 0);
  const double d3 = S(2, 2) - l20 * S(2, 0) - s21 * s21 / d2;
  if (!(d3 > 0.0)) return false;
  const double trace = S(0, 0) + S(1, 1) + S(2, 2);
  return d1 * d2 * d3 >= kClearRatio * trace * trace * trace;
}

}  // namespace

namespace {

// The checks and factors of prepare_local_coulomb; W_inverse and split are written only when it succeeds.
bool check_and_factor(const Mat3& W, double mu, Mat3& W_inverse, double& split) {
  if (!W.allFinite() || !std::isfinite(mu) || mu < 0.0) return false;
  const double scale = W.cwiseAbs().maxCoeff();
  if (!(scale > 0.0)) return false;
  if ((W - W.transpose()).cwiseAbs().maxCoeff() > tol::kLocalBlockAsymmetry * scale) return false;
  // Positive definiteness of the symmetric part (x^T W x > 0): it makes W + sigma P_T invertible with a
  // positive Schur complement for every sigma >= 0, which is all the slide bracket needs.
  const Mat3 sym = 0.5 * (W + W.transpose());
  if (!clearly_well_conditioned(sym)) {
    Eigen::SelfAdjointEigenSolver<Mat3> eig(sym, Eigen::EigenvaluesOnly);
    const Vec3 ev = eig.eigenvalues();
    if (!(ev(0) > tol::kLocalBlockMinEigenRatio * ev(2))) return false;
  }
  W_inverse = W.inverse();
  if (!W_inverse.allFinite()) return false;
  split = 0.5 * (W(1, 1) + W(2, 2));
  return true;
}

}  // namespace

LocalStatus prepare_local_coulomb(const Mat3& W, double mu, LocalCoulombBlock& block) {
  // Every field written once (no reset of the whole block first: on the 1-4-contact problems the blocks'
  // preparation is a fifth of a solve).
  block.W = W;
  block.mu = mu;
  block.valid = check_and_factor(W, mu, block.W_inverse, block.split);
  if (block.valid) return LocalStatus::kStick;
  block.W_inverse.setIdentity();   // as a default-constructed block
  block.split = 1.0;
  return LocalStatus::kInvalidInput;
}

LocalStatus solve_local_coulomb(const LocalCoulombBlock& blk, const Vec3& b, Vec3& r, int* iterations,
                                double* sigma_hint) {
  if (iterations) *iterations = 0;
  if (!blk.valid || !b.allFinite()) {
    r.setZero();
    return LocalStatus::kInvalidInput;
  }
  const double b_n = b(0);
  // Take-off: r = 0 satisfies the law iff u_hat = b + mu |b_T| e_N lies in K^*, i.e. iff b_N >= 0.
  if (b_n >= 0.0) {
    r.setZero();
    return LocalStatus::kSeparated;
  }
  // Frictionless: the cone is the ray r_T = 0; u_N = 0 gives r_N = -b_N / W_NN.
  if (blk.mu == 0.0) {
    r = Vec3(-b_n / blk.W(0, 0), 0.0, 0.0);
    return LocalStatus::kSlide;
  }
  // Stick: sigma = 0 gives r = -W^-1 b; it is the solution iff it lies in the cone.
  Vec3 r0 = blk.W_inverse * (-b);
  const double r0_t2 = r0(1) * r0(1) + r0(2) * r0(2);
  if (r0(0) >= 0.0 && r0_t2 <= blk.mu * blk.mu * r0(0) * r0(0)) {
    r0 -= blk.W_inverse * (blk.W * r0 + b);   // one step of iterative refinement: residual at rounding level
    r = r0;
    return LocalStatus::kStick;
  }

  // Slide: safeguarded Newton from the hint (or the stiffness scale); Brent's method as the fallback.
  int evals = 0;
  double sigma = 0.0;
  const double start = sigma_hint && *sigma_hint > 0.0 && std::isfinite(*sigma_hint) ? *sigma_hint : blk.split;
  if (newton_slide(blk, b, start, r, sigma, evals)) {
    if (iterations) *iterations = evals;
    if (sigma_hint) *sigma_hint = sigma;
    return LocalStatus::kSlide;
  }
  const LocalStatus fallback = slide_by_brent(blk, b, r0, r, evals);
  if (iterations) *iterations = evals;
  return fallback;
}

LocalStatus solve_local_coulomb_brent(const LocalCoulombBlock& blk, const Vec3& b, Vec3& r, int* iterations) {
  if (iterations) *iterations = 0;
  if (!blk.valid || !b.allFinite()) {
    r.setZero();
    return LocalStatus::kInvalidInput;
  }
  if (b(0) >= 0.0) {
    r.setZero();
    return LocalStatus::kSeparated;
  }
  if (blk.mu == 0.0) {
    r = Vec3(-b(0) / blk.W(0, 0), 0.0, 0.0);
    return LocalStatus::kSlide;
  }
  Vec3 r0 = blk.W_inverse * (-b);
  if (r0(0) >= 0.0 && r0(1) * r0(1) + r0(2) * r0(2) <= blk.mu * blk.mu * r0(0) * r0(0)) {
    r0 -= blk.W_inverse * (blk.W * r0 + b);
    r = r0;
    return LocalStatus::kStick;
  }
  int evals = 0;
  const LocalStatus s = slide_by_brent(blk, b, r0, r, evals);
  if (iterations) *iterations = evals;
  return s;
}

LocalStatus solve_local_coulomb(const Mat3& W, const Vec3& b, double mu, Vec3& r, int* iterations) {
  LocalCoulombBlock block;
  if (prepare_local_coulomb(W, mu, block) == LocalStatus::kInvalidInput) {
    r.setZero();
    if (iterations) *iterations = 0;
    return LocalStatus::kInvalidInput;
  }
  return solve_local_coulomb(block, b, r, iterations);
}

Vec3 project_on_coulomb_cone(const Vec3& x, double mu) {
  const double norm_t = std::sqrt(x(1) * x(1) + x(2) * x(2));
  if (mu * norm_t <= -x(0)) return Vec3::Zero();   // in the polar cone
  if (norm_t <= mu * x(0)) return x;                // inside
  const double n = (mu * norm_t + x(0)) / (mu * mu + 1.0);
  return Vec3(n, mu * n * x(1) / norm_t, mu * n * x(2) / norm_t);
}

Vec3 project_on_coulomb_cone(const Vec3& x, double mu, Mat3& D) {
  const double norm_t = std::sqrt(x(1) * x(1) + x(2) * x(2));
  if (mu * norm_t <= -x(0)) {   // in the polar cone
    D.setZero();
    return Vec3::Zero();
  }
  if (norm_t <= mu * x(0)) {    // inside
    D.setIdentity();
    return x;
  }
  const double k = 1.0 / (mu * mu + 1.0);
  const double n = (mu * norm_t + x(0)) / (mu * mu + 1.0);   // as project_on_coulomb_cone
  const double h1 = x(1) / norm_t, h2 = x(2) / norm_t;
  const double c = mu * n / norm_t;   // tangential stretch of the projected disk
  D(0, 0) = k;
  D(0, 1) = D(1, 0) = k * mu * h1;
  D(0, 2) = D(2, 0) = k * mu * h2;
  D(1, 1) = k * mu * mu * h1 * h1 + c * (1.0 - h1 * h1);
  D(2, 2) = k * mu * mu * h2 * h2 + c * (1.0 - h2 * h2);
  D(1, 2) = D(2, 1) = k * mu * mu * h1 * h2 - c * h1 * h2;
  return Vec3(n, mu * n * x(1) / norm_t, mu * n * x(2) / norm_t);   // as project_on_coulomb_cone, bit for bit
}

double local_coulomb_error_squared(const Vec3& r, const Vec3& u, double mu) {
  // De Saxce's modified velocity u_hat = u + mu |u_T| e_N; natural map r - P_K(r - u_hat), rho = 1.
  const Vec3 x(r(0) - u(0) - mu * std::sqrt(u(1) * u(1) + u(2) * u(2)), r(1) - u(1), r(2) - u(2));
  return (r - project_on_coulomb_cone(x, mu)).squaredNorm();
}

}  // namespace crush
