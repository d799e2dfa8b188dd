// Mean Cauchy stress of one grain from its contact forces, Eq. (2) of Iliev, Wittel & Herrmann (2019):
//   sigma = (1/V) sum_c l_c (x) F_c,   (l (x) F)_ij = l_i F_j,
// symmetrised by averaging the off-diagonal pairs, then its principal stresses and axes.
//
// Sign convention (tension positive). F_c is the force exerted ON this grain at contact c. At a
// compressive contact that force points INTO the grain, i.e. against l_c = x_contact - x_centroid, so
// l . F < 0 and the contact adds compression (negative normal stress). A grain squeezed between two
// plates by a force F (top contact: l_z = z_top - z_c, F_z = -F; bottom: l_z = z_bot - z_c, F_z = +F) gets
// sigma_zz = -F (z_top - z_bot) / V = -F h / V, which for a prism of cross-section A and height h is -F/A.
// docs/model.md ("Grain stress") uses its magnitude F h / V; the sign here is negative.
//
// Lever arm. The paper calls l_c "the branch vector of the two particles forming the c-th contact"
// (centre to centre). This function uses the contact vector l_c = x_contact - x_centroid instead, which is
// the per-grain (Love-Weber / Bagi) form: it is defined for wall contacts (a wall has no centre), and
// the centre-to-centre branch vector is the sum of the two grains' contact vectors, so using it per
// grain would double a grain's stress for equal grains (docs/model.md, "Lever arm"). A caller who wants the
// branch-vector reading can pass x_centroid + branch as the contact point.
//
// Body forces (gravity) are not contacts and do not enter Eq. (2): a grain resting on a plate is
// loaded by the plate's contact force alone, which carries its weight.
#pragma once

#include <vector>

#include "solver/breakage/breakage_status.h"
#include "solver/common/types.h"

namespace crush {

// One contact of the grain: where it acts and the force ON this grain (world frame).
struct ContactLoad {
  Vec3 point = Vec3::Zero();
  Vec3 force = Vec3::Zero();
};

// The same, with the impulse of one time step from the NSCD solver (F_c = impulse / dt).
struct ContactImpulse {
  Vec3 point = Vec3::Zero();
  Vec3 impulse = Vec3::Zero();
};

struct StressState {
  BreakageStatus status = BreakageStatus::kOk;
  Mat3 raw = Mat3::Zero();         // (1/V) sum l (x) F before symmetrisation (not symmetric when the
                                   // contact forces carry a net torque about the centroid)
  Mat3 tensor = Mat3::Zero();      // symmetrised: (raw + raw^T) / 2
  Vec3 principal = Vec3::Zero();   // sigma1 >= sigma2 >= sigma3 (tension positive)
  Mat3 axes = Mat3::Identity();    // columns n1, n2, n3: unit principal axes (right-handed; sign
                                   // convention of principal_frame: largest component positive)
  int contact_count = 0;
};

// Eq. (2) over the given contacts. Zero contacts give a zero tensor with status kOk (a free grain).
// Fails with kInvalidVolume (V <= 0) or kNonFiniteInput; the tensors are then zero.
StressState grain_stress(const std::vector<ContactLoad>& contacts, const Vec3& centroid, double volume);

// Eq. (2) with F_c = impulse_c / dt (the NSCD solver's per-step impulses). kInvalidTimeStep for dt <= 0.
StressState grain_stress_from_impulses(const std::vector<ContactImpulse>& contacts, double dt, const Vec3& centroid,
                                       double volume);

// Symmetrises a (possibly non-symmetric) stress tensor and computes its principal stresses and axes.
// kNonFiniteInput for NaN/inf entries.
StressState stress_state_from_tensor(const Mat3& tensor);

}  // namespace crush
