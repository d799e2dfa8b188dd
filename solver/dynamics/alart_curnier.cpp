#include "solver/dynamics/alart_curnier.h"

#include <cmath>

namespace crush {

Vec3 alart_curnier_phi(const Vec3& r, const Vec3& u, double mu, double rho_n, double rho_t) {
  const double p_n = r(0) - rho_n * u(0);
  if (!(p_n > 0.0)) return r;   // separated: P_R+(p_N) = 0 and the disk is the point 0
  const double s = mu * p_n;
  const double z1 = r(1) - rho_t * u(1), z2 = r(2) - rho_t * u(2);
  const double nz = std::sqrt(z1 * z1 + z2 * z2);
  if (nz <= s) return Vec3(rho_n * u(0), rho_t * u(1), rho_t * u(2));
  const double k = s / nz;
  return Vec3(rho_n * u(0), r(1) - k * z1, r(2) - k * z2);
}

AlartCurnierValue alart_curnier(const Vec3& r, const Vec3& u, double mu, double rho_n, double rho_t) {
  AlartCurnierValue v;
  const double p_n = r(0) - rho_n * u(0);
  if (!(p_n > 0.0)) {
    v.phi = r;
    v.A.setIdentity();
    v.B.setZero();
    v.regime = AlartCurnierCase::kSeparated;
    return v;
  }
  v.A.setZero();
  v.B.setZero();
  v.phi(0) = rho_n * u(0);
  v.B(0, 0) = rho_n;
  const double s = mu * p_n;
  const double z1 = r(1) - rho_t * u(1), z2 = r(2) - rho_t * u(2);
  const double nz = std::sqrt(z1 * z1 + z2 * z2);
  if (nz <= s) {
    v.phi(1) = rho_t * u(1);
    v.phi(2) = rho_t * u(2);
    v.B(1, 1) = rho_t;
    v.B(2, 2) = rho_t;
    v.regime = AlartCurnierCase::kStick;
    return v;
  }
  const double k = s / nz;
  const double h1 = z1 / nz, h2 = z2 / nz;
  v.phi(1) = r(1) - k * z1;
  v.phi(2) = r(2) - k * z2;
  // P = I - zh zh^T on the tangent plane.
  const double p11 = 1.0 - h1 * h1, p12 = -h1 * h2, p22 = 1.0 - h2 * h2;
  v.A(1, 0) = -mu * h1;
  v.A(2, 0) = -mu * h2;
  v.A(1, 1) = 1.0 - k * p11;
  v.A(1, 2) = -k * p12;
  v.A(2, 1) = -k * p12;
  v.A(2, 2) = 1.0 - k * p22;
  v.B(1, 0) = mu * rho_n * h1;
  v.B(2, 0) = mu * rho_n * h2;
  v.B(1, 1) = rho_t * k * p11;
  v.B(1, 2) = rho_t * k * p12;
  v.B(2, 1) = rho_t * k * p12;
  v.B(2, 2) = rho_t * k * p22;
  v.regime = AlartCurnierCase::kSlide;
  return v;
}

}  // namespace crush
