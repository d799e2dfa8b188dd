// The Alart-Curnier function of one contact and its generalized Jacobian (Alart & Curnier, Comput. Methods
// Appl. Mech. Eng. 92, 353, 1991; the form Siconos' fc3d_AlartCurnier calls "standard"):
//
//   p_N   = r_N - rho_N u_N
//   Phi_N = r_N - max(0, p_N)
//   z     = r_T - rho_T u_T,   s = mu max(0, p_N)
//   Phi_T = r_T - P_D(s)(z)    (P_D(s): projection on the disk of radius s)
//
// Phi(r, u) = 0 exactly when (r, u) satisfies Signorini and Coulomb's law at the contact (any rho > 0), so a
// zero of Phi over all contacts with u = W r + q solves the friction-contact problem of
// friction_contact.h. Its generalized Jacobian is dPhi = A dr + B du with the 3x3 blocks
//   separated (p_N <= 0):  A = I, B = 0 (Phi = r: the disk has radius 0);
//   in contact, stick (|z| <= s): A = 0, B = diag(rho_N, rho_T, rho_T) (Phi = rho u);
//   in contact, slide (|z| > s):  A_NN = 0, B_NN = rho_N; with zh = z/|z|, kappa = s/|z| < 1 and
//                                 P = I - zh zh^T:  A_TN = -mu zh, A_TT = I - kappa P,
//                                 B_TN = mu rho_N zh, B_TT = rho_T kappa P.
// (On the kinks p_N = 0 and |z| = s the element of the side written first is taken.)
#pragma once

#include <cstdint>

#include "solver/common/types.h"

namespace crush {

enum class AlartCurnierCase : std::uint8_t { kSeparated = 0, kStick, kSlide };

struct AlartCurnierValue {
  Vec3 phi = Vec3::Zero();
  Mat3 A = Mat3::Identity();   // dPhi/dr
  Mat3 B = Mat3::Zero();       // dPhi/du
  AlartCurnierCase regime = AlartCurnierCase::kSeparated;
};

// Phi and its Jacobian blocks at (r, u) for friction mu >= 0 and rho_n, rho_t > 0.
AlartCurnierValue alart_curnier(const Vec3& r, const Vec3& u, double mu, double rho_n, double rho_t);

// Phi alone (the line search's merit function evaluates many trial points).
Vec3 alart_curnier_phi(const Vec3& r, const Vec3& u, double mu, double rho_n, double rho_t);

}  // namespace crush
