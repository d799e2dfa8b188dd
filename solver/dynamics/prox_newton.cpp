#include "solver/dynamics/prox_newton.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <Eigen/LU>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <Eigen/KLUSupport>
#include <Eigen/OrderingMethods>
#include <Eigen/SparseLU>

#include <amd.h>
#include <cholmod.h>
#include <umfpack.h>

#include "solver/dynamics/alart_curnier.h"
#include "solver/dynamics/anderson.h"
#include "solver/dynamics/blas_threads.h"
#include "solver/dynamics/delassus_operator.h"
#include "solver/dynamics/local_coulomb.h"

namespace crush {
namespace {

using SparseMat = Eigen::SparseMatrix<double>;
// SuiteSparse's KLU: on the CI bed's fragmented step (6130 contacts) 20 Newton iterations took 0.85 s
// against 2.49 s with Eigen's SparseLU (COLAMD) and 1.41 s with UMFPACK; 1.3x faster than SparseLU on the
// 170-335-contact packed-bed steps (data/fclib).
using SparseLUSolver = Eigen::KLU<SparseMat>;

// A compressed column-major matrix of b x b blocks on a fixed block pattern, whose values are written in
// place: column block j holds the row blocks rows[j] (sorted), so entry (a, c) of block (i, j) lives at
// base[j] + c * b * |rows[j]| + b * pos(i in rows[j]) + a.
class BlockPattern {
 public:
  void build(int block_cols, int b, std::vector<std::vector<int>> rows) {
    b_ = b;
    rows_ = std::move(rows);
    base_.assign(static_cast<std::size_t>(block_cols) + 1, 0);
    for (int j = 0; j < block_cols; ++j)
      base_[static_cast<std::size_t>(j) + 1] = base_[static_cast<std::size_t>(j)] + b * b * static_cast<int>(rows_[static_cast<std::size_t>(j)].size());
    const int n = b * block_cols;
    matrix_.resize(n, n);
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(static_cast<std::size_t>(base_.back()));
    for (int j = 0; j < block_cols; ++j)
      for (int i : rows_[static_cast<std::size_t>(j)])
        for (int c = 0; c < b; ++c)
          for (int a = 0; a < b; ++a) t.emplace_back(b * i + a, b * j + c, 0.0);
    matrix_.setFromTriplets(t.begin(), t.end());
    matrix_.makeCompressed();
  }
  // Offset of block (i, j) (i must be in rows[j]).
  int offset(int i, int j) const {
    const auto& r = rows_[static_cast<std::size_t>(j)];
    const int pos = static_cast<int>(std::lower_bound(r.begin(), r.end(), i) - r.begin());
    return base_[static_cast<std::size_t>(j)] + b_ * pos;
  }
  int column_stride(int j) const { return b_ * static_cast<int>(rows_[static_cast<std::size_t>(j)].size()); }
  template <class Block>
  void add(int offset, int stride, const Block& x) {
    double* v = matrix_.valuePtr() + offset;
    for (int c = 0; c < b_; ++c)
      for (int a = 0; a < b_; ++a) v[c * stride + a] += x(a, c);
  }
  void zero() { std::fill(matrix_.valuePtr(), matrix_.valuePtr() + matrix_.nonZeros(), 0.0); }
  SparseMat& matrix() { return matrix_; }

 private:
  int b_ = 1;
  std::vector<std::vector<int>> rows_;
  std::vector<int> base_;
  SparseMat matrix_;
};

// C = A + B alpha, inverted per contact (3x3); nonsingular for alpha > 0 (prox_newton.h).
bool invert_c(const AlartCurnierValue& v, double alpha, Mat3& c_inv) {
  const Mat3 c = v.A + alpha * v.B;
  bool ok = false;
  double det = 0.0;
  c.computeInverseAndDetWithCheck(c_inv, det, ok, 0.0);
  return ok && c_inv.allFinite();
}

// The block pattern of a 6n x 6n body system (bodies coupled by a contact share blocks), the offsets of
// each contact's four blocks (b0b0, b1b0, b0b1, b1b1) and of each body's diagonal block. BodySystem (the
// Alart-Curnier system with dr eliminated) and PrimalSystem (the augmented Lagrangian's Hessian) share it.
void build_body_pattern(const detail::BodyOperator& op, BlockPattern& pattern,
                        std::vector<std::array<int, 4>>& offsets, std::vector<int>& mass_offset) {
  const int nb = op.bodies();
  std::vector<std::vector<int>> rows(static_cast<std::size_t>(nb));
  for (int k = 0; k < nb; ++k) rows[static_cast<std::size_t>(k)].push_back(k);
  for (int c = 0; c < op.contacts(); ++c) {
    const auto& l = op.link(c);
    if (l.b1 >= 0) {
      rows[static_cast<std::size_t>(l.b0)].push_back(l.b1);
      rows[static_cast<std::size_t>(l.b1)].push_back(l.b0);
    }
  }
  for (auto& r : rows) {
    std::sort(r.begin(), r.end());
    r.erase(std::unique(r.begin(), r.end()), r.end());
  }
  pattern.build(nb, 6, std::move(rows));
  offsets.resize(static_cast<std::size_t>(op.contacts()));
  for (int c = 0; c < op.contacts(); ++c) {
    const auto& l = op.link(c);
    auto& o = offsets[static_cast<std::size_t>(c)];
    o[0] = pattern.offset(l.b0, l.b0);
    if (l.b1 >= 0) {
      o[1] = pattern.offset(l.b1, l.b0);
      o[2] = pattern.offset(l.b0, l.b1);
      o[3] = pattern.offset(l.b1, l.b1);
    }
  }
  mass_offset.resize(static_cast<std::size_t>(nb));
  for (int k = 0; k < nb; ++k) mass_offset[static_cast<std::size_t>(k)] = pattern.offset(k, k);
}

// Adds J_c^T g J_c (g: the contact's 3x3 coupling) to the four body blocks of contact c.
template <class Link>
void add_contact_blocks(const Link& l, const std::array<int, 4>& o, const Mat3& g, BlockPattern& pattern) {
  const Mat63 jg0 = l.J0.transpose() * g;
  pattern.add(o[0], pattern.column_stride(l.b0), (jg0 * l.J0).eval());
  if (l.b1 >= 0) {
    const Mat63 jg1 = l.J1.transpose() * g;
    pattern.add(o[1], pattern.column_stride(l.b0), (jg1 * l.J0).eval());
    pattern.add(o[2], pattern.column_stride(l.b1), (jg0 * l.J1).eval());
    pattern.add(o[3], pattern.column_stride(l.b1), (jg1 * l.J1).eval());
  }
}

// The flops of an LU (lu) or an LDL^T (!lu) of a matrix with the (symmetric) pattern of A in AMD's order,
// without pivoting, per row: AMD's own count (divisions and twice the multiply-subtract pairs). -1 when AMD
// fails.
double amd_flops_per_row(const SparseMat& A, bool lu) {
  const int n = static_cast<int>(A.rows());
  if (n == 0) return 0.0;
  std::vector<int> perm(static_cast<std::size_t>(n));
  double control[AMD_CONTROL], info[AMD_INFO];
  amd_defaults(control);
  if (amd_order(n, A.outerIndexPtr(), A.innerIndexPtr(), perm.data(), control, info) < AMD_OK) return -1.0;
  return (info[AMD_NDIV] + 2.0 * info[lu ? AMD_NMULTSUBS_LU : AMD_NMULTSUBS_LDL]) / n;
}

// SuiteSparse's UMFPACK (multifrontal: dense frontal matrices through the BLAS): the symbolic analysis once
// from the pattern alone (so that it does not depend on the first system's values), a numeric factorisation
// per Newton system, UMFPACK's defaults otherwise (its strategy, AMD order and threshold pivoting) but no
// iterative refinement in the solve, as KLU and SparseLU have none (the Newton direction needs no more), and
// the BLAS on one thread (blas_threads.h). A singular system counts as a failed factorisation. Its bits depend
// on the BLAS the system provides (reference or OpenBLAS, and OpenBLAS's kernel for the CPU), KLU's do not.
class UmfpackLu {
 public:
  UmfpackLu() {
    umfpack_di_defaults(control_);
    control_[UMFPACK_IRSTEP] = 0;
  }
  ~UmfpackLu() {
    if (numeric_) umfpack_di_free_numeric(&numeric_);
    if (symbolic_) umfpack_di_free_symbolic(&symbolic_);
  }
  UmfpackLu(const UmfpackLu&) = delete;
  UmfpackLu& operator=(const UmfpackLu&) = delete;

  bool analyze(const SparseMat& A) {
    detail::use_single_threaded_blas();   // blas_threads.h: why; only where UMFPACK is used
    const int n = static_cast<int>(A.rows());
    return umfpack_di_symbolic(n, n, A.outerIndexPtr(), A.innerIndexPtr(), nullptr, &symbolic_, control_, info_) ==
           UMFPACK_OK;
  }
  bool factorize(const SparseMat& A) {
    if (numeric_) umfpack_di_free_numeric(&numeric_);
    return umfpack_di_numeric(A.outerIndexPtr(), A.innerIndexPtr(), A.valuePtr(), symbolic_, &numeric_, control_,
                              info_) == UMFPACK_OK;
  }
  bool solve(const SparseMat& A, const Eigen::VectorXd& b, Eigen::VectorXd& x) {
    x.resize(b.size());
    return umfpack_di_solve(UMFPACK_A, A.outerIndexPtr(), A.innerIndexPtr(), A.valuePtr(), x.data(), b.data(),
                            numeric_, control_, info_) == UMFPACK_OK;
  }

 private:
  double control_[UMFPACK_CONTROL];
  double info_[UMFPACK_INFO];
  void* symbolic_ = nullptr;
  void* numeric_ = nullptr;
};

// SuiteSparse's CHOLMOD, supernodal LLT (dense supernodes through the BLAS) of a symmetric positive definite
// matrix given with both triangles (the lower one is read): the symbolic analysis once from the pattern, with
// CHOLMOD's default choice of ordering, a numeric factorisation per system, and the BLAS on one thread
// (blas_threads.h). A matrix that is not positive definite counts as a failed factorisation. Its C interface
// directly, as for UMFPACK (Eigen's wrapper is a matrix view that also draws a -Wnull-dereference from GCC 12).
class CholmodLlt {
 public:
  CholmodLlt() {
    cholmod_start(&common_);
    common_.supernodal = CHOLMOD_SUPERNODAL;
  }
  ~CholmodLlt() {
    if (factor_) cholmod_free_factor(&factor_, &common_);
    cholmod_finish(&common_);
  }
  CholmodLlt(const CholmodLlt&) = delete;
  CholmodLlt& operator=(const CholmodLlt&) = delete;

  bool analyze(SparseMat& A) {
    detail::use_single_threaded_blas();   // blas_threads.h: why; only where CHOLMOD is used
    cholmod_sparse view = view_of(A);
    factor_ = cholmod_analyze(&view, &common_);
    return factor_ != nullptr && common_.status == CHOLMOD_OK;
  }
  bool factorize(SparseMat& A) {
    cholmod_sparse view = view_of(A);
    return cholmod_factorize(&view, factor_, &common_) && common_.status == CHOLMOD_OK &&
           factor_->minor == factor_->n;
  }
  bool solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) {
    cholmod_dense rhs{};
    rhs.nrow = rhs.nzmax = rhs.d = static_cast<std::size_t>(b.size());
    rhs.ncol = 1;
    rhs.x = const_cast<double*>(b.data());   // read only
    rhs.xtype = CHOLMOD_REAL;
    rhs.dtype = CHOLMOD_DOUBLE;
    cholmod_dense* out = cholmod_solve(CHOLMOD_A, factor_, &rhs, &common_);
    if (!out) return false;
    x = Eigen::Map<const Eigen::VectorXd>(static_cast<const double*>(out->x), b.size());
    cholmod_free_dense(&out, &common_);
    return true;
  }

 private:
  static cholmod_sparse view_of(SparseMat& A) {
    cholmod_sparse v{};
    v.nrow = static_cast<std::size_t>(A.rows());
    v.ncol = static_cast<std::size_t>(A.cols());
    v.nzmax = static_cast<std::size_t>(A.nonZeros());
    v.p = A.outerIndexPtr();
    v.i = A.innerIndexPtr();
    v.x = A.valuePtr();
    v.stype = -1;   // symmetric, the lower triangle read
    v.itype = CHOLMOD_INT;
    v.xtype = CHOLMOD_REAL;
    v.dtype = CHOLMOD_DOUBLE;
    v.sorted = 1;
    v.packed = 1;
    return v;
  }
  cholmod_common common_{};
  cholmod_factor* factor_ = nullptr;
};

// ------------------------------------------------------------------ body form: a 6n x 6n system
// Factorised by KLU, by UMFPACK, or by Eigen's supernodal SparseLU (COLAMD order, partial pivoting; its dense
// kernels are Eigen's own, compiled for generic x86-64), chosen once per system by options.body_factorisation
// (kAuto: UMFPACK where AMD's flop count per row exceeds options.umfpack_flops_per_row, else KLU).
class BodySystem {
 public:
  // The options and result are those of the solve.
  BodySystem(const detail::BodyOperator& op, const FrictionSolverOptions& opt, FrictionSolverResult& res)
      : op_(op), choice_(opt.body_factorisation), umfpack_threshold_(opt.umfpack_flops_per_row), res_(res) {
    build_body_pattern(op, pattern_, offsets_, mass_offset_);
    c_inv_.resize(static_cast<std::size_t>(op.contacts()));
    b_.resize(static_cast<std::size_t>(op.contacts()));
  }

  bool factorize(const std::vector<AlartCurnierValue>& ac, const std::vector<double>& alpha) {
    pattern_.zero();
    for (int k = 0; k < op_.bodies(); ++k) pattern_.add(mass_offset_[static_cast<std::size_t>(k)], pattern_.column_stride(k), op_.mass(k));
    for (int c = 0; c < op_.contacts(); ++c) {
      const auto& v = ac[static_cast<std::size_t>(c)];
      Mat3& ci = c_inv_[static_cast<std::size_t>(c)];
      if (!invert_c(v, alpha[static_cast<std::size_t>(c)], ci)) return false;
      b_[static_cast<std::size_t>(c)] = v.B;
      if (v.regime == AlartCurnierCase::kSeparated) continue;   // B = 0: no coupling
      const Mat3 g = ci * v.B;
      add_contact_blocks(op_.link(c), offsets_[static_cast<std::size_t>(c)], g, pattern_);
    }
    if (!analyzed_) {
      kind_ = choice_;
      if (kind_ == BodyFactorisation::kAuto)
        kind_ = amd_flops_per_row(pattern_.matrix(), true) > umfpack_threshold_ ? BodyFactorisation::kUmfpack
                                                                            : BodyFactorisation::kKlu;
      if (kind_ == BodyFactorisation::kUmfpack) {
        if (!umf_.analyze(pattern_.matrix())) return false;
      } else if (kind_ == BodyFactorisation::kSupernodal) {
        slu_.analyzePattern(pattern_.matrix());
      } else {
        lu_.analyzePattern(pattern_.matrix());
      }
      analyzed_ = true;
    }
    switch (kind_) {
      case BodyFactorisation::kUmfpack:
        ++res_.umfpack_factorisations;
        return umf_.factorize(pattern_.matrix());
      case BodyFactorisation::kSupernodal:
        ++res_.supernodal_factorisations;
        slu_.factorize(pattern_.matrix());
        return slu_.info() == Eigen::Success;
      default:
        lu_.factorize(pattern_.matrix());
        return lu_.info() == Eigen::Success;
    }
  }

  bool solve(const Eigen::VectorXd& F, Eigen::VectorXd& dr, Eigen::VectorXd& du) {
    const int nb = op_.bodies(), m = op_.contacts();
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(6 * static_cast<Eigen::Index>(nb));
    for (int c = 0; c < m; ++c) {
      const auto& l = op_.link(c);
      const Vec3 y = c_inv_[static_cast<std::size_t>(c)] * F.segment<3>(3 * c);
      rhs.segment<6>(6 * l.b0).noalias() -= l.J0.transpose() * y;
      if (l.b1 >= 0) rhs.segment<6>(6 * l.b1).noalias() -= l.J1.transpose() * y;
    }
    Eigen::VectorXd dv;
    if (kind_ == BodyFactorisation::kUmfpack) {
      if (!umf_.solve(pattern_.matrix(), rhs, dv)) return false;
    } else if (kind_ == BodyFactorisation::kSupernodal) {
      dv = slu_.solve(rhs);
      if (slu_.info() != Eigen::Success) return false;
    } else {
      dv = lu_.solve(rhs);
      if (lu_.info() != Eigen::Success) return false;
    }
    if (!dv.allFinite()) return false;
    dr.resize(3 * static_cast<Eigen::Index>(m));
    du.resize(3 * static_cast<Eigen::Index>(m));
    for (int c = 0; c < m; ++c) {
      const auto& l = op_.link(c);
      Vec3 duc = l.J0 * dv.segment<6>(6 * l.b0);
      if (l.b1 >= 0) duc.noalias() += l.J1 * dv.segment<6>(6 * l.b1);
      du.segment<3>(3 * c) = duc;
      dr.segment<3>(3 * c) = c_inv_[static_cast<std::size_t>(c)] * (-F.segment<3>(3 * c) - b_[static_cast<std::size_t>(c)] * duc);
    }
    return dr.allFinite();
  }

 private:
  const detail::BodyOperator& op_;
  BlockPattern pattern_;
  std::vector<std::array<int, 4>> offsets_;
  std::vector<int> mass_offset_;
  std::vector<Mat3> c_inv_, b_;
  const BodyFactorisation choice_;
  const double umfpack_threshold_;
  FrictionSolverResult& res_;
  SparseLUSolver lu_;
  Eigen::SparseLU<SparseMat, Eigen::COLAMDOrdering<int>> slu_;
  UmfpackLu umf_;
  bool analyzed_ = false;
  BodyFactorisation kind_ = BodyFactorisation::kKlu;   // choice_ resolved at the first system (never kAuto)
};

// ------------------------------------------------------------------ local form: a 3m x 3m system
// Factorised with KLU's C interface directly (the same calls as Eigen's KLU wrapper: klu_analyze once,
// klu_factor, klu_solve, KLU's defaults), so that a Newton step after the first can reuse the previous
// pivot order: klu_refactor, which skips the pivot search and the symbolic work of each column (Capsules-
// i103-990: 86 of 88 factorisations, 1.65x faster per solve). A reused pivot order can be poor for the new
// values, so a solve through a refactorisation is accepted only when its normwise backward error
// |A dr + F|_inf / (|A|_inf |dr|_inf + |F|_inf) is at most FrictionSolverOptions::refactor_tolerance
// (1e-10; a stable factorisation gives ~1e-16); otherwise the matrix is factorised afresh with pivoting and
// solved again, which gives the very factors and direction of a solve without reuse. The directions differ
// from a fresh factorisation's by rounding only: on every local-form problem of the profile the Newton
// iteration counts were unchanged (errors at the end within 1e-5 relative).
class LocalSystem {
 public:
  // Pivot reuse at opt.refactor_tolerance, counted in res (refactorisations, refactor_rejections).
  LocalSystem(const detail::LocalOperator& op, const FrictionSolverOptions& opt, FrictionSolverResult& res)
      : op_(op), tolerance_(opt.refactor_tolerance), res_(res) {
    const BlockSparseMatrix3& B = op.rows();
    const int m = B.block_rows;
    std::vector<std::vector<int>> rows(static_cast<std::size_t>(m));
    for (int i = 0; i < m; ++i)
      for (int k = B.row_start[static_cast<std::size_t>(i)]; k < B.row_start[static_cast<std::size_t>(i) + 1]; ++k)
        rows[static_cast<std::size_t>(B.col[static_cast<std::size_t>(k)])].push_back(i);
    for (auto& r : rows) {
      std::sort(r.begin(), r.end());
      r.erase(std::unique(r.begin(), r.end()), r.end());
    }
    pattern_.build(m, 3, std::move(rows));
    offsets_.resize(B.blocks.size());
    for (int i = 0; i < m; ++i)
      for (int k = B.row_start[static_cast<std::size_t>(i)]; k < B.row_start[static_cast<std::size_t>(i) + 1]; ++k)
        offsets_[static_cast<std::size_t>(k)] = pattern_.offset(i, B.col[static_cast<std::size_t>(k)]);
    klu_defaults(&common_);
  }
  ~LocalSystem() {
    if (numeric_) klu_free_numeric(&numeric_, &common_);
    if (symbolic_) klu_free_symbolic(&symbolic_, &common_);
  }
  LocalSystem(const LocalSystem&) = delete;
  LocalSystem& operator=(const LocalSystem&) = delete;

  bool factorize(const std::vector<AlartCurnierValue>& ac, const std::vector<double>& alpha) {
    const BlockSparseMatrix3& B = op_.rows();
    pattern_.zero();
    for (int i = 0; i < B.block_rows; ++i) {
      const auto& v = ac[static_cast<std::size_t>(i)];
      for (int k = B.row_start[static_cast<std::size_t>(i)]; k < B.row_start[static_cast<std::size_t>(i) + 1]; ++k) {
        const int j = B.col[static_cast<std::size_t>(k)];
        Mat3 x = v.B * B.blocks[static_cast<std::size_t>(k)];
        if (j == i) x += v.A + alpha[static_cast<std::size_t>(i)] * v.B;
        pattern_.add(offsets_[static_cast<std::size_t>(k)], pattern_.column_stride(j), x);
      }
    }
    SparseMat& A = pattern_.matrix();
    if (!symbolic_) {
      symbolic_ = klu_analyze(static_cast<int>(A.rows()), A.outerIndexPtr(), A.innerIndexPtr(), &common_);
      if (!symbolic_) return false;
    }
    refactored_ = false;
    if (numeric_ && tolerance_ >= 0.0) {
      refactored_ = klu_refactor(A.outerIndexPtr(), A.innerIndexPtr(), A.valuePtr(), symbolic_, numeric_, &common_);
      if (!refactored_) ++res_.refactor_rejections;
    }
    return refactored_ || fresh_factorisation();
  }

  bool solve(const Eigen::VectorXd& F, Eigen::VectorXd& dr, Eigen::VectorXd& du) {
    bool ok = solve_with_factors(F, dr);
    if (refactored_ && !(ok && accurate(F, dr))) {
      ++res_.refactor_rejections;
      ok = fresh_factorisation() && solve_with_factors(F, dr);
    } else if (refactored_) {
      ++res_.refactorisations;
    }
    if (!ok) return false;
    op_.product(dr, du);
    return true;
  }

 private:
  bool fresh_factorisation() {
    SparseMat& A = pattern_.matrix();
    refactored_ = false;
    if (numeric_) klu_free_numeric(&numeric_, &common_);
    numeric_ = klu_factor(A.outerIndexPtr(), A.innerIndexPtr(), A.valuePtr(), symbolic_, &common_);
    return numeric_ != nullptr;
  }
  bool solve_with_factors(const Eigen::VectorXd& F, Eigen::VectorXd& dr) {
    dr = -F;
    return klu_solve(symbolic_, numeric_, static_cast<int>(dr.size()), 1, dr.data(), &common_) && dr.allFinite();
  }
  bool accurate(const Eigen::VectorXd& F, const Eigen::VectorXd& dr) {
    const SparseMat& A = pattern_.matrix();
    residual_ = F;
    residual_.noalias() += A * dr;
    row_sum_.setZero(A.rows());
    for (int j = 0; j < A.outerSize(); ++j)
      for (SparseMat::InnerIterator it(A, j); it; ++it) row_sum_(it.row()) += std::fabs(it.value());
    const double scale = row_sum_.maxCoeff() * dr.lpNorm<Eigen::Infinity>() + F.lpNorm<Eigen::Infinity>();
    return residual_.lpNorm<Eigen::Infinity>() <= tolerance_ * scale;
  }

  const detail::LocalOperator& op_;
  const double tolerance_;         // FrictionSolverOptions::refactor_tolerance (< 0: never reuse)
  FrictionSolverResult& res_;
  BlockPattern pattern_;
  std::vector<int> offsets_;
  klu_common common_{};
  klu_symbolic* symbolic_ = nullptr;
  klu_numeric* numeric_ = nullptr;
  bool refactored_ = false;        // the current factors reuse an earlier pivot order
  Eigen::VectorXd residual_, row_sum_;
};

FrictionSolveStatus from_gs(GaussSeidelStatus s) {
  switch (s) {
    case GaussSeidelStatus::kConverged: return FrictionSolveStatus::kConverged;
    case GaussSeidelStatus::kMaxSweeps: return FrictionSolveStatus::kMaxSweeps;
    case GaussSeidelStatus::kInvalidInput: return FrictionSolveStatus::kInvalidInput;
    case GaussSeidelStatus::kNumericalFailure: return FrictionSolveStatus::kNumericalFailure;
  }
  return FrictionSolveStatus::kNumericalFailure;
}

// |F|^2 at (r, u + Lambda (r - rk)), and F itself.
double merit(const Eigen::VectorXd& r, const Eigen::VectorXd& u, const Eigen::VectorXd& rk,
             const std::vector<double>& alpha, const std::vector<double>& rho, const std::vector<double>& mu,
             Eigen::VectorXd& F) {
  const int m = static_cast<int>(mu.size());
  F.resize(3 * static_cast<Eigen::Index>(m));
  double sum = 0.0;
  for (int c = 0; c < m; ++c) {
    const Vec3 rc = r.segment<3>(3 * c);
    const Vec3 uc = u.segment<3>(3 * c) + alpha[static_cast<std::size_t>(c)] * (rc - rk.segment<3>(3 * c));
    const Vec3 f = alart_curnier_phi(rc, uc, mu[static_cast<std::size_t>(c)], rho[static_cast<std::size_t>(c)],
                                     rho[static_cast<std::size_t>(c)]);
    F.segment<3>(3 * c) = f;
    sum += f.squaredNorm();
  }
  return sum;
}

// The state shared by the phases of one solve: the best iterate seen (the errors of the iterates are not
// monotone, so an answer at a cap is the best one), and the exact error of the current r.
template <class Op>
struct Solve {
  const FrictionContactProblem& p;
  const FrictionSolverOptions& opt;
  Op& op;
  Eigen::VectorXd& r;
  Eigen::VectorXd& u;
  FrictionSolverResult& res;
  double best_error = std::numeric_limits<double>::infinity();
  Eigen::VectorXd best_r;

  Solve(const FrictionContactProblem& problem, const FrictionSolverOptions& options, Op& o, Eigen::VectorXd& rr,
        Eigen::VectorXd& uu, FrictionSolverResult& result)
      : p(problem), opt(options), op(o), r(rr), u(uu), res(result) {}

  // r changed: recompute u = W r + q and the error, remember the best. False when the error is not finite.
  bool evaluate() {
    op.begin(p.q, r, u);
    res.error = fc3d_error_given_velocity(p, r, u);
    if (!std::isfinite(res.error)) return false;
    if (res.error < best_error) {
      best_error = res.error;
      best_r = r;
    }
    return true;
  }
  bool converged() const { return res.error <= opt.tolerance; }
  bool budget_left() const { return res.newton_iterations < opt.max_newton_iterations; }
  // Ends the solve with `status`, returning the best iterate.
  FrictionSolverResult finish(FrictionSolveStatus status) {
    res.status = status;
    if (best_error < res.error) {
      r = best_r;
      op.begin(p.q, r, u);
      res.error = fc3d_error_given_velocity(p, r, u);
    }
    return res;
  }
};

// The shared warm-up: Gauss-Seidel sweeps to opt.warmup_tolerance or opt.warmup_sweeps. False when the
// result is final (converged, or a failure: res.status says which).
template <class Op>
bool warm_up(Solve<Op>& S) {
  const FrictionContactProblem& p = S.p;
  const int m = p.contacts;
  const Eigen::Index n = 3 * static_cast<Eigen::Index>(m);
  std::vector<LocalCoulombBlock> local;
  const int bad = detail::prepare_blocks(S.op, p.mu, local);
  if (bad >= 0) {
    S.res.status = FrictionSolveStatus::kInvalidInput;
    S.res.bad_block = bad;
    return false;
  }
  if (!S.opt.warm_start || S.r.size() != n || !S.r.allFinite()) S.r = Eigen::VectorXd::Zero(n);
  std::vector<double> sigma_hint(static_cast<std::size_t>(m), 0.0);
  GaussSeidelOptions gs;
  gs.tolerance = std::max(S.opt.tolerance, S.opt.warmup_tolerance);
  gs.max_sweeps = S.opt.warmup_sweeps;
  gs.relaxation = S.opt.relaxation;
  gs.order = S.opt.order;
  gs.threads = S.opt.threads;
  const GaussSeidelResult warm = detail::gauss_seidel(p, gs, S.op, local, sigma_hint, S.r, S.u);
  S.res.sweeps = warm.sweeps;
  S.res.local_not_converged = warm.local_not_converged;
  if (warm.status == GaussSeidelStatus::kNumericalFailure || warm.status == GaussSeidelStatus::kInvalidInput) {
    S.res.status = from_gs(warm.status);
    S.res.error = warm.error;
    return false;
  }
  if (!S.evaluate()) {
    S.res.status = FrictionSolveStatus::kNumericalFailure;
    return false;
  }
  if (S.converged()) {
    S.res.status = FrictionSolveStatus::kConverged;
    return false;
  }
  return true;
}

// ------------------------------------------------------------------ Alart-Curnier proximal steps
// Returns when converged (true), or on a stop: the Newton cap, a failed factorisation (res.status set), or
// after `stall_budget` stalls (< 0: none; at alpha = kAlphaMax the solve is stalled for good).
enum class PhaseEnd : std::uint8_t { kConverged, kBudget, kStalled, kFailed };

template <class Op, class System>
PhaseEnd alart_curnier_phase(Solve<Op>& S, int stall_budget) {
  namespace pt = prox_newton_tol;
  const FrictionContactProblem& p = S.p;
  FrictionSolverResult& res = S.res;
  Eigen::VectorXd& r = S.r;
  Eigen::VectorXd& u = S.u;
  const int m = p.contacts;
  std::vector<double> rho(static_cast<std::size_t>(m)), w(static_cast<std::size_t>(m)), alpha(static_cast<std::size_t>(m));
  for (int c = 0; c < m; ++c) {
    w[static_cast<std::size_t>(c)] = S.op.diagonal(c)(0, 0);
    rho[static_cast<std::size_t>(c)] = 1.0 / w[static_cast<std::size_t>(c)];
  }
  System sys(S.op, S.opt, S.res);
  std::vector<AlartCurnierValue> ac(static_cast<std::size_t>(m));
  Eigen::VectorXd rk, F, Ft, dr, du, rt, ut;
  double a = pt::kAlphaStart;
  int stalls = 0;
  while (S.budget_left()) {
    ++res.prox_iterations;
    rk = r;
    for (int c = 0; c < m; ++c) alpha[static_cast<std::size_t>(c)] = a * w[static_cast<std::size_t>(c)];
    double theta = merit(r, u, rk, alpha, rho, p.mu, F);
    const double theta0 = theta;
    bool stalled = false;
    int inner_steps = 0;
    int slow = 0;
    for (int inner = 0; inner < pt::kMaxInner && S.budget_left(); ++inner) {
      if (theta <= pt::kInnerReduction * pt::kInnerReduction * theta0 || theta == 0.0) break;
      for (int c = 0; c < m; ++c) {
        const Vec3 rc = r.segment<3>(3 * c);
        const Vec3 uc = u.segment<3>(3 * c) + alpha[static_cast<std::size_t>(c)] * (rc - rk.segment<3>(3 * c));
        ac[static_cast<std::size_t>(c)] = alart_curnier(rc, uc, p.mu[static_cast<std::size_t>(c)],
                                                        rho[static_cast<std::size_t>(c)], rho[static_cast<std::size_t>(c)]);
      }
      ++res.newton_iterations;
      ++inner_steps;
      ++res.factorisations;
      if (!sys.factorize(ac, alpha) || !sys.solve(F, dr, du)) {
        ++res.factorisation_failures;
        res.status = FrictionSolveStatus::kFactorisationFailed;
        return PhaseEnd::kFailed;
      }
      // Armijo backtracking on |F|^2 / 2 (the Newton direction has directional derivative -|F|^2).
      double t = 1.0;
      bool accepted = false;
      const double theta_before = theta;
      for (int h = 0; h <= pt::kMaxHalvings; ++h, t *= 0.5) {
        rt = r + t * dr;
        ut = u + t * du;
        const double th = merit(rt, ut, rk, alpha, rho, p.mu, Ft);
        if (std::isfinite(th) && th <= (1.0 - 2.0 * pt::kArmijo * t) * theta) {
          r.swap(rt);
          u.swap(ut);
          F.swap(Ft);
          theta = th;
          accepted = true;
          break;
        }
      }
      if (!accepted) {
        stalled = true;
        break;
      }
      // Slow progress (the semismooth Newton wandering between active sets): stop, regularise more.
      slow = theta > pt::kSlowReduction * theta_before ? slow + 1 : 0;
      if (slow >= pt::kSlowSteps) {
        stalled = true;
        break;
      }
    }
    // The iterate may lie outside the cones by the solve's error: project it, then the exact error decides.
    for (int c = 0; c < m; ++c) r.segment<3>(3 * c) = project_on_coulomb_cone(r.segment<3>(3 * c), p.mu[static_cast<std::size_t>(c)]);
    if (!S.evaluate()) {
      res.status = FrictionSolveStatus::kNumericalFailure;
      return PhaseEnd::kFailed;
    }
    if (S.opt.trace) S.opt.trace->push_back({res.prox_iterations, a, res.newton_iterations, res.error, stalled});
    if (S.converged()) return PhaseEnd::kConverged;
    if (stalled) {
      ++res.line_search_failures;
      ++stalls;
      if (a >= pt::kAlphaMax) {
        res.status = FrictionSolveStatus::kLineSearchStalled;
        return PhaseEnd::kStalled;
      }
      if (stall_budget >= 0 && stalls > stall_budget) return PhaseEnd::kStalled;
      a = std::min(pt::kAlphaMax, 10.0 * a);
    } else if (inner_steps <= pt::kEasyInner) {
      // The regularised problem was easy: regularise less (faster proximal contraction).
      a = std::max(pt::kAlphaMin, pt::kAlphaShrink * a);
    }
  }
  return PhaseEnd::kBudget;
}

// ------------------------------------------------------------------ body form: augmented Lagrangian in v
// For the body form the proximal step is taken as the method of multipliers on the primal problem in the
// body velocity changes dv (prox_newton.h): with s_c = mu_c |u_T,c| (De Saxce's term) held fixed, the step
// minimises the convex, once differentiable augmented Lagrangian
//   L(dv) = dv^T M dv / 2 + sum_c ( |P_K(lambda_c - rho_c y_c)|^2 - |lambda_c|^2 ) / (2 rho_c),
//   y_c = J_c dv + q_c + s_c e_N,   rho_c = 1 / alpha_c,
// by Newton's method with the generalized Hessian M + sum_c rho_c J_c^T D_c J_c (D_c = dP_K, symmetric,
// eigenvalues in [0, 1]: the matrix is positive definite however redundant the contacts) and an Armijo
// line search on L itself, which always finds descent; then lambda_c <- P_K(lambda_c - rho_c y_c) and s is
// refreshed. At a fixed point lambda and dv solve the original problem (lambda = r).
//
// H is factorised by Eigen's SimplicialLDLT or by CHOLMOD's supernodal LLT (CholmodLlt), chosen once per system
// by options.primal_factorisation (kAuto: CHOLMOD where AMD's flop count of the LDL^T per row exceeds
// options.cholmod_flops_per_row). CHOLMOD's bits depend on the BLAS, as UMFPACK's do.
class PrimalSystem {
 public:
  PrimalSystem(const detail::BodyOperator& op, const FrictionSolverOptions& opt, FrictionSolverResult& res)
      : op_(op), choice_(opt.primal_factorisation), cholmod_threshold_(opt.cholmod_flops_per_row), res_(res) {
    build_body_pattern(op, pattern_, offsets_, mass_offset_);
  }

  // H = M + sum_c rho_c J_c^T D_c J_c, factorised.
  bool factorize(const std::vector<Mat3>& D, const std::vector<double>& rho) {
    pattern_.zero();
    for (int k = 0; k < op_.bodies(); ++k)
      pattern_.add(mass_offset_[static_cast<std::size_t>(k)], pattern_.column_stride(k), op_.mass(k));
    for (int c = 0; c < op_.contacts(); ++c) {
      const Mat3& d = D[static_cast<std::size_t>(c)];
      if (d(0, 0) == 0.0 && d(1, 1) == 0.0 && d(2, 2) == 0.0) continue;   // polar cone: no coupling
      const Mat3 g = rho[static_cast<std::size_t>(c)] * d;
      add_contact_blocks(op_.link(c), offsets_[static_cast<std::size_t>(c)], g, pattern_);
    }
    if (!analyzed_) {
      cholmod_ = choice_ == PrimalFactorisation::kSupernodal ||
                 (choice_ == PrimalFactorisation::kAuto && amd_flops_per_row(pattern_.matrix(), false) > cholmod_threshold_);
      if (cholmod_) {
        if (!chol_.analyze(pattern_.matrix())) return false;
      } else {
        ldlt_.analyzePattern(pattern_.matrix());
      }
      analyzed_ = true;
    }
    if (cholmod_) {
      ++res_.cholmod_factorisations;
      return chol_.factorize(pattern_.matrix());
    }
    ldlt_.factorize(pattern_.matrix());
    return ldlt_.info() == Eigen::Success;
  }

  bool solve(const Eigen::VectorXd& rhs, Eigen::VectorXd& x) {
    if (cholmod_) {
      return chol_.solve(rhs, x) && x.allFinite();
    }
    x = ldlt_.solve(rhs);
    return ldlt_.info() == Eigen::Success && x.allFinite();
  }

 private:
  const detail::BodyOperator& op_;
  BlockPattern pattern_;
  std::vector<std::array<int, 4>> offsets_;
  std::vector<int> mass_offset_;
  const PrimalFactorisation choice_;
  const double cholmod_threshold_;
  FrictionSolverResult& res_;
  Eigen::SimplicialLDLT<SparseMat, Eigen::Lower> ldlt_;
  CholmodLlt chol_;
  bool analyzed_ = false;
  bool cholmod_ = false;   // choice_ resolved at the first system
};

// `stagnation_steps` >= 0: the phase also ends (kStalled) after that many proximal steps without a new best
// error below kStagnationGain times the best at the phase's last improvement (< 0: only at the cap).
template <class Op>
PhaseEnd augmented_lagrangian_phase(Solve<Op>& S, int stagnation_steps) {
  namespace pt = prox_newton_tol;
  const FrictionContactProblem& p = S.p;
  FrictionSolverResult& res = S.res;
  detail::BodyOperator& op = S.op;
  Eigen::VectorXd& r = S.r;
  Eigen::VectorXd& u = S.u;
  const int m = p.contacts, nb = op.bodies();
  const Eigen::Index nv = 6 * static_cast<Eigen::Index>(nb);
  std::vector<double> w(static_cast<std::size_t>(m)), rho(static_cast<std::size_t>(m)), s(static_cast<std::size_t>(m));
  for (int c = 0; c < m; ++c) w[static_cast<std::size_t>(c)] = op.diagonal(c)(0, 0);
  // Start from r: lambda = r, dv = M^-1 H^T r (op.begin of S.evaluate computed it), s from u.
  Eigen::VectorXd dv(nv), lambda = r, d, g(nv), mg(nv);
  for (int k = 0; k < nb; ++k) dv.segment<6>(6 * k) = op.body_velocity()[static_cast<std::size_t>(k)];
  auto refresh_s = [&](const Eigen::VectorXd& uu) {
    for (int c = 0; c < m; ++c)
      s[static_cast<std::size_t>(c)] = p.mu[static_cast<std::size_t>(c)] * std::hypot(uu(3 * c + 1), uu(3 * c + 2));
  };
  refresh_s(u);
  PrimalSystem sys(op, S.opt, res);
  std::vector<Mat3> D(static_cast<std::size_t>(m));
  const Eigen::Index n3 = 3 * static_cast<Eigen::Index>(m);
  Eigen::VectorXd y(n3), jd(n3), pk(n3), vt, yt, pt_(n3);
  // y_c = J_c dv + q_c (+ s_c e_N).
  auto velocities = [&](const Eigen::VectorXd& v, Eigen::VectorXd& out, bool with_s) {
    for (int c = 0; c < m; ++c) {
      const auto& l = op.link(c);
      Vec3 yc = p.q.segment<3>(3 * c) + l.J0 * v.segment<6>(6 * l.b0);
      if (l.b1 >= 0) yc.noalias() += l.J1 * v.segment<6>(6 * l.b1);
      if (with_s) yc(0) += s[static_cast<std::size_t>(c)];
      out.segment<3>(3 * c) = yc;
    }
  };
  auto mass_product = [&](const Eigen::VectorXd& v) {
    Eigen::VectorXd out(nv);
    for (int k = 0; k < nb; ++k) out.segment<6>(6 * k) = op.mass(k) * v.segment<6>(6 * k);
    return out;
  };
  // L at (v, y); the projections go to proj (and their Jacobians to D when asked).
  auto lagrangian = [&](const Eigen::VectorXd& v, const Eigen::VectorXd& yy, Eigen::VectorXd& proj, bool jac) {
    double sum = 0.5 * v.dot(mass_product(v));
    for (int c = 0; c < m; ++c) {
      const double rc = rho[static_cast<std::size_t>(c)];
      const Vec3 x = lambda.segment<3>(3 * c) - rc * yy.segment<3>(3 * c);
      const Vec3 pc = jac ? project_on_coulomb_cone(x, p.mu[static_cast<std::size_t>(c)], D[static_cast<std::size_t>(c)])
                          : project_on_coulomb_cone(x, p.mu[static_cast<std::size_t>(c)]);
      proj.segment<3>(3 * c) = pc;
      sum += (pc.squaredNorm() - lambda.segment<3>(3 * c).squaredNorm()) / (2.0 * rc);
    }
    return sum;
  };
  // |J M^-1 g|: the contact velocity error of a momentum residual g.
  auto velocity_error_norm = [&](const Eigen::VectorXd& gg) {
    for (int k = 0; k < nb; ++k) mg.segment<6>(6 * k) = op.inverse_mass(k) * gg.segment<6>(6 * k);
    double sum = 0.0;
    for (int c = 0; c < m; ++c) {
      const auto& l = op.link(c);
      Vec3 e = l.J0 * mg.segment<6>(6 * l.b0);
      if (l.b1 >= 0) e.noalias() += l.J1 * mg.segment<6>(6 * l.b1);
      sum += e.squaredNorm();
    }
    return std::sqrt(sum);
  };
  double a = std::clamp(pt::kSigma * res.error, pt::kPrimalAlphaMin, pt::kAlphaMax);
  double last_error = res.error;
  // Anderson acceleration of the outer map (lambda, s) -> (P_K(lambda - rho y), mu |y_T|): x packs the
  // multipliers (3m) and De Saxce's terms (m). The map depends on the penalty, so a change of it resets.
  detail::AndersonAcceleration anderson(S.opt.anderson_memory);
  const Eigen::Index nx = 4 * static_cast<Eigen::Index>(m);
  Eigen::VectorXd x_k, g_k, x_next;
  double anderson_penalty = -1.0;
  auto pack = [&](Eigen::VectorXd& x) {
    x.resize(nx);
    x.head(n3) = lambda;
    for (int c = 0; c < m; ++c) x(n3 + c) = s[static_cast<std::size_t>(c)];
  };
  double mark = S.best_error;
  int since_mark = 0;
  while (S.budget_left()) {
    ++res.prox_iterations;
    if (stagnation_steps >= 0) {
      if (S.best_error < prox_newton_tol::kStagnationGain * mark) {
        mark = S.best_error;
        since_mark = 0;
      } else if (++since_mark > stagnation_steps) {
        return PhaseEnd::kStalled;
      }
    }
    if (anderson.memory() > 0) pack(x_k);
    for (int c = 0; c < m; ++c) rho[static_cast<std::size_t>(c)] = 1.0 / (a * w[static_cast<std::size_t>(c)]);
    velocities(dv, y, true);
    double L = lagrangian(dv, y, pk, true);
    int inner_steps = 0;
    const double scale = std::max(p.q.norm(), std::max(r.norm(), u.norm()));
    for (int inner = 0; inner < pt::kPrimalMaxInner && S.budget_left(); ++inner) {
      // g = M dv - H^T P_K(lambda - rho y)
      g = mass_product(dv);
      for (int c = 0; c < m; ++c) {
        const auto& l = op.link(c);
        const Vec3 pc = pk.segment<3>(3 * c);
        g.segment<6>(6 * l.b0).noalias() -= l.J0.transpose() * pc;
        if (l.b1 >= 0) g.segment<6>(6 * l.b1).noalias() -= l.J1.transpose() * pc;
      }
      // Stop when the velocity error the residual leaves, J M^-1 g, is small against the error measure's
      // scale: ten times below the current error (early steps need no precise inner solve) and never
      // below a tenth of the tolerance.
      const double inner_target = pt::kInnerFraction * std::max(S.opt.tolerance, res.error) * scale;
      if (velocity_error_norm(g) <= inner_target) break;
      ++res.newton_iterations;
      ++inner_steps;
      ++res.factorisations;
      if (!sys.factorize(D, rho) || !sys.solve(-g, d)) {
        ++res.factorisation_failures;
        res.status = FrictionSolveStatus::kFactorisationFailed;
        return PhaseEnd::kFailed;
      }
      for (int c = 0; c < m; ++c) {
        const auto& l = op.link(c);
        Vec3 jc = l.J0 * d.segment<6>(6 * l.b0);
        if (l.b1 >= 0) jc.noalias() += l.J1 * d.segment<6>(6 * l.b1);
        jd.segment<3>(3 * c) = jc;
      }
      const double slope = g.dot(d);   // < 0: the Hessian is positive definite
      double t = 1.0;
      bool accepted = false;
      for (int h = 0; h <= pt::kMaxHalvings; ++h, t *= 0.5) {
        vt = dv + t * d;
        yt = y + t * jd;
        const double Lt = lagrangian(vt, yt, pt_, false);
        if (std::isfinite(Lt) && Lt <= L + pt::kArmijo * t * slope) {
          dv.swap(vt);
          y.swap(yt);
          L = lagrangian(dv, y, pk, true);
          accepted = true;
          break;
        }
      }
      if (!accepted) {
        ++res.line_search_failures;   // no decrease left at rounding level: the step is as good as it gets
        break;
      }
    }
    // Multiplier update (lambda = r) and De Saxce's term.
    lambda = pk;
    r = lambda;
    if (!S.evaluate()) {
      res.status = FrictionSolveStatus::kNumericalFailure;
      return PhaseEnd::kFailed;
    }
    if (S.opt.trace) S.opt.trace->push_back({res.prox_iterations, a, res.newton_iterations, res.error, inner_steps > pt::kEasyInner});
    if (S.converged()) return PhaseEnd::kConverged;
    velocities(dv, y, false);
    refresh_s(y);
    if (anderson.memory() > 0) {
      if (a != anderson_penalty) {
        anderson.reset();
        anderson_penalty = a;
      }
      pack(g_k);
      if (anderson.propose(x_k, g_k, x_next)) {
        // Take the extrapolation (projected on the cones, s >= 0) only when it lowers the error.
        const double plain_error = res.error;
        const Eigen::VectorXd lambda_plain = lambda;
        const std::vector<double> s_plain = s;
        for (int c = 0; c < m; ++c) {
          lambda.segment<3>(3 * c) = project_on_coulomb_cone(x_next.segment<3>(3 * c), p.mu[static_cast<std::size_t>(c)]);
          s[static_cast<std::size_t>(c)] = std::max(0.0, x_next(n3 + c));
        }
        r = lambda;
        if (!S.evaluate()) {
          res.status = FrictionSolveStatus::kNumericalFailure;
          return PhaseEnd::kFailed;
        }
        if (res.error < plain_error) {
          ++res.anderson_steps;
          if (S.converged()) return PhaseEnd::kConverged;
        } else {
          ++res.anderson_rejections;
          lambda = lambda_plain;
          s = s_plain;
          r = lambda;
          if (!S.evaluate()) {
            res.status = FrictionSolveStatus::kNumericalFailure;
            return PhaseEnd::kFailed;
          }
          anderson.reset();
        }
      }
    }
    if (res.error > pt::kErrorGrowth * last_error) {
      a = std::min(pt::kAlphaMax, a / pt::kAlphaShrink);   // regularised too little: back off
    } else if (inner_steps <= pt::kEasyInner) {
      a = std::max(pt::kPrimalAlphaMin, pt::kAlphaShrink * a);
    }
    last_error = res.error;
  }
  return PhaseEnd::kBudget;
}

FrictionSolveStatus status_of(PhaseEnd e, const FrictionSolverResult& res) {
  switch (e) {
    case PhaseEnd::kConverged: return FrictionSolveStatus::kConverged;
    case PhaseEnd::kBudget: return FrictionSolveStatus::kMaxNewtonIterations;
    case PhaseEnd::kStalled: return FrictionSolveStatus::kLineSearchStalled;
    case PhaseEnd::kFailed: return res.status;
  }
  return res.status;
}

}  // namespace

FrictionSolverResult solve_prox_newton(const FrictionContactProblem& p, const FrictionSolverOptions& opt,
                                       Eigen::VectorXd& r, Eigen::VectorXd& u) {
  FrictionSolverResult res;
  if (!p.body_form.empty()) {
    detail::BodyOperator op(p.body_form);
    Solve<detail::BodyOperator> S(p, opt, op, r, u, res);
    if (!warm_up(S)) return res;
    if (opt.body_inner == BodyInnerSolver::kAlartCurnier) {
      const PhaseEnd e = alart_curnier_phase<detail::BodyOperator, BodySystem>(S, -1);
      return S.finish(status_of(e, res));
    }
    if (opt.body_inner == BodyInnerSolver::kPrimalAugmentedLagrangian) return S.finish(status_of(augmented_lagrangian_phase(S, -1), res));
    // Alart-Curnier steps while they work (quadratic convergence where the active set is stable); after
    // kHybridStalls stalls, the augmented Lagrangian from the best iterate (robust on dense packings). With
    // options.hybrid_cycle, when that stagnates (kStagnationSteps), Alart-Curnier again from where it
    // stopped, and so on until the cap, each phase allowed twice as many stalls or stagnant steps as its last
    // (restarting from the best iterate with the same allowances would repeat the same iterates).
    int stalls = prox_newton_tol::kHybridStalls, stagnation = prox_newton_tol::kStagnationSteps;
    for (;;) {
      const PhaseEnd first = alart_curnier_phase<detail::BodyOperator, BodySystem>(S, stalls);
      if (first != PhaseEnd::kStalled) return S.finish(status_of(first, res));
      if (res.phase_switches == 0) {   // the first switch (the only one without hybrid_cycle)
        r = S.best_r;
        if (!S.evaluate()) return S.finish(FrictionSolveStatus::kNumericalFailure);
      }
      const PhaseEnd second = augmented_lagrangian_phase(S, opt.hybrid_cycle ? stagnation : -1);
      if (second != PhaseEnd::kStalled) return S.finish(status_of(second, res));
      ++res.phase_switches;
      stalls = std::min(2 * stalls, 1 << 20);
      stagnation = std::min(2 * stagnation, 1 << 20);
    }
  }
  BlockSparseMatrix3 converted;
  const BlockSparseMatrix3& B = p.W_blocks.empty() ? (converted = to_block_sparse(p.W_dense)) : p.W_blocks;
  detail::LocalOperator op(B);
  if (!op.ok()) {
    res.status = FrictionSolveStatus::kInvalidInput;
    res.problem_status = ProblemStatus::kBadSize;
    res.bad_block = op.bad_contact();
    return res;
  }
  Solve<detail::LocalOperator> S(p, opt, op, r, u, res);
  if (!warm_up(S)) return res;
  const PhaseEnd e = alart_curnier_phase<detail::LocalOperator, LocalSystem>(S, -1);
  return S.finish(status_of(e, res));
}

}  // namespace crush
