// Shapes, stress states and parameters shared by the breakage tests.
#pragma once

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "solver/breakage/breakage_rule.h"
#include "solver/breakage/failure_criterion.h"
#include "solver/breakage/grain_stress.h"
#include "solver/common/types.h"
#include "solver/geometry/hull.h"
#include "solver/geometry/polyhedron.h"
#include "solver/geometry/random_grain.h"

namespace crush::test {

// Table I of the paper in its simulation units (stress unit 612.5 Pa, length unit 0.025 m): sigma_C =
// 20 MPa, sigma_T = sigma_S = 10 MPa, d0 = 0.05 m, m = 3, P_f = 0.6. The test shapes are drawn in that
// length unit (unit boxes, d = d0 = 2). The solver's structs have no defaults of their own (the scene
// holds them in SI), so the tests say which values they use.
inline StrengthParams table1_strength() {
  StrengthParams p;
  p.sigma_C = 32000.0;
  p.sigma_T = 16000.0;
  p.sigma_S = 16000.0;
  p.d0 = 2.0;
  p.weibull_m = 3.0;
  p.pf = 0.6;
  return p;
}

// table1_strength() with the paper's split-plane beta = 1 and the circumscribed d.
inline BreakageParams table1_params() {
  BreakageParams p;
  p.strength = table1_strength();
  p.beta = 1.0;
  p.diameter = DiameterMeasure::kCircumscribed;
  return p;
}

// Axis-aligned box with side lengths (lx, ly, lz), centred at `centre`.
inline ConvexPolyhedron make_box(double lx, double ly, double lz, const Vec3& centre = Vec3::Zero(),
                                 const Quat& rotation = Quat::Identity()) {
  std::vector<Vec3> corners;
  for (int i = 0; i < 8; ++i) {
    const Vec3 local(((i & 1) ? 0.5 : -0.5) * lx, ((i & 2) ? 0.5 : -0.5) * ly, ((i & 4) ? 0.5 : -0.5) * lz);
    corners.push_back(rotation * local + centre);
  }
  HullResult h = convex_hull(corners);
  EXPECT_EQ(h.status, GeometryStatus::kOk);
  return h.polyhedron;
}

inline ConvexPolyhedron make_random_grain(int n, std::uint64_t seed, const Vec3& half_axes) {
  HullResult h = random_grain(n, seed, half_axes);
  EXPECT_EQ(h.status, GeometryStatus::kOk);
  return h.polyhedron;
}

// A stress state with principal stresses s (descending) along the columns of the rotation R.
inline StressState stress_with_axes(const Vec3& s, const Mat3& R) {
  return stress_state_from_tensor(R * s.asDiagonal() * R.transpose());
}

inline double angle_between_lines(const Vec3& a, const Vec3& b) {
  // Angle between the lines (not the vectors): n and -n are the same plane.
  return std::acos(std::min(1.0, std::abs(a.normalized().dot(b.normalized()))));
}

}  // namespace crush::test
