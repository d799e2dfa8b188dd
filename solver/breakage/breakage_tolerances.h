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

// A fragment of a multi-fragment event whose volume is at most this fraction of its parent's is a sliver:
// the event is refused (kSliverFragment). A plane through the centre of mass never leaves less than
// (3/4)^3 = 27/64 of the volume on either side (Gruenbaum), so a binary split never meets it; wedges of a
// multi-fragment rule can be thin. 1e-6: far above rounding, far below any fragment the statistics count.
// Unit: ratio.
inline constexpr double kSliverVolumeRel = 1e-6;

// The fragments of one event must add up to the parent's volume within this fraction (cells that overlap
// or leave gaps are a rule's error, kCellsDoNotTile); the clipping itself is exact to ~1e-15. Unit: ratio.
inline constexpr double kCellTilingRel = 1e-9;

}  // namespace crush::tol
