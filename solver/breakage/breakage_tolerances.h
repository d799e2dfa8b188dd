// Tolerances of solver/breakage, each with its meaning and unit. (The module-wide ones of solver/ are
// in solver/common/tolerances.h; these live here so that the breakage module owns its own.)
#pragma once

namespace crush::tol {

// Principal stresses count as isotropic (no defined n1, n3, so no stress-based split direction) when
// sigma1 - sigma3 <= this fraction of max(|sigma1|, |sigma3|). 1e-9 is far above the rounding of the
// 3x3 eigen-solver (~1e-15 relative) and far below any physical deviatoric stress. Unit: ratio.
inline constexpr double kIsotropicStressRel = 1e-9;

// The blended split normal lambda^beta n_sigma + (1 - lambda^beta) n_long counts as the zero vector below
// this norm. With unit inputs aligned so that n_sigma . n_long >= 0 the norm is >= 1/sqrt(2), so this only
// catches zero or non-unit inputs. Unit: dimensionless (norm of a blend of unit vectors).
inline constexpr double kCancellingNormalNorm = 1e-12;

// A unit-vector input (n_sigma, n_long) is accepted when | |n| - 1 | <= this. Unit: dimensionless.
inline constexpr double kUnitVectorSlack = 1e-9;

// Principal stresses are accepted as sorted (sigma1 >= sigma2 >= sigma3) up to this fraction of
// max |sigma_i| (eigen-solver rounding). Unit: ratio.
inline constexpr double kPrincipalOrderSlackRel = 1e-12;

}  // namespace crush::tol
