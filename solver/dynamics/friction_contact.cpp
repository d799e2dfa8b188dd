#include "solver/dynamics/friction_contact.h"

#include <algorithm>
#include <cmath>

#include "solver/dynamics/friction_tolerances.h"

namespace crush {

const char* to_string(ProblemStatus s) {
  switch (s) {
    case ProblemStatus::kOk: return "ok";
    case ProblemStatus::kBadSize: return "bad_size";
    case ProblemStatus::kMissingMatrix: return "missing_matrix";
    case ProblemStatus::kNonFinite: return "non_finite";
  }
  return "unknown";
}

const char* to_string(GaussSeidelStatus s) {
  switch (s) {
    case GaussSeidelStatus::kConverged: return "converged";
    case GaussSeidelStatus::kMaxSweeps: return "max_sweeps";
    case GaussSeidelStatus::kInvalidInput: return "invalid_input";
    case GaussSeidelStatus::kNumericalFailure: return "numerical_failure";
  }
  return "unknown";
}

ProblemStatus validate(const FrictionContactProblem& p) {
  const int m = p.contacts;
  if (m < 0) return ProblemStatus::kBadSize;
  const Eigen::Index n = 3 * static_cast<Eigen::Index>(m);
  if (p.q.size() != n || static_cast<int>(p.mu.size()) != m) return ProblemStatus::kBadSize;
  const bool has_dense = p.W_dense.size() > 0;
  const bool has_blocks = !p.W_blocks.empty();
  if (!has_dense && !has_blocks && m > 0) return ProblemStatus::kMissingMatrix;
  if (has_dense) {
    if (p.W_dense.rows() != n || p.W_dense.cols() != n) return ProblemStatus::kBadSize;
    if (!p.W_dense.allFinite()) return ProblemStatus::kNonFinite;
  }
  if (has_blocks) {
    const BlockSparseMatrix3& B = p.W_blocks;
    if (B.block_rows != m || static_cast<int>(B.row_start.size()) != m + 1) return ProblemStatus::kBadSize;
    if (B.row_start.front() != 0 || B.row_start.back() != static_cast<int>(B.blocks.size()) ||
        B.col.size() != B.blocks.size()) {
      return ProblemStatus::kBadSize;
    }
    for (int i = 0; i < m; ++i) {
      if (B.row_start[static_cast<std::size_t>(i)] > B.row_start[static_cast<std::size_t>(i) + 1]) {
        return ProblemStatus::kBadSize;
      }
    }
    for (std::size_t k = 0; k < B.blocks.size(); ++k) {
      if (B.col[k] < 0 || B.col[k] >= m) return ProblemStatus::kBadSize;
      if (!B.blocks[k].allFinite()) return ProblemStatus::kNonFinite;
    }
  }
  if (!p.q.allFinite()) return ProblemStatus::kNonFinite;
  for (double mu : p.mu) {
    if (!std::isfinite(mu) || mu < 0.0) return ProblemStatus::kNonFinite;
  }
  return ProblemStatus::kOk;
}

BlockSparseMatrix3 to_block_sparse(const Eigen::MatrixXd& dense) {
  BlockSparseMatrix3 B;
  const int m = static_cast<int>(dense.rows() / 3);
  B.block_rows = m;
  B.row_start.assign(static_cast<std::size_t>(m) + 1, 0);
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < m; ++j) {
      const Mat3 blk = dense.block<3, 3>(3 * i, 3 * j);
      if (i == j || !blk.isZero(0.0)) {
        B.col.push_back(j);
        B.blocks.push_back(blk);
      }
    }
    B.row_start[static_cast<std::size_t>(i) + 1] = static_cast<int>(B.blocks.size());
  }
  return B;
}

Eigen::MatrixXd to_dense(const BlockSparseMatrix3& B) {
  const Eigen::Index n = 3 * static_cast<Eigen::Index>(B.block_rows);
  Eigen::MatrixXd W = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < B.block_rows; ++i) {
    for (int k = B.row_start[static_cast<std::size_t>(i)]; k < B.row_start[static_cast<std::size_t>(i) + 1]; ++k) {
      W.block<3, 3>(3 * i, 3 * B.col[static_cast<std::size_t>(k)]) += B.blocks[static_cast<std::size_t>(k)];
    }
  }
  return W;
}

namespace {

void block_product_add(const BlockSparseMatrix3& B, const Eigen::VectorXd& r, Eigen::VectorXd& u) {
  for (int i = 0; i < B.block_rows; ++i) {
    Vec3 acc = u.segment<3>(3 * i);
    for (int k = B.row_start[static_cast<std::size_t>(i)]; k < B.row_start[static_cast<std::size_t>(i) + 1]; ++k) {
      acc.noalias() += B.blocks[static_cast<std::size_t>(k)] * r.segment<3>(3 * B.col[static_cast<std::size_t>(k)]);
    }
    u.segment<3>(3 * i) = acc;
  }
}

}  // namespace

void compute_velocity(const FrictionContactProblem& p, const Eigen::VectorXd& r, Eigen::VectorXd& u) {
  u = p.q;
  if (!p.W_blocks.empty()) {
    block_product_add(p.W_blocks, r, u);
  } else if (p.W_dense.size() > 0) {
    u.noalias() += p.W_dense * r;
  }
}

double fc3d_error_given_velocity(const FrictionContactProblem& p, const Eigen::VectorXd& r,
                                 const Eigen::VectorXd& u) {
  double sum = 0.0;
  for (int c = 0; c < p.contacts; ++c) {
    sum += local_coulomb_error_squared(r.segment<3>(3 * c), u.segment<3>(3 * c), p.mu[static_cast<std::size_t>(c)]);
  }
  double error = std::sqrt(sum);
  const double scale = std::max(p.q.norm(), std::max(r.norm(), u.norm()));
  if (scale > tol::kErrorNormFloor) error /= scale;
  return error;
}

double fc3d_error(const FrictionContactProblem& p, const Eigen::VectorXd& r, Eigen::VectorXd* u_out) {
  Eigen::VectorXd u;
  compute_velocity(p, r, u);
  const double e = fc3d_error_given_velocity(p, r, u);
  if (u_out) *u_out = std::move(u);
  return e;
}

GaussSeidelResult solve_gauss_seidel(const FrictionContactProblem& p, const GaussSeidelOptions& opt,
                                     Eigen::VectorXd& r, Eigen::VectorXd& u) {
  GaussSeidelResult res;
  res.problem_status = validate(p);
  if (res.problem_status != ProblemStatus::kOk || !(opt.tolerance >= 0.0) || opt.max_sweeps < 0 ||
      !(opt.relaxation > 0.0 && opt.relaxation < 2.0)) {
    res.status = GaussSeidelStatus::kInvalidInput;
    return res;
  }
  const int m = p.contacts;
  const Eigen::Index n = 3 * static_cast<Eigen::Index>(m);

  // Block-sparse rows (converted once from the dense form if that is all we have).
  BlockSparseMatrix3 converted;
  const BlockSparseMatrix3& B = p.W_blocks.empty() ? (converted = to_block_sparse(p.W_dense)) : p.W_blocks;

  // Block-column copy of W, contiguous per column, for the scatter u += W_:c delta.
  std::vector<int> col_start(static_cast<std::size_t>(m) + 1, 0);
  for (int c : B.col) ++col_start[static_cast<std::size_t>(c) + 1];
  for (int c = 0; c < m; ++c) col_start[static_cast<std::size_t>(c) + 1] += col_start[static_cast<std::size_t>(c)];
  std::vector<int> col_row(B.blocks.size());
  std::vector<Mat3> col_blocks(B.blocks.size());
  std::vector<LocalCoulombBlock> local(static_cast<std::size_t>(m));
  std::vector<char> has_diag(static_cast<std::size_t>(m), 0);
  {
    std::vector<int> fill(col_start.begin(), col_start.end() - 1);
    for (int i = 0; i < m; ++i) {
      for (int k = B.row_start[static_cast<std::size_t>(i)]; k < B.row_start[static_cast<std::size_t>(i) + 1]; ++k) {
        const int j = B.col[static_cast<std::size_t>(k)];
        const int slot = fill[static_cast<std::size_t>(j)]++;
        col_row[static_cast<std::size_t>(slot)] = i;
        col_blocks[static_cast<std::size_t>(slot)] = B.blocks[static_cast<std::size_t>(k)];
        if (i == j) {
          if (has_diag[static_cast<std::size_t>(i)]) {   // duplicate diagonal blocks: not a valid CSR here
            res.status = GaussSeidelStatus::kInvalidInput;
            res.problem_status = ProblemStatus::kBadSize;
            return res;
          }
          has_diag[static_cast<std::size_t>(i)] = 1;
          if (prepare_local_coulomb(B.blocks[static_cast<std::size_t>(k)], p.mu[static_cast<std::size_t>(i)],
                                    local[static_cast<std::size_t>(i)]) == LocalStatus::kInvalidInput) {
            res.status = GaussSeidelStatus::kInvalidInput;
            res.bad_block = i;
            return res;
          }
        }
      }
    }
  }
  for (int i = 0; i < m; ++i) {
    if (!has_diag[static_cast<std::size_t>(i)]) {
      res.status = GaussSeidelStatus::kInvalidInput;
      res.bad_block = i;
      return res;
    }
  }

  if (!opt.warm_start || r.size() != n || !r.allFinite()) r = Eigen::VectorXd::Zero(n);
  compute_velocity(p, r, u);
  res.error = fc3d_error_given_velocity(p, r, u);
  ++res.full_error_checks;
  if (res.error <= opt.tolerance) {
    res.status = GaussSeidelStatus::kConverged;
    return res;
  }

  // Per-contact slide root of the previous sweep: the local Newton starts there (2-4 steps instead of ~10).
  std::vector<double> sigma_hint(static_cast<std::size_t>(m), 0.0);
  const bool relax = opt.relaxation != 1.0;
  const double omega = opt.relaxation;
  res.status = GaussSeidelStatus::kMaxSweeps;
  for (int sweep = 0; sweep < opt.max_sweeps; ++sweep) {
    for (int c = 0; c < m; ++c) {
      const LocalCoulombBlock& blk = local[static_cast<std::size_t>(c)];
      const Vec3 r_old = r.segment<3>(3 * c);
      const Vec3 b = u.segment<3>(3 * c) - blk.W * r_old;   // q_c + sum_{j != c} W_cj r_j
      Vec3 r_new;
      const LocalStatus ls = solve_local_coulomb(blk, b, r_new, nullptr, &sigma_hint[static_cast<std::size_t>(c)]);
      if (ls == LocalStatus::kNotConverged) ++res.local_not_converged;
      if (ls == LocalStatus::kInvalidInput || !r_new.allFinite()) {
        res.status = GaussSeidelStatus::kNumericalFailure;
        res.sweeps = sweep + 1;
        res.error = fc3d_error(p, r, &u);
        return res;
      }
      if (relax) r_new = project_on_coulomb_cone(omega * r_new + (1.0 - omega) * r_old, blk.mu);
      const Vec3 delta = r_new - r_old;
      if (delta(0) != 0.0 || delta(1) != 0.0 || delta(2) != 0.0) {
        for (int k = col_start[static_cast<std::size_t>(c)]; k < col_start[static_cast<std::size_t>(c) + 1]; ++k) {
          u.segment<3>(3 * col_row[static_cast<std::size_t>(k)]).noalias() +=
              col_blocks[static_cast<std::size_t>(k)] * delta;
        }
        r.segment<3>(3 * c) = r_new;
      }
    }
    res.sweeps = sweep + 1;
    const double cheap = fc3d_error_given_velocity(p, r, u);
    if (!std::isfinite(cheap)) {
      res.status = GaussSeidelStatus::kNumericalFailure;
      res.error = fc3d_error(p, r, &u);
      return res;
    }
    if (cheap <= opt.tolerance || sweep + 1 == opt.max_sweeps) {
      // Confirm on u recomputed from scratch (this also clears the rounding drift of the updates).
      compute_velocity(p, r, u);
      ++res.full_error_checks;
      res.error = fc3d_error_given_velocity(p, r, u);
      if (res.error <= opt.tolerance) {
        res.status = GaussSeidelStatus::kConverged;
        return res;
      }
    }
  }
  return res;
}

}  // namespace crush
