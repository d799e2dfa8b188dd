#include "reference/siconos_fc3d.h"

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <vector>

#include <siconos/numerics/CSparseMatrix.h>
#include <siconos/numerics/FrictionContactProblem.h>
#include <siconos/numerics/Friction_cst.h>
#include <siconos/numerics/NonSmoothDrivers.h>
#include <siconos/numerics/NumericsMatrix.h>
#include <siconos/numerics/SolverOptions.h>
#include <siconos/numerics/SparseBlockMatrix.h>
#include <siconos/numerics/fc3d_compute_error.h>

namespace crush {

const char* to_string(SiconosSolver s) {
  switch (s) {
    case SiconosSolver::kNsgs: return "NSGS";
    case SiconosSolver::kNsnAc: return "NSN_AC";
    case SiconosSolver::kProx: return "PROX";
  }
  return "unknown";
}
const char* to_string(SiconosStorage s) { return s == SiconosStorage::kDense ? "dense" : "sparse_block"; }
const char* to_string(SiconosStatus s) {
  switch (s) {
    case SiconosStatus::kConverged: return "converged";
    case SiconosStatus::kNotConverged: return "not_converged";
    case SiconosStatus::kInvalidInput: return "invalid_input";
  }
  return "unknown";
}

namespace {

// Owns a Siconos FrictionContactProblem built from ours (q and mu are copies owned here; the matrix is
// Siconos-allocated and freed with NM_free).
class SiconosProblem {
 public:
  SiconosProblem(const FrictionContactProblem& p, SiconosStorage storage) : q_(p.q.data(), p.q.data() + p.q.size()),
                                                                           mu_(p.mu) {
    const int n = 3 * p.contacts;
    if (storage == SiconosStorage::kDense) {
      matrix_ = NM_create(NM_DENSE, n, n);
      const Eigen::MatrixXd dense = p.W_dense.size() > 0 ? p.W_dense : to_dense(p.W_blocks);
      std::memcpy(matrix_->matrix0, dense.data(), sizeof(double) * static_cast<std::size_t>(n) * static_cast<std::size_t>(n));
    } else {
      // Triplets of every entry of every block (column-major Eigen blocks), then CSparse CSC, then SBM.
      BlockSparseMatrix3 converted;
      const BlockSparseMatrix3& B = p.W_blocks.empty() ? (converted = to_block_sparse(p.W_dense)) : p.W_blocks;
      triplet_ = NM_create(NM_SPARSE, n, n);
      NM_triplet_alloc(triplet_, static_cast<CS_INT>(9 * B.blocks.size()));
      for (int i = 0; i < B.block_rows; ++i) {
        for (int k = B.row_start[static_cast<std::size_t>(i)]; k < B.row_start[static_cast<std::size_t>(i) + 1]; ++k) {
          const int j = B.col[static_cast<std::size_t>(k)];
          const Mat3& blk = B.blocks[static_cast<std::size_t>(k)];
          for (int c = 0; c < 3; ++c) {
            for (int a = 0; a < 3; ++a) {
              // A structural zero must still be stored so that the block exists in the SBM.
              CSparseMatrix_entry(NM_triplet(triplet_), 3 * i + a, 3 * j + c, blk(a, c));
            }
          }
        }
      }
      SparseBlockStructuredMatrix* sbm = SBM_new();
      if (SBM_from_csparse(3, NM_csc(triplet_), sbm) != 0) {
        SBM_clear(sbm);
        return;
      }
      matrix_ = NM_create_from_data(NM_SPARSE_BLOCK, n, n, sbm);
    }
    problem_ = frictionContactProblem_new_with_data(3, p.contacts, matrix_, q_.data(), mu_.data());
  }
  ~SiconosProblem() {
    if (problem_) {
      // frictionContactProblem_free would free q and mu (ours) and M: detach and free the shell only.
      problem_->M = nullptr;
      problem_->q = nullptr;
      problem_->mu = nullptr;
      frictionContactProblem_free(problem_);
    }
    if (matrix_) NM_free(matrix_);
    if (triplet_) NM_free(triplet_);
  }
  SiconosProblem(const SiconosProblem&) = delete;
  SiconosProblem& operator=(const SiconosProblem&) = delete;

  ::FrictionContactProblem* raw() { return problem_; }

 private:
  std::vector<double> q_;
  std::vector<double> mu_;
  NumericsMatrix* matrix_ = nullptr;
  NumericsMatrix* triplet_ = nullptr;
  ::FrictionContactProblem* problem_ = nullptr;
};

}  // namespace

SiconosResult solve_with_siconos(const FrictionContactProblem& problem, const SiconosOptions& opt,
                                 Eigen::VectorXd& r, Eigen::VectorXd& u) {
  SiconosResult res;
  if (validate(problem) != ProblemStatus::kOk || problem.contacts <= 0) return res;
  const Eigen::Index n = 3 * static_cast<Eigen::Index>(problem.contacts);
  const auto t0 = std::chrono::steady_clock::now();
  SiconosProblem sp(problem, opt.storage);
  if (!sp.raw()) return res;
  int id = SICONOS_FRICTION_3D_NSGS;
  if (opt.solver == SiconosSolver::kNsnAc) id = SICONOS_FRICTION_3D_NSN_AC;
  if (opt.solver == SiconosSolver::kProx) id = SICONOS_FRICTION_3D_PROX;
  SolverOptions* options = solver_options_create(id);
  options->iparam[SICONOS_IPARAM_MAX_ITER] = opt.max_iterations;
  options->dparam[SICONOS_DPARAM_TOL] = opt.tolerance;
  if (opt.full_error_evaluation && opt.solver == SiconosSolver::kNsgs) {
    options->iparam[SICONOS_FRICTION_3D_IPARAM_ERROR_EVALUATION] = SICONOS_FRICTION_3D_NSGS_ERROR_EVALUATION_FULL;
  }
  if (opt.solver == SiconosSolver::kProx) {
    if (options->numberOfInternalSolvers < 1 || !options->internalSolvers || !options->internalSolvers[0]) {
      solver_options_delete(options);
      return res;
    }
    options->internalSolvers[0]->iparam[SICONOS_IPARAM_MAX_ITER] = opt.prox_inner_max_iterations;
  }
  if (!opt.warm_start || r.size() != n) r = Eigen::VectorXd::Zero(n);
  u = Eigen::VectorXd::Zero(n);
  const auto t1 = std::chrono::steady_clock::now();
  res.info = fc3d_driver(sp.raw(), r.data(), u.data(), options);
  const auto t2 = std::chrono::steady_clock::now();
  res.iterations = options->iparam[SICONOS_IPARAM_ITER_DONE];
  res.reported_error = options->dparam[SICONOS_DPARAM_RESIDU];
  if (opt.solver == SiconosSolver::kProx) {
    res.inner_iterations = options->iparam[SICONOS_FRICTION_3D_PROXIMAL_IPARAM_CUMULATIVE_ITER_DONE];
  }
  res.setup_seconds = std::chrono::duration<double>(t1 - t0).count();
  res.seconds = std::chrono::duration<double>(t2 - t1).count();
  res.status = res.info == 0 ? SiconosStatus::kConverged : SiconosStatus::kNotConverged;
  solver_options_delete(options);
  return res;
}

double siconos_compute_error(const FrictionContactProblem& problem, const Eigen::VectorXd& r) {
  if (validate(problem) != ProblemStatus::kOk || problem.contacts <= 0 ||
      r.size() != 3 * static_cast<Eigen::Index>(problem.contacts)) {
    return -1.0;
  }
  SiconosProblem sp(problem, SiconosStorage::kDense);
  Eigen::VectorXd z = r;
  Eigen::VectorXd w = Eigen::VectorXd::Zero(z.size());
  double error = -1.0;
  fc3d_compute_error(sp.raw(), z.data(), w.data(), 0.0, nullptr, problem.q.norm(), &error);
  return error;
}

}  // namespace crush
