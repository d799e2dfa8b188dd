// Random friction-contact problems for the solver tests, in both forms of W (friction_contact.h): rigid
// bodies (6 dof, random SPD mass), contacts between random pairs or with the fixed ground, each contact a
// random orthonormal frame at a random lever arm on each body. W = H M^-1 H^T couples contacts that share a
// body and is singular when the contacts outnumber the dofs. q = H^T v_free (a q outside the range of H^T
// can make the problem infeasible), with a downward drift.
#pragma once

#include "solver/common/rng.h"
#include "solver/dynamics/friction_contact.h"

namespace crush::test {

inline FrictionContactProblem random_body_form(Rng& rng, int bodies, int contacts, double mu) {
  FrictionContactProblem p;
  p.contacts = contacts;
  BodyForm& F = p.body_form;
  F.bodies = bodies;
  for (int b = 0; b < bodies; ++b) {
    const double mass = rng.uniform(0.5, 2.0);
    const Mat3 R = rng.rotation().toRotationMatrix();
    const Vec3 inertia(rng.uniform(0.1, 1.0), rng.uniform(0.1, 1.0), rng.uniform(0.1, 1.0));
    Mat6 im = Mat6::Zero();
    im.topLeftCorner<3, 3>() = Mat3::Identity() / mass;
    im.bottomRightCorner<3, 3>() = R * inertia.cwiseInverse().asDiagonal() * R.transpose();
    im = 0.5 * (im + im.transpose()).eval();
    F.inverse_mass.push_back(im);
  }
  for (int c = 0; c < contacts; ++c) {
    const int a = static_cast<int>(rng.below(static_cast<std::uint64_t>(bodies)));
    int other = static_cast<int>(rng.below(static_cast<std::uint64_t>(bodies + 1))) - 1;   // -1: ground
    if (other == a) other = -1;
    const Mat3 frame = rng.rotation().toRotationMatrix();   // columns: n, t1, t2
    auto block = [&](double sign) {
      const Vec3 arm = rng.unit_vector() * rng.uniform(0.2, 1.0);
      Mat36 J;
      for (int k = 0; k < 3; ++k) {
        const Vec3 d = sign * frame.col(k);
        J.block<1, 3>(k, 0) = d.transpose();
        J.block<1, 3>(k, 3) = arm.cross(d).transpose();
      }
      return J;
    };
    F.body.push_back({a, other});
    const Mat36 J0 = block(1.0);
    F.jacobian.push_back({J0, other >= 0 ? block(-1.0) : Mat36::Zero()});
  }
  Eigen::VectorXd v_free(6 * bodies);
  for (int i = 0; i < 6 * bodies; ++i) v_free(i) = rng.uniform(-1.0, 1.0);
  for (int b = 0; b < bodies; ++b) v_free(6 * b + 2) -= 1.0;
  p.q.resize(3 * contacts);
  for (int c = 0; c < contacts; ++c) {
    Vec3 q = F.jacobian[static_cast<std::size_t>(c)][0] * v_free.segment<6>(6 * F.body[static_cast<std::size_t>(c)][0]);
    if (F.body[static_cast<std::size_t>(c)][1] >= 0)
      q += F.jacobian[static_cast<std::size_t>(c)][1] * v_free.segment<6>(6 * F.body[static_cast<std::size_t>(c)][1]);
    p.q.segment<3>(3 * c) = q;
  }
  p.mu.assign(static_cast<std::size_t>(contacts), mu);
  return p;
}

// The same problem in the local form (W block-sparse, no body form).
inline FrictionContactProblem local_form_of(const FrictionContactProblem& p) {
  FrictionContactProblem l;
  l.contacts = p.contacts;
  l.W_blocks = to_block_sparse(p.body_form, p.contacts);
  l.q = p.q;
  l.mu = p.mu;
  return l;
}

}  // namespace crush::test
