// The two ways the friction-contact solvers apply the Delassus operator W of a FrictionContactProblem
// (solver/dynamics/friction_contact.h), with one interface so that Gauss-Seidel and the Newton method are
// written once:
//   LocalOperator  W given as 3x3 blocks (FCLIB local form): u is kept up to date, a change of r_c is
//                  scattered to every contact that column c of W couples;
//   BodyOperator   W = H M^-1 H^T (body form, the world's): the body velocity changes v = M^-1 H^T r are
//                  kept, u_c = J_c v + q_c is read when needed, a change of r_c moves at most two bodies.
// Internal to the solvers (friction_contact.cpp, prox_newton.cpp); callers use solve_friction_contact().
#pragma once

#include <memory>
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
  const Mat3& diagonal(int c) const { return B_.blocks[static_cast<std::size_t>(index_[m_ + 1 + c])]; }

  // Gauss-Seidel state: u = W r + q, kept current by apply(). From r = 0 (every entry zero) u is q itself,
  // without the product (the same values: q + W 0 differs from q at most in the sign of a zero), and
  // begin_from says so (true).
  void begin(const Eigen::VectorXd& q, const Eigen::VectorXd& r, Eigen::VectorXd& u) const { begin_from(q, r, u); }
  bool begin_from(const Eigen::VectorXd& q, const Eigen::VectorXd& r, Eigen::VectorXd& u) const;
  // Every block row's blocks in non-decreasing column order (to_block_sparse's and the readers' layout):
  // then the updates of a first sweep from r = 0 add up to u in the product's order (gauss_seidel).
  bool rows_in_column_order() const { return rows_in_column_order_; }
  Vec3 velocity(int c, const Eigen::VectorXd& u, const Eigen::VectorXd& /*q*/) const { return u.segment<3>(3 * c); }
  void apply(int c, const Vec3& delta, Eigen::VectorXd& u) const {
    for (int k = index_[c]; k < index_[c + 1]; ++k) {
      const ColumnBlock& e = column_[k];
      u.segment<3>(3 * e.row).noalias() += e.W * delta;
    }
  }
  void refresh(const Eigen::VectorXd& /*q*/, Eigen::VectorXd& /*u*/) const {}   // u is always current
  // y = W x.
  void product(const Eigen::VectorXd& x, Eigen::VectorXd& y) const;

  const BlockSparseMatrix3& rows() const { return B_; }

 private:
  const BlockSparseMatrix3& B_;
  int m_ = 0;
  int bad_contact_ = -1;
  bool rows_in_column_order_ = true;
  // Block column c of W (no symmetry assumed): its blocks W_ic with their block rows i, in increasing i.
  struct ColumnBlock {
    Mat3 W;
    int row;
  };
  // One allocation for both arrays (the tiny problems' solve is mostly fixed cost: each allocation
  // counts): column_ (the blocks of column c at column_[index_[c] .. index_[c + 1])), then index_ (m + 1
  // column starts, then at index_[m + 1 + c] the position of W_cc in B.blocks).
  std::unique_ptr<unsigned char[]> storage_;
  ColumnBlock* column_ = nullptr;
  int* index_ = nullptr;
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

// fc3d_error_given_velocity with |q| given (the same bits when q_norm = p.q.norm()).
double fc3d_error_given_velocity(const FrictionContactProblem& p, double q_norm, const Eigen::VectorXd& r,
                                 const Eigen::VectorXd& u);

// solve_gauss_seidel without its validate() and option checks, for solve_friction_contact, which has made
// them already (validate() cost as much as the local solves on the 1-4-contact problems).
GaussSeidelResult solve_gauss_seidel_validated(const FrictionContactProblem& p, const GaussSeidelOptions& opt,
                                               Eigen::VectorXd& r, Eigen::VectorXd& u);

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
