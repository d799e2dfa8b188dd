#include "solver/breakage/grain_stress.h"

#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "breakage_test_shapes.h"
#include "solver/geometry/mass_properties.h"

namespace crush {
namespace {

// Relative tolerance for sums of a handful of products of O(1) numbers: rounding is ~1e-16 per
// operation, 1e-12 leaves room without hiding a wrong term (a wrong term is O(1)).
constexpr double kRel = 1e-12;

// A box prism (cross-section A = lx ly, height h = lz) between two plates pressed with force F. Each
// plate touches a whole face: four contact points at the corners, F/4 each, pointing into the grain.
TEST(GrainStress, BoxBetweenPlatesGivesMinusForceOverArea) {
  const double lx = 2.0, ly = 3.0, lz = 5.0, F = 7.0;
  const Vec3 centre(0.3, -1.2, 4.0);  // away from the origin: only contact vectors may matter
  const ConvexPolyhedron box = test::make_box(lx, ly, lz, centre);
  const MassProperties mp = compute_mass_properties(box);
  ASSERT_NEAR(mp.volume, lx * ly * lz, kRel * lx * ly * lz);

  std::vector<ContactLoad> contacts;
  for (int i = 0; i < 4; ++i) {
    const double x = centre.x() + ((i & 1) ? 0.5 : -0.5) * lx, y = centre.y() + ((i & 2) ? 0.5 : -0.5) * ly;
    contacts.push_back({Vec3(x, y, centre.z() + 0.5 * lz), Vec3(0, 0, -F / 4)});  // top plate pushes down
    contacts.push_back({Vec3(x, y, centre.z() - 0.5 * lz), Vec3(0, 0, +F / 4)});  // bottom plate pushes up
  }
  const StressState s = grain_stress(contacts, mp.centroid, mp.volume);
  ASSERT_EQ(s.status, BreakageStatus::kOk);
  EXPECT_EQ(s.contact_count, 8);
  // sigma_zz = -F h / V = -F / A (compression negative).
  const double expected = -F / (lx * ly);
  EXPECT_NEAR(s.tensor(2, 2), expected, kRel * std::abs(expected));
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      if (i != 2 || j != 2) {
        EXPECT_NEAR(s.tensor(i, j), 0.0, kRel * std::abs(expected)) << i << j;
      }
    }
  // Principal: sigma1 = sigma2 = 0, sigma3 = -F/A along z.
  EXPECT_NEAR(s.principal[0], 0.0, kRel * std::abs(expected));
  EXPECT_NEAR(s.principal[2], expected, kRel * std::abs(expected));
  EXPECT_NEAR(std::abs(s.axes.col(2).dot(Vec3::UnitZ())), 1.0, kRel);
}

// Single-point plate contacts at the centre of each face: same sigma_zz = -F h / V (the lever arm is
// the plate gap h whatever the contact's lateral position, as long as the two forces balance).
TEST(GrainStress, PlateStressIndependentOfCentroidForBalancedForces) {
  const double h = 4.0, V = 10.0, F = 3.0;
  const std::vector<ContactLoad> contacts = {{Vec3(0.2, 0.1, h), Vec3(0, 0, -F)}, {Vec3(0.2, 0.1, 0.0), Vec3(0, 0, F)}};
  for (const Vec3& c : {Vec3(0, 0, 2.0), Vec3(1.0, -2.0, 0.5), Vec3(-3.0, 4.0, 7.0)}) {
    const StressState s = grain_stress(contacts, c, V);
    ASSERT_EQ(s.status, BreakageStatus::kOk);
    EXPECT_NEAR(s.tensor(2, 2), -F * h / V, kRel * F * h / V);
    EXPECT_NEAR(s.tensor(0, 2), 0.0, kRel * F * h / V);
  }
}

// Hydrostatic contacts: equal inward forces at the 12 vertices of an icosahedron (a tight frame:
// sum n n^T = 4 I) and the 6 axis points (sum n n^T = 2 I). sigma = -(f r / V) sum n n^T = -6 f r / V I.
TEST(GrainStress, HydrostaticContactsGiveIsotropicTensor) {
  const double r = 1.5, f = 2.0, V = 9.0, phi = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Vec3> dirs = {Vec3::UnitX(), -Vec3::UnitX(), Vec3::UnitY(), -Vec3::UnitY(), Vec3::UnitZ(), -Vec3::UnitZ()};
  for (int s1 : {-1, 1})
    for (int s2 : {-1, 1}) {
      dirs.push_back(Vec3(0, s1, s2 * phi).normalized());
      dirs.push_back(Vec3(s1, s2 * phi, 0).normalized());
      dirs.push_back(Vec3(s2 * phi, 0, s1).normalized());
    }
  const Vec3 centre(1, 2, 3);
  std::vector<ContactLoad> contacts;
  for (const Vec3& n : dirs) contacts.push_back({centre + r * n, -f * n});
  const StressState s = grain_stress(contacts, centre, V);
  ASSERT_EQ(s.status, BreakageStatus::kOk);
  const double p = -6.0 * f * r / V;
  EXPECT_TRUE(s.tensor.isApprox(p * Mat3::Identity(), kRel)) << s.tensor;
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(s.principal[k], p, kRel * std::abs(p));
}

// A contact set carrying a net torque about the centroid gives a non-symmetric l (x) F sum; the paper
// averages opposite off-diagonal components. l = x, F = y, V = 2: raw_xy = 1/2, raw_yx = 0 -> 1/4 each.
TEST(GrainStress, TorqueCarryingInputIsSymmetrised) {
  const StressState s = grain_stress({{Vec3(1, 0, 0), Vec3(0, 1, 0)}}, Vec3::Zero(), 2.0);
  ASSERT_EQ(s.status, BreakageStatus::kOk);
  EXPECT_DOUBLE_EQ(s.raw(0, 1), 0.5);
  EXPECT_DOUBLE_EQ(s.raw(1, 0), 0.0);
  EXPECT_DOUBLE_EQ(s.tensor(0, 1), 0.25);
  EXPECT_DOUBLE_EQ(s.tensor(1, 0), 0.25);
  EXPECT_TRUE(s.tensor.isApprox(s.tensor.transpose()));
  // Principal stresses of [[0, 1/4], [1/4, 0]]: +1/4 along (1,1)/sqrt2, 0 along z, -1/4 along (1,-1)/sqrt2.
  EXPECT_NEAR(s.principal[0], 0.25, kRel);
  EXPECT_NEAR(s.principal[1], 0.0, kRel);
  EXPECT_NEAR(s.principal[2], -0.25, kRel);
  EXPECT_NEAR(std::abs(s.axes.col(0).dot(Vec3(1, 1, 0).normalized())), 1.0, kRel);
  EXPECT_NEAR(std::abs(s.axes.col(2).dot(Vec3(1, -1, 0).normalized())), 1.0, kRel);
}

// Principal stresses and axes of a constructed tensor R diag(3, -1, -5) R^T.
TEST(GrainStress, PrincipalStressesAndAxesOfConstructedTensor) {
  const Mat3 R = Eigen::AngleAxisd(0.7, Vec3(1, 2, -0.5).normalized()).toRotationMatrix();
  const StressState s = test::stress_with_axes(Vec3(3.0, -1.0, -5.0), R);
  ASSERT_EQ(s.status, BreakageStatus::kOk);
  EXPECT_NEAR(s.principal[0], 3.0, kRel * 5);
  EXPECT_NEAR(s.principal[1], -1.0, kRel * 5);
  EXPECT_NEAR(s.principal[2], -5.0, kRel * 5);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(std::abs(s.axes.col(k).dot(R.col(k))), 1.0, 1e-12) << k;
    EXPECT_NEAR(s.axes.col(k).norm(), 1.0, 1e-12);
  }
  EXPECT_NEAR(s.axes.determinant(), 1.0, 1e-12);  // right-handed
  // The axes reproduce the tensor: sum sigma_k n_k n_k^T.
  Mat3 rebuilt = Mat3::Zero();
  for (int k = 0; k < 3; ++k) rebuilt += s.principal[k] * s.axes.col(k) * s.axes.col(k).transpose();
  EXPECT_TRUE(rebuilt.isApprox(s.tensor, 1e-12));
}

TEST(GrainStress, ImpulsesDividedByTimeStep) {
  const double dt = 1e-3;
  const std::vector<ContactImpulse> imp = {{Vec3(0, 0, 1), Vec3(0.1, 0, -2e-3)}, {Vec3(0, 0, -1), Vec3(-0.1, 0, 2e-3)}};
  std::vector<ContactLoad> loads;
  for (const auto& c : imp) loads.push_back({c.point, c.impulse / dt});
  const StressState a = grain_stress_from_impulses(imp, dt, Vec3::Zero(), 3.0);
  const StressState b = grain_stress(loads, Vec3::Zero(), 3.0);
  ASSERT_EQ(a.status, BreakageStatus::kOk);
  EXPECT_EQ(a.tensor, b.tensor);  // same operations, same bits
  EXPECT_NEAR(a.tensor(2, 2), -2.0 * 2.0 / 3.0, kRel);
}

TEST(GrainStress, NoContactsGiveZeroStress) {
  const StressState s = grain_stress({}, Vec3::Zero(), 1.0);
  EXPECT_EQ(s.status, BreakageStatus::kOk);
  EXPECT_EQ(s.tensor, Mat3::Zero());
  EXPECT_EQ(s.principal, Vec3::Zero());
}

TEST(GrainStress, BadInputIsNamed) {
  const std::vector<ContactLoad> one = {{Vec3(1, 0, 0), Vec3(-1, 0, 0)}};
  EXPECT_EQ(grain_stress(one, Vec3::Zero(), 0.0).status, BreakageStatus::kInvalidVolume);
  EXPECT_EQ(grain_stress(one, Vec3::Zero(), -1.0).status, BreakageStatus::kInvalidVolume);
  EXPECT_EQ(grain_stress(one, Vec3::Zero(), std::numeric_limits<double>::quiet_NaN()).status,
            BreakageStatus::kInvalidVolume);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(grain_stress({{Vec3(1, 0, 0), Vec3(nan, 0, 0)}}, Vec3::Zero(), 1.0).status, BreakageStatus::kNonFiniteInput);
  EXPECT_EQ(grain_stress(one, Vec3(0, nan, 0), 1.0).status, BreakageStatus::kNonFiniteInput);
  EXPECT_EQ(grain_stress_from_impulses({}, 0.0, Vec3::Zero(), 1.0).status, BreakageStatus::kInvalidTimeStep);
  EXPECT_EQ(grain_stress_from_impulses({}, -1e-3, Vec3::Zero(), 1.0).status, BreakageStatus::kInvalidTimeStep);
  Mat3 bad = Mat3::Identity();
  bad(1, 2) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(stress_state_from_tensor(bad).status, BreakageStatus::kNonFiniteInput);
}

TEST(GrainStress, Deterministic) {
  std::vector<ContactLoad> contacts;
  Rng rng(42);
  for (int i = 0; i < 20; ++i) contacts.push_back({rng.unit_vector(), rng.unit_vector()});
  const StressState a = grain_stress(contacts, Vec3(0.1, 0.2, 0.3), 2.5);
  const StressState b = grain_stress(contacts, Vec3(0.1, 0.2, 0.3), 2.5);
  EXPECT_EQ(a.tensor, b.tensor);
  EXPECT_EQ(a.principal, b.principal);
  EXPECT_EQ(a.axes, b.axes);
}

}  // namespace
}  // namespace crush
