// Tolerances and caps of the frictional-contact solvers (solver/dynamics/local_coulomb.*,
// solver/dynamics/friction_contact.*), each with its meaning and unit.
#pragma once

namespace crush::tol {

// A 3x3 Delassus block W_cc may be asymmetric by at most this fraction of |W|_max (|W - W^T|_max). The
// local solver is exact for any W with a positive definite symmetric part; the check only rejects blocks
// that are plainly not Delassus operators. FCLIB's Capsules has diagonal blocks asymmetric by 0.3% of
// |W|_max (1% of an entry). Unit: ratio.
inline constexpr double kLocalBlockAsymmetry = 0.1;

// The smallest eigenvalue of the symmetric part of W_cc, relative to its largest, below which the block
// counts as singular
// (kInvalidInput). Blocks up to condition 1e14 are still solved; beyond, W^-1 b carries no digit. Unit: ratio.
inline constexpr double kLocalBlockMinEigenRatio = 1e-14;

// Cap on the evaluations of the slide equation h(sigma) = mu r_N - |r_T| in the fallback root find
// (Brent's method). It converges to machine precision in about 10-40 evaluations; the cap only
// guards against a bug or a NaN. Unit: evaluations.
inline constexpr int kLocalMaxIterations = 200;

// Cap on the safeguarded Newton steps of the slide root find before it hands over to Brent's method.
// From a warm start it needs 2-4; from a cold start about 5-10. Unit: steps.
inline constexpr int kLocalMaxNewtonSteps = 60;

// Relative bracket width at which the local root find stops: a few ulps of the root, i.e. machine
// precision in the root variable. Unit: ratio.
inline constexpr double kLocalRootRelTol = 2.0 * 2.220446049250313e-16;

// The global error is divided by max(|q|, |r|, |u|) only when that exceeds this, as Siconos 4.4
// fc3d_compute_error does (DBL_EPSILON); otherwise the absolute error is returned. Unit: as q and r.
inline constexpr double kErrorNormFloor = 2.220446049250313e-16;

}  // namespace crush::tol
