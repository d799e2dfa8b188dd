#include "solver/breakage/split_plane.h"

#include <algorithm>
#include <cmath>

#include "solver/breakage/breakage_tolerances.h"

namespace crush {

const char* to_string(PlaneSource s) {
  switch (s) {
    case PlaneSource::kBlended: return "blended";
    case PlaneSource::kShapeOnly: return "shape_only";
  }
  return "unknown";
}

Vec3 max_shear_normal(const StressState& stress) {
  const Vec3 sum = stress.axes.col(0) + stress.axes.col(2);  // n1 + n3; |n1 + n3| = sqrt(2) for orthonormal axes
  const double norm = sum.norm();
  return norm > 0.0 ? Vec3(sum / norm) : Vec3(Vec3::Zero());
}

SplitPlane blend_plane_normals(const Vec3& n_sigma, const Vec3& n_long_in, double weight) {
  SplitPlane p;
  p.weight = weight;
  if (!n_sigma.allFinite() || !n_long_in.allFinite() || !std::isfinite(weight)) {
    p.status = BreakageStatus::kNonFiniteInput;
    return p;
  }
  if (weight < 0.0 || weight > 1.0) {
    p.status = BreakageStatus::kInvalidBeta;
    return p;
  }
  // Align signs before mixing: n and -n are the same plane, and a blend of nearly opposite vectors
  // would cancel into a direction that neither term asks for.
  const Vec3 n_long = n_sigma.dot(n_long_in) < 0.0 ? Vec3(-n_long_in) : n_long_in;
  p.n_sigma = n_sigma;
  p.n_long = n_long;
  const Vec3 blend = weight * n_sigma + (1.0 - weight) * n_long;
  const double norm = blend.norm();
  if (!(norm > tol::kCancellingNormalNorm)) {
    p.status = BreakageStatus::kCancellingNormals;
    return p;
  }
  p.normal = blend / norm;
  return p;
}

SplitPlane split_plane_normal(const StressState& stress, const GrainMeasures& grain, double beta) {
  SplitPlane p;
  if (!std::isfinite(beta) || beta < 0.0) {
    p.status = BreakageStatus::kInvalidBeta;
    return p;
  }
  if (stress.status != BreakageStatus::kOk) {
    p.status = stress.status;
    return p;
  }
  if (!stress.principal.allFinite() || !stress.axes.allFinite() || !grain.extents.allFinite() ||
      !grain.mass.principal_axes.allFinite()) {
    p.status = BreakageStatus::kNonFiniteInput;
    return p;
  }
  const double a = grain.extents[0], c = grain.extents[2];
  if (!(a > 0.0) || !(c > 0.0)) {
    p.status = BreakageStatus::kInvalidShape;
    return p;
  }
  const double lambda = a / c;
  const double weight = std::pow(lambda, beta);
  // n_long: principal axis of the smallest moment I3 (column 2 of principal_axes, I1 >= I2 >= I3).
  const Vec3 n_long = grain.mass.principal_axes.col(2);

  const double s1 = stress.principal[0], s3 = stress.principal[2];
  const double scale = std::max(std::abs(s1), std::abs(s3));
  if (scale == 0.0) {
    p.status = BreakageStatus::kZeroStress;
    p.lambda = lambda;
    p.weight = weight;
    return p;
  }
  if (s1 - s3 <= tol::kIsotropicStressRel * scale) {
    // n1, n3 are arbitrary for an isotropic tensor: the shape alone decides (see header).
    p.source = PlaneSource::kShapeOnly;
    p.normal = n_long;
    p.n_long = n_long;
    p.lambda = lambda;
    p.weight = weight;
    return p;
  }
  p = blend_plane_normals(max_shear_normal(stress), n_long, weight);
  p.lambda = lambda;
  return p;
}

}  // namespace crush
