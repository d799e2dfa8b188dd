// Orientation of the degradation (split) plane, Sec. II B:
//   n_p = lambda^beta n_sigma + (1 - lambda^beta) n_long,   normalised, through the centre of mass.
//
// n_sigma: normal of a maximum-shear plane, (n1 + n3) normalised, n1 and n3 the principal stress axes of
//   sigma1 and sigma3. The paper writes (n1 + n3)/2; since n_p is normalised only the direction matters,
//   but the mix weights lambda^beta and 1 - lambda^beta are only the intended convex weights when both
//   vectors are unit, and |(n1 + n3)/2| = 1/sqrt(2), so we normalise n_sigma first (docs/model.md).
//   Eigenvectors have no sign: n1 + n3 and n1 - n3 are the two conjugate maximum-shear planes, and the
//   paper does not say which; we take n1 + n3 with principal_frame's deterministic sign convention.
// n_long: the principal inertia axis of the smallest moment I3, i.e. the grain's longest direction. The
//   paper writes "n_1^I = n_3^I defines the axis of smallest rotational moment", a typo: with I1 >= I2 >= I3
//   the axis of the smallest moment is n_3^I (docs/model.md, "Split plane"). A plane whose
//   NORMAL is n_long cuts perpendicular to the longest direction, which is the paper's stated intent
//   ("elongated particles are more likely to fragment along a plane perpendicular to their longest
//   direction").
// Signs: n_long is flipped if n_sigma . n_long < 0 before mixing, so that the blend does not partly
//   cancel (a normal and its negative are the same plane). After that |n_p| >= 1/sqrt(2).
// lambda = a / c, the shortest over the longest extent of the grain along its principal inertia axes
//   (measure_grain). beta >= 0 (paper: 1); beta = 0 gives the stress plane alone (the cascading case the
//   paper warns of), large beta pushes elongated grains towards the shape plane.
//
// Degenerate cases, by name:
//   kZeroStress: all principal stresses are exactly zero (no contacts): no stress direction, no plane.
//   Isotropic (hydrostatic) stress (sigma1 - sigma3 within tol::kIsotropicStressRel): n1, n3 are
//     arbitrary, so n_sigma is undefined. The plane falls back to n_long (source kShapeOnly, status kOk)
//     because a grain can fail in compression under such a state; the paper does not treat this case.
//   kCancellingNormals: the blend is (near) the zero vector; unreachable for unit inputs after the sign
//     alignment, kept as a guard for zero or non-unit inputs to blend_plane_normals.
#pragma once

#include <cstdint>

#include "solver/breakage/breakage_status.h"
#include "solver/breakage/grain_stress.h"
#include "solver/common/types.h"
#include "solver/geometry/mass_properties.h"

namespace crush {

enum class PlaneSource : std::uint8_t {
  kBlended = 0,  // lambda^beta n_sigma + (1 - lambda^beta) n_long
  kShapeOnly,    // isotropic stress: n_sigma undefined, n_p = n_long
};
const char* to_string(PlaneSource s);

struct SplitPlane {
  BreakageStatus status = BreakageStatus::kOk;
  PlaneSource source = PlaneSource::kBlended;
  Vec3 normal = Vec3::UnitZ();   // unit n_p (valid when status == kOk)
  Vec3 n_sigma = Vec3::Zero();   // unit (n1 + n3)/|n1 + n3| (zero when undefined)
  Vec3 n_long = Vec3::Zero();    // unit axis of I3, sign-aligned with n_sigma
  double lambda = 0.0;           // a / c
  double weight = 0.0;           // lambda^beta, the weight of n_sigma
};

// n_sigma = (n1 + n3)/|n1 + n3| from a stress state's principal axes. Always unit for orthonormal axes.
Vec3 max_shear_normal(const StressState& stress);

// Aligns n_long with n_sigma (flip if their dot is negative), mixes with weight w of n_sigma, normalises.
// kCancellingNormals when the blend is below tol::kCancellingNormalNorm, kNonFiniteInput, kInvalidBeta
// when w is outside [0, 1].
SplitPlane blend_plane_normals(const Vec3& n_sigma, const Vec3& n_long, double weight);

// The full rule: n_sigma from the stress, n_long and lambda from the grain measures, weight lambda^beta.
// kInvalidBeta (beta < 0), kInvalidShape (extents not positive), kZeroStress, kNonFiniteInput.
SplitPlane split_plane_normal(const StressState& stress, const GrainMeasures& grain, double beta);

}  // namespace crush
