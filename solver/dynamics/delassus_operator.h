// The two ways the friction-contact solvers apply the Delassus operator W of a FrictionContactProblem
// (solver/dynamics/friction_contact.h), with one interface so that Gauss-Seidel and the Newton method are
// written once:
//   LocalOperator  W given as 3x3 blocks (FCLIB local form): u is kept up to date, a change of r_c is
//                  scattered to every contact that column c of W couples;
//   BodyOperator   W = H M^-1 H^T (body form, the world's): the body velocity changes v = M^-1 H^T r are
//                  kept, u_c = J_c v + q_c is read when needed, a change of r_c moves at most two bodies.
// Internal to the solvers (friction_contact.cpp, prox_newton.cpp); callers use solve_friction_contact().
#pragma once

#include <vector>

#include <Eigen/Core>

#include "solver/dynamics/friction_contact.h"

namespace crush::detail {

class LocalOperator {
 public:
  // B must be a valid block CSR (validate()). `ok()` is false when a diagonal block is missing or
  // duplicated (then bad_contact() names the first).
  explicit LocalOperator(const BlockSparseMatrix3& B);
  bool ok() const { return bad_contact_ < 0; }
  int bad_contact() const { return bad_contact_; }
  int contacts() const { return m_; }
  const Mat3& diagonal(int c) const { return diag_[static_cast<std::size_t>(c)]; }

  // Gauss-Seidel state: u = W r + q, kept current by apply().
  void begin(const Eigen::VectorXd& q, const Eigen::VectorXd& r, Eigen::VectorXd& u) const;
  Vec3 velocity(int c, const Eigen::VectorXd& u, const Eigen::VectorXd& /*q*/) const { return u.segment<3>(3 * c); }
  void apply(int c, const Vec3& delta, Eigen::VectorXd& u) const {
    for (int k = col_start_[static_cast<std::size_t>(c)]; k < col_start_[static_cast<std::size_t>(c) + 1]; ++k)
      u.segment<3>(3 * col_row_[static_cast<std::size_t>(k)]).noalias() += col_blocks_[static_cast<std::size_t>(k)] * delta;
  }
  void refresh(const Eigen::VectorXd& /*q*/, Eigen::VectorXd& /*u*/) const {}   // u is always current
  // y = W x.
  void product(const Eigen::VectorXd& x, Eigen::VectorXd& y) const;

  const BlockSparseMatrix3& rows() const { return B_; }

 private:
  const BlockSparseMatrix3& B_;
  int m_ = 0;
  int bad_contact_ = -1;
  std::vector<Mat3> diag_;
  std::vector<int> col_start_, col_row_;
  std::vector<Mat3> col_blocks_;
};

class BodyOperator {
 public:
  explicit BodyOperator(const BodyForm& form);
  int contacts() const { return static_cast<int>(links_.size()); }
  int bodies() const { return form_.bodies; }
  const BodyForm& form() const { return form_; }
  const Mat3& diagonal(int c) const { return diag_[static_cast<std::size_t>(c)]; }

  // Gauss-Seidel state: v = M^-1 H^T r (per body, kept current by apply()) and u, current after refresh().
  void begin(const Eigen::VectorXd& q, const Eigen::VectorXd& r, Eigen::VectorXd& u);
  Vec3 velocity(int c, const Eigen::VectorXd& /*u*/, const Eigen::VectorXd& q) const {
    const Link& l = links_[static_cast<std::size_t>(c)];
    Vec3 u = q.segment<3>(3 * c) + l.J0 * v_[static_cast<std::size_t>(l.b0)];
    if (l.b1 >= 0) u.noalias() += l.J1 * v_[static_cast<std::size_t>(l.b1)];
    return u;
  }
  // The GS loop passes u; in this form the change goes to the bodies (u is refreshed after the sweep).
  // Touches only v of the contact's own bodies: contacts on disjoint bodies may apply concurrently.
  void apply(int c, const Vec3& delta, Eigen::VectorXd& /*u*/) {
    const Link& l = links_[static_cast<std::size_t>(c)];
    v_[static_cast<std::size_t>(l.b0)].noalias() += l.MJt0 * delta;
    if (l.b1 >= 0) v_[static_cast<std::size_t>(l.b1)].noalias() += l.MJt1 * delta;
  }
  void refresh(const Eigen::VectorXd& q, Eigen::VectorXd& u) const;
  // y = W x.
  void product(const Eigen::VectorXd& x, Eigen::VectorXd& y) const;

  // For the Newton method.
  struct Link {
    int b0 = -1, b1 = -1;
    Mat36 J0 = Mat36::Zero(), J1 = Mat36::Zero();
    Mat63 MJt0 = Mat63::Zero(), MJt1 = Mat63::Zero();   // M^-1 J^T
  };
  const Link& link(int c) const { return links_[static_cast<std::size_t>(c)]; }
  const Mat6& mass(int k) const { return mass_[static_cast<std::size_t>(k)]; }
  const Mat6& inverse_mass(int k) const { return form_.inverse_mass[static_cast<std::size_t>(k)]; }
  const std::vector<Vec6>& body_velocity() const { return v_; }
  // For the coloured sweeps (friction_contact.cpp), which run the updates of apply() on their own copy of
  // the links, laid out in sweep order.
  std::vector<Vec6>& mutable_body_velocity() { return v_; }

 private:
  const BodyForm& form_;
  std::vector<Link> links_;
  std::vector<Mat3> diag_;
  std::vector<Mat6> mass_;   // M_k (inverse of the given inverse mass)
  std::vector<Vec6> v_;
};

// Gauss-Seidel over either operator (friction_contact.cpp instantiates both). `local` holds the prepared
// diagonal blocks (prepare_local_coulomb of op.diagonal(c)), all valid; `sigma_hint` the slide roots per
// contact (in/out, m entries). r must have 3m entries (the start); u receives W r + q.
template <class Op>
GaussSeidelResult gauss_seidel(const FrictionContactProblem& p, const GaussSeidelOptions& opt, Op& op,
                               const std::vector<LocalCoulombBlock>& local, std::vector<double>& sigma_hint,
                               Eigen::VectorXd& r, Eigen::VectorXd& u);
extern template GaussSeidelResult gauss_seidel<LocalOperator>(const FrictionContactProblem&, const GaussSeidelOptions&,
                                                              LocalOperator&, const std::vector<LocalCoulombBlock>&,
                                                              std::vector<double>&, Eigen::VectorXd&, Eigen::VectorXd&);
extern template GaussSeidelResult gauss_seidel<BodyOperator>(const FrictionContactProblem&, const GaussSeidelOptions&,
                                                             BodyOperator&, const std::vector<LocalCoulombBlock>&,
                                                             std::vector<double>&, Eigen::VectorXd&, Eigen::VectorXd&);

// Prepares the diagonal blocks of op; returns the first rejected contact, or -1.
template <class Op>
int prepare_blocks(const Op& op, const std::vector<double>& mu, std::vector<LocalCoulombBlock>& local) {
  const int m = op.contacts();
  local.resize(static_cast<std::size_t>(m));
  for (int c = 0; c < m; ++c)
    if (prepare_local_coulomb(op.diagonal(c), mu[static_cast<std::size_t>(c)], local[static_cast<std::size_t>(c)]) ==
        LocalStatus::kInvalidInput)
      return c;
  return -1;
}

}  // namespace crush::detail
