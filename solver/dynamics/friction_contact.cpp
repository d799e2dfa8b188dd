#include "solver/dynamics/friction_contact.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <type_traits>

#include <Eigen/Cholesky>

#include "solver/dynamics/contact_colouring.h"
#include "solver/dynamics/delassus_operator.h"
#include "solver/dynamics/friction_tolerances.h"

namespace crush {

const char* to_string(ProblemStatus s) {
  switch (s) {
    case ProblemStatus::kOk: return "ok";
    case ProblemStatus::kBadSize: return "bad_size";
    case ProblemStatus::kMissingMatrix: return "missing_matrix";
    case ProblemStatus::kNonFinite: return "non_finite";
    case ProblemStatus::kBadInverseMass: return "bad_inverse_mass";
  }
  return "unknown";
}

const char* to_string(SweepOrder o) {
  switch (o) {
    case SweepOrder::kForward: return "forward";
    case SweepOrder::kSymmetric: return "symmetric";
    case SweepOrder::kColoured: return "coloured";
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

namespace {

// Every one of x[0 .. n) finite (neither NaN nor infinite): x - x is +0 exactly for a finite x and NaN
// otherwise, so the OR of the bits of all x - x is zero iff all are finite. Packed subtractions and an
// integer OR without an early exit, which the compiler vectorises (validate() cost as much as the local
// solves on the 1-4-contact problems).
bool all_finite(const double* x, std::size_t n) {
  std::uint64_t bad = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = x[i] - x[i];
    std::uint64_t bits;
    std::memcpy(&bits, &d, sizeof bits);
    bad |= bits;
  }
  return bad == 0;
}
static_assert(sizeof(Mat3) == 9 * sizeof(double), "a std::vector<Mat3> is read as 9 doubles a block");

}  // namespace

ProblemStatus validate(const FrictionContactProblem& p) {
  const int m = p.contacts;
  if (m < 0) return ProblemStatus::kBadSize;
  const Eigen::Index n = 3 * static_cast<Eigen::Index>(m);
  if (p.q.size() != n || static_cast<int>(p.mu.size()) != m) return ProblemStatus::kBadSize;
  const bool has_dense = p.W_dense.size() > 0;
  const bool has_blocks = !p.W_blocks.empty();
  const bool has_bodies = !p.body_form.empty();
  if (!has_dense && !has_blocks && !has_bodies && m > 0) return ProblemStatus::kMissingMatrix;
  if (has_bodies) {
    const BodyForm& F = p.body_form;
    if (F.bodies < 0 || static_cast<int>(F.inverse_mass.size()) != F.bodies ||
        static_cast<int>(F.body.size()) != m || static_cast<int>(F.jacobian.size()) != m) {
      return ProblemStatus::kBadSize;
    }
    for (int c = 0; c < m; ++c) {
      const auto& b = F.body[static_cast<std::size_t>(c)];
      if (b[0] < 0 || b[0] >= F.bodies || b[1] < -1 || b[1] >= F.bodies || b[0] == b[1]) return ProblemStatus::kBadSize;
      if (!F.jacobian[static_cast<std::size_t>(c)][0].allFinite() ||
          (b[1] >= 0 && !F.jacobian[static_cast<std::size_t>(c)][1].allFinite())) {
        return ProblemStatus::kNonFinite;
      }
    }
    for (const Mat6& im : F.inverse_mass) {
      if (!im.allFinite()) return ProblemStatus::kNonFinite;
      if ((im - im.transpose()).cwiseAbs().maxCoeff() > 1e-12 * im.cwiseAbs().maxCoeff()) {
        return ProblemStatus::kBadInverseMass;
      }
      const Eigen::LLT<Mat6> llt(im);
      if (llt.info() != Eigen::Success) return ProblemStatus::kBadInverseMass;
    }
  }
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
    // Fast path: every column in range and every entry finite, in two branch-free passes; otherwise the
    // first offending block decides between kBadSize and kNonFinite, as the per-block loop always did.
    bool cols_ok = true;
    for (int c : B.col) cols_ok &= c >= 0 && c < m;
    if (!cols_ok || !all_finite(B.blocks.empty() ? nullptr : B.blocks.front().data(), 9 * B.blocks.size())) {
      for (std::size_t k = 0; k < B.blocks.size(); ++k) {
        if (B.col[k] < 0 || B.col[k] >= m) return ProblemStatus::kBadSize;
        if (!B.blocks[k].allFinite()) return ProblemStatus::kNonFinite;
      }
    }
  }
  if (!all_finite(p.q.data(), static_cast<std::size_t>(p.q.size()))) return ProblemStatus::kNonFinite;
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

BlockSparseMatrix3 to_block_sparse(const BodyForm& F, int m) {
  // Contacts per body, then for each contact c the blocks W_cd = sum over shared bodies k of
  // s J_ck M_k^-1 J_dk^T, in increasing d.
  std::vector<std::vector<std::pair<int, int>>> at(static_cast<std::size_t>(F.bodies));  // (contact, side)
  for (int c = 0; c < m; ++c)
    for (int i = 0; i < 2; ++i) {
      const int k = F.body[static_cast<std::size_t>(c)][static_cast<std::size_t>(i)];
      if (k >= 0) at[static_cast<std::size_t>(k)].emplace_back(c, i);
    }
  BlockSparseMatrix3 B;
  B.block_rows = m;
  B.row_start.assign(static_cast<std::size_t>(m) + 1, 0);
  std::vector<Mat3> row(static_cast<std::size_t>(m), Mat3::Zero());
  std::vector<char> touched(static_cast<std::size_t>(m), 0);
  std::vector<int> cols;
  for (int c = 0; c < m; ++c) {
    cols.clear();
    for (int i = 0; i < 2; ++i) {
      const int k = F.body[static_cast<std::size_t>(c)][static_cast<std::size_t>(i)];
      if (k < 0) continue;
      const Mat63 MJt = F.inverse_mass[static_cast<std::size_t>(k)] *
                        F.jacobian[static_cast<std::size_t>(c)][static_cast<std::size_t>(i)].transpose();
      for (const auto& [d, j] : at[static_cast<std::size_t>(k)]) {
        row[static_cast<std::size_t>(d)].noalias() +=
            F.jacobian[static_cast<std::size_t>(d)][static_cast<std::size_t>(j)] * MJt;
        if (!touched[static_cast<std::size_t>(d)]) {
          touched[static_cast<std::size_t>(d)] = 1;
          cols.push_back(d);
        }
      }
    }
    std::sort(cols.begin(), cols.end());
    // Row c holds W_dc for the contacts d sharing a body with c; W_cd = (W_dc)^T since M^-1 is symmetric,
    // but the transpose is taken explicitly so that the result does not rely on it.
    for (int d : cols) {
      B.col.push_back(d);
      B.blocks.push_back(row[static_cast<std::size_t>(d)].transpose());
      row[static_cast<std::size_t>(d)].setZero();
      touched[static_cast<std::size_t>(d)] = 0;
    }
    B.row_start[static_cast<std::size_t>(c) + 1] = static_cast<int>(B.blocks.size());
  }
  return B;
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
  if (!p.body_form.empty()) {
    detail::BodyOperator op(p.body_form);
    op.begin(p.q, r, u);
  } else if (!p.W_blocks.empty()) {
    block_product_add(p.W_blocks, r, u);
  } else if (p.W_dense.size() > 0) {
    u.noalias() += p.W_dense * r;
  }
}

namespace {

// sqrt(sum of the per-contact terms) over Siconos' normalisation max(|q|, |r|, |u|) (none below the floor),
// |q| given (a solve computes it once).
double normalised_error(double q_norm, double sum, const Eigen::VectorXd& r, const Eigen::VectorXd& u) {
  double error = std::sqrt(sum);
  const double scale = std::max(q_norm, std::max(r.norm(), u.norm()));
  if (scale > tol::kErrorNormFloor) error /= scale;
  return error;
}
double normalised_error(const FrictionContactProblem& p, double sum, const Eigen::VectorXd& r,
                        const Eigen::VectorXd& u) {
  return normalised_error(p.q.norm(), sum, r, u);
}

// The error of fc3d_error_given_velocity from its per-contact terms, summed in contact order (so the same
// bits however the terms were computed).
double fc3d_error_from_terms(const FrictionContactProblem& p, const std::vector<double>& terms,
                             const Eigen::VectorXd& r, const Eigen::VectorXd& u) {
  double sum = 0.0;
  for (int c = 0; c < p.contacts; ++c) sum += terms[static_cast<std::size_t>(c)];
  return normalised_error(p, sum, r, u);
}

}  // namespace

namespace {

double sum_of_terms(const FrictionContactProblem& p, const Eigen::VectorXd& r, const Eigen::VectorXd& u) {
  double sum = 0.0;
  for (int c = 0; c < p.contacts; ++c) {
    sum += local_coulomb_error_squared(r.segment<3>(3 * c), u.segment<3>(3 * c), p.mu[static_cast<std::size_t>(c)]);
  }
  return sum;
}

}  // namespace

double fc3d_error_given_velocity(const FrictionContactProblem& p, const Eigen::VectorXd& r,
                                 const Eigen::VectorXd& u) {
  return normalised_error(p, sum_of_terms(p, r, u), r, u);
}

double detail::fc3d_error_given_velocity(const FrictionContactProblem& p, double q_norm, const Eigen::VectorXd& r,
                                         const Eigen::VectorXd& u) {
  return normalised_error(q_norm, sum_of_terms(p, r, u), r, u);
}

double fc3d_error(const FrictionContactProblem& p, const Eigen::VectorXd& r, Eigen::VectorXd* u_out) {
  Eigen::VectorXd u;
  compute_velocity(p, r, u);
  const double e = fc3d_error_given_velocity(p, r, u);
  if (u_out) *u_out = std::move(u);
  return e;
}

namespace detail {

// ------------------------------------------------------------------ the two operators
LocalOperator::LocalOperator(const BlockSparseMatrix3& B) : B_(B), m_(B.block_rows) {
  const std::size_t m = static_cast<std::size_t>(m_);
  const std::size_t nnz = B.blocks.size();
  static_assert(sizeof(ColumnBlock) % alignof(int) == 0 && alignof(ColumnBlock) <= __STDCPP_DEFAULT_NEW_ALIGNMENT__,
                "the int array follows the column blocks in one new[] allocation");
  storage_.reset(new unsigned char[nnz * sizeof(ColumnBlock) + (2 * m + 1) * sizeof(int)]);
  column_ = reinterpret_cast<ColumnBlock*>(storage_.get());
  std::uninitialized_default_construct_n(column_, nnz);
  index_ = reinterpret_cast<int*>(storage_.get() + nnz * sizeof(ColumnBlock));
  std::uninitialized_fill_n(index_, m + 1, 0);         // m + 1 column starts
  std::uninitialized_fill_n(index_ + m + 1, m, -1);    // m diagonal positions (-1: none yet)
  int* start = index_;
  int* diag = index_ + m + 1;
  // Column counts at start[c + 1], prefix-summed; then each block is placed at start[c] (its column's fill
  // position), which advances start[c] to the next column's start: shifted back by one at the end.
  for (int c : B.col) ++start[static_cast<std::size_t>(c) + 1];
  for (std::size_t c = 0; c < m; ++c) start[c + 1] += start[c];
  for (int i = 0; i < m_; ++i) {
    for (int k = B.row_start[static_cast<std::size_t>(i)]; k < B.row_start[static_cast<std::size_t>(i) + 1]; ++k) {
      const int j = B.col[static_cast<std::size_t>(k)];
      ColumnBlock& e = column_[start[j]++];
      e.row = i;
      e.W = B.blocks[static_cast<std::size_t>(k)];
      if (i == j) {
        if (diag[static_cast<std::size_t>(i)] >= 0 && bad_contact_ < 0) bad_contact_ = i;   // duplicated
        diag[static_cast<std::size_t>(i)] = k;
      }
    }
  }
  for (std::size_t c = m; c > 0; --c) start[c] = start[c - 1];
  start[0] = 0;
  for (int i = 0; i < m_ && rows_in_column_order_; ++i)
    for (int k = B.row_start[static_cast<std::size_t>(i)] + 1; k < B.row_start[static_cast<std::size_t>(i) + 1]; ++k)
      if (B.col[static_cast<std::size_t>(k)] < B.col[static_cast<std::size_t>(k) - 1]) rows_in_column_order_ = false;
  for (int i = 0; i < m_ && bad_contact_ < 0; ++i)
    if (diag[static_cast<std::size_t>(i)] < 0) bad_contact_ = i;
}

bool LocalOperator::begin_from(const Eigen::VectorXd& q, const Eigen::VectorXd& r, Eigen::VectorXd& u) const {
  u = q;
  for (Eigen::Index i = 0; i < r.size(); ++i)
    if (r[i] != 0.0) {
      block_product_add(B_, r, u);
      return false;
    }
  return true;
}

void LocalOperator::product(const Eigen::VectorXd& x, Eigen::VectorXd& y) const {
  y = Eigen::VectorXd::Zero(3 * static_cast<Eigen::Index>(m_));
  block_product_add(B_, x, y);
}

BodyOperator::BodyOperator(const BodyForm& form) : form_(form) {
  const std::size_t m = form.body.size();
  links_.resize(m);
  diag_.resize(m);
  mass_.resize(static_cast<std::size_t>(form.bodies));
  for (int k = 0; k < form.bodies; ++k) mass_[static_cast<std::size_t>(k)] = form.inverse_mass[static_cast<std::size_t>(k)].inverse();
  for (std::size_t c = 0; c < m; ++c) {
    Link& l = links_[c];
    l.b0 = form.body[c][0];
    l.b1 = form.body[c][1];
    l.J0 = form.jacobian[c][0];
    l.MJt0 = form.inverse_mass[static_cast<std::size_t>(l.b0)] * l.J0.transpose();
    Mat3 w = l.J0 * l.MJt0;
    if (l.b1 >= 0) {
      l.J1 = form.jacobian[c][1];
      l.MJt1 = form.inverse_mass[static_cast<std::size_t>(l.b1)] * l.J1.transpose();
      w.noalias() += l.J1 * l.MJt1;
    }
    diag_[c] = w;
  }
  v_.assign(static_cast<std::size_t>(form.bodies), Vec6::Zero());
}

void BodyOperator::begin(const Eigen::VectorXd& q, const Eigen::VectorXd& r, Eigen::VectorXd& u) {
  std::vector<Vec6> f(static_cast<std::size_t>(form_.bodies), Vec6::Zero());   // H^T r per body
  for (std::size_t c = 0; c < links_.size(); ++c) {
    const Link& l = links_[c];
    const Vec3 rc = r.segment<3>(3 * static_cast<Eigen::Index>(c));
    f[static_cast<std::size_t>(l.b0)].noalias() += l.J0.transpose() * rc;
    if (l.b1 >= 0) f[static_cast<std::size_t>(l.b1)].noalias() += l.J1.transpose() * rc;
  }
  for (int k = 0; k < form_.bodies; ++k)
    v_[static_cast<std::size_t>(k)] = form_.inverse_mass[static_cast<std::size_t>(k)] * f[static_cast<std::size_t>(k)];
  u.resize(q.size());
  refresh(q, u);
}

void BodyOperator::refresh(const Eigen::VectorXd& q, Eigen::VectorXd& u) const {
  for (int c = 0; c < contacts(); ++c) u.segment<3>(3 * c) = velocity(c, u, q);
}

void BodyOperator::product(const Eigen::VectorXd& x, Eigen::VectorXd& y) const {
  std::vector<Vec6> f(static_cast<std::size_t>(form_.bodies), Vec6::Zero());
  for (std::size_t c = 0; c < links_.size(); ++c) {
    const Link& l = links_[c];
    const Vec3 xc = x.segment<3>(3 * static_cast<Eigen::Index>(c));
    f[static_cast<std::size_t>(l.b0)].noalias() += l.J0.transpose() * xc;
    if (l.b1 >= 0) f[static_cast<std::size_t>(l.b1)].noalias() += l.J1.transpose() * xc;
  }
  for (int k = 0; k < form_.bodies; ++k)
    f[static_cast<std::size_t>(k)] = form_.inverse_mass[static_cast<std::size_t>(k)] * f[static_cast<std::size_t>(k)];
  y.resize(3 * static_cast<Eigen::Index>(links_.size()));
  for (std::size_t c = 0; c < links_.size(); ++c) {
    const Link& l = links_[c];
    Vec3 yc = l.J0 * f[static_cast<std::size_t>(l.b0)];
    if (l.b1 >= 0) yc.noalias() += l.J1 * f[static_cast<std::size_t>(l.b1)];
    y.segment<3>(3 * static_cast<Eigen::Index>(c)) = yc;
  }
}

// ------------------------------------------------------------------ coloured Gauss-Seidel (body form)
namespace {

static_assert(GaussSeidelOptions{}.colouring_hub_degree == kColouringHubDegree,
              "friction_contact.h spells the default hub degree out (it cannot include contact_colouring.h)");

// A colour with fewer contacts than this is not split over threads: a barrier costs about 1-2 us here
// and a local solve 0.1-0.2 us, so below ~64 contacts the split gains less than the barrier costs.
// Consecutive small colours (and the overflow set) form one serial stage with one barrier.
constexpr int kMinParallelColourSize = 64;
// Threads are used only when the split colours hold at least this many contacts per barrier of a sweep
// (one per stage, plus the region and the final per-contact pass): at ~0.1 us saved per split contact on
// 2 threads against ~2 us per barrier, fewer do not pay (the deposited 100-grain bed: 71 contacts in one
// split colour).
constexpr int kMinSplitContactsPerBarrier = 32;

// The sweep sequence of kColoured: the overflow set, then colour 0, 1, ...; as stages, each either a
// colour split over the threads (parallel) or a run of contacts solved in sequence by one thread.
struct ColouredSchedule {
  std::vector<int> sequence;   // every contact once
  struct Stage {
    int begin, end;
    bool parallel;
  };
  std::vector<Stage> stages;
  bool use_threads = false;   // worth running on threads (kMinSplitContactsPerBarrier)
};

ColouredSchedule coloured_schedule(const ContactColouring& col) {
  ColouredSchedule s;
  s.sequence = col.overflow;
  auto serial_stage = [&s](int begin, int end) {
    if (begin == end) return;
    if (!s.stages.empty() && !s.stages.back().parallel) s.stages.back().end = end;   // merge with the last run
    else s.stages.push_back({begin, end, false});
  };
  serial_stage(0, static_cast<int>(s.sequence.size()));
  for (int k = 0; k < col.colours(); ++k) {
    const int begin = static_cast<int>(s.sequence.size());
    s.sequence.insert(s.sequence.end(), col.order.begin() + col.colour_start[static_cast<std::size_t>(k)],
                      col.order.begin() + col.colour_start[static_cast<std::size_t>(k) + 1]);
    const int end = static_cast<int>(s.sequence.size());
    if (end - begin >= kMinParallelColourSize) {
      s.stages.push_back({begin, end, true});
    } else {
      serial_stage(begin, end);
    }
  }
  int split = 0;
  for (const ColouredSchedule::Stage& st : s.stages)
    if (st.parallel) split += st.end - st.begin;
  s.use_threads = split > 0 && split >= kMinSplitContactsPerBarrier * (static_cast<int>(s.stages.size()) + 2);
  return s;
}

// One sweep visits the stages forward (even sweeps) or backward (odd sweeps: the stages in reverse, a
// serial stage's contacts in reverse; the order within a parallel stage does not matter). Every contact's
// local solve reads the state left by the stages before its own, so the iterates are the same for any
// thread count. A local solve that fails (invalid, non-finite) leaves its contact unchanged; the sweep is
// finished and the solve returns kNumericalFailure.
GaussSeidelResult coloured_gauss_seidel(const FrictionContactProblem& p, const GaussSeidelOptions& opt,
                                        BodyOperator& op, const std::vector<LocalCoulombBlock>& local,
                                        std::vector<double>& sigma_hint, Eigen::VectorXd& r, Eigen::VectorXd& u) {
  GaussSeidelResult res;
  const int m = p.contacts;
  const ContactColouring col = colour_contacts(op.form(), m, opt.colouring_hub_degree);
  res.colours = col.colours();
  res.overflow_contacts = static_cast<int>(col.overflow.size());
  const ColouredSchedule sched = coloured_schedule(col);
  op.begin(p.q, r, u);
  res.error = fc3d_error_given_velocity(p, r, u);
  ++res.full_error_checks;
  if (res.error <= opt.tolerance) {
    res.status = GaussSeidelStatus::kConverged;
    return res;
  }

  const bool relax = opt.relaxation != 1.0;
  const double omega = opt.relaxation;
  const int threads = std::max(1, opt.threads);
  const bool parallel = threads > 1 && sched.use_threads;
  std::vector<double> terms(static_cast<std::size_t>(m), 0.0);   // per-contact error terms
  // The sweep state in sweep order: the links, prepared blocks, r and slide hints of the contact at
  // sequence position k at index k, so that a sweep streams through memory as the serial orders do (in
  // contact order the colours jumped through ~750 bytes per contact: 1.25x slower per sweep on the
  // 6130-contact CI bed) and each thread's share of a colour is one contiguous range; the body velocities
  // one cache line each. Without that, threads writing neighbouring entries (r, v) of different contacts
  // shared cache lines: 2 threads with chunks of 16 contacts ran 50x slower than contiguous halves.
  // r (contact order) and u are written per contact at the end of every sweep; the op's v on return.
  const std::vector<int>& seq = sched.sequence;
  std::vector<int> pos(static_cast<std::size_t>(m));
  for (int k = 0; k < m; ++k) pos[static_cast<std::size_t>(seq[static_cast<std::size_t>(k)])] = k;
  std::vector<BodyOperator::Link> links(static_cast<std::size_t>(m));
  std::vector<LocalCoulombBlock> blocks(static_cast<std::size_t>(m));
  std::vector<Vec3> rs(static_cast<std::size_t>(m));
  std::vector<double> hint(static_cast<std::size_t>(m));
  for (int k = 0; k < m; ++k) {
    const int c = seq[static_cast<std::size_t>(k)];
    links[static_cast<std::size_t>(k)] = op.link(c);
    blocks[static_cast<std::size_t>(k)] = local[static_cast<std::size_t>(c)];
    rs[static_cast<std::size_t>(k)] = r.segment<3>(3 * c);
    hint[static_cast<std::size_t>(k)] = sigma_hint[static_cast<std::size_t>(c)];
  }
  struct alignas(64) BodyVelocity {
    Vec6 v;
  };
  std::vector<BodyVelocity> v(static_cast<std::size_t>(op.bodies()));
  auto load_v = [&] {
    for (int b = 0; b < op.bodies(); ++b) v[static_cast<std::size_t>(b)].v = op.body_velocity()[static_cast<std::size_t>(b)];
  };
  auto store = [&] {   // the op's v and the slide hints, for the caller (r is current after every sweep)
    for (int b = 0; b < op.bodies(); ++b) op.mutable_body_velocity()[static_cast<std::size_t>(b)] = v[static_cast<std::size_t>(b)].v;
    for (int k = 0; k < m; ++k) sigma_hint[static_cast<std::size_t>(seq[static_cast<std::size_t>(k)])] = hint[static_cast<std::size_t>(k)];
  };
  load_v();
  // u_c = q_c + J_c0 v_b0 + J_c1 v_b1 (as BodyOperator::velocity).
  auto velocity = [&](int k, int c) {
    const BodyOperator::Link& l = links[static_cast<std::size_t>(k)];
    Vec3 uc = p.q.segment<3>(3 * c) + l.J0 * v[static_cast<std::size_t>(l.b0)].v;
    if (l.b1 >= 0) uc.noalias() += l.J1 * v[static_cast<std::size_t>(l.b1)].v;
    return uc;
  };
  // The local solve of the contact at sequence position k. Returns false when it failed (the contact is
  // left as it was).
  auto update = [&](int k, long long& not_converged) {
    const int c = seq[static_cast<std::size_t>(k)];
    const LocalCoulombBlock& blk = blocks[static_cast<std::size_t>(k)];
    const Vec3 r_old = rs[static_cast<std::size_t>(k)];
    const Vec3 b = velocity(k, c) - blk.W * r_old;
    Vec3 r_new;
    const LocalStatus ls = solve_local_coulomb(blk, b, r_new, nullptr, &hint[static_cast<std::size_t>(k)]);
    if (ls == LocalStatus::kNotConverged) ++not_converged;
    if (ls == LocalStatus::kInvalidInput || !r_new.allFinite()) return false;
    if (relax) r_new = project_on_coulomb_cone(omega * r_new + (1.0 - omega) * r_old, blk.mu);
    const Vec3 delta = r_new - r_old;
    if (delta(0) != 0.0 || delta(1) != 0.0 || delta(2) != 0.0) {
      const BodyOperator::Link& l = links[static_cast<std::size_t>(k)];
      v[static_cast<std::size_t>(l.b0)].v.noalias() += l.MJt0 * delta;
      if (l.b1 >= 0) v[static_cast<std::size_t>(l.b1)].v.noalias() += l.MJt1 * delta;
      rs[static_cast<std::size_t>(k)] = r_new;
    }
    return true;
  };

  res.status = GaussSeidelStatus::kMaxSweeps;
  const int n_stages = static_cast<int>(sched.stages.size());
  for (int sweep = 0; sweep < opt.max_sweeps; ++sweep) {
    const bool forward = sweep % 2 == 0;
    int failed = 0;
    long long not_converged = 0;
#pragma omp parallel num_threads(threads) if (parallel)
    {
      long long mine = 0;
      bool ok = true;
      for (int t = 0; t < n_stages; ++t) {
        const ColouredSchedule::Stage& st = sched.stages[static_cast<std::size_t>(forward ? t : n_stages - 1 - t)];
        if (st.parallel) {
#pragma omp for schedule(static)
          for (int k = st.begin; k < st.end; ++k) ok = update(k, mine) && ok;
        } else {
#pragma omp single
          for (int k = 0; k < st.end - st.begin; ++k) ok = update(forward ? st.begin + k : st.end - 1 - k, mine) && ok;
        }
      }
      // r and u in contact order, and the error terms, per contact.
#pragma omp for schedule(static)
      for (int c = 0; c < m; ++c) {
        const int k = pos[static_cast<std::size_t>(c)];
        r.segment<3>(3 * c) = rs[static_cast<std::size_t>(k)];
        u.segment<3>(3 * c) = velocity(k, c);
        terms[static_cast<std::size_t>(c)] =
            local_coulomb_error_squared(r.segment<3>(3 * c), u.segment<3>(3 * c), p.mu[static_cast<std::size_t>(c)]);
      }
#pragma omp atomic
      not_converged += mine;   // integers: the same sum in any order
      if (!ok) {
#pragma omp atomic write
        failed = 1;
      }
    }
    res.local_not_converged += not_converged;
    res.sweeps = sweep + 1;
    const double cheap = fc3d_error_from_terms(p, terms, r, u);
    if (failed || !std::isfinite(cheap)) {
      res.status = GaussSeidelStatus::kNumericalFailure;
      store();
      op.begin(p.q, r, u);
      res.error = fc3d_error_given_velocity(p, r, u);
      return res;
    }
    if (cheap <= opt.tolerance || sweep + 1 == opt.max_sweeps) {
      // Confirm on u recomputed from scratch (this also clears the rounding drift of the updates).
      store();
      op.begin(p.q, r, u);
      ++res.full_error_checks;
      res.error = fc3d_error_given_velocity(p, r, u);
      if (res.error <= opt.tolerance) {
        res.status = GaussSeidelStatus::kConverged;
        return res;
      }
      load_v();
    }
  }
  store();
  return res;
}

}  // namespace

// ------------------------------------------------------------------ Gauss-Seidel, once for both forms
template <class Op>
GaussSeidelResult gauss_seidel(const FrictionContactProblem& p, const GaussSeidelOptions& opt, Op& op,
                               const std::vector<LocalCoulombBlock>& local, std::vector<double>& sigma_hint,
                               Eigen::VectorXd& r, Eigen::VectorXd& u) {
  if constexpr (std::is_same_v<Op, BodyOperator>) {
    if (opt.order == SweepOrder::kColoured) return coloured_gauss_seidel(p, opt, op, local, sigma_hint, r, u);
  }
  // kForward, kSymmetric, and kColoured on the local form (no body information: the kSymmetric order).
  GaussSeidelResult res;
  const int m = p.contacts;
  const double q_norm = p.q.norm();   // of every error evaluation (fc3d_error_given_velocity's own, once)
  // Local form from r = 0 (every entry zero): u = q without the product. Then, with the block rows in column order,
  // u after the first sweep (forward in every order) is bit for bit W r + q as the product computes it:
  // each u_i was q_i plus W_ij r_j (r_j = delta_j, the change from 0, exact) added for the contacts j in
  // increasing order, the product's order, by the same 3x3 expression; the contacts the sweep left at zero
  // add +-0 there. So the sweep's error is the exact one, and the confirmation's product is not needed.
  bool exact_after_first_sweep = false;
  if constexpr (std::is_same_v<Op, LocalOperator>) {
    exact_after_first_sweep = op.begin_from(p.q, r, u) && op.rows_in_column_order();
  } else {
    op.begin(p.q, r, u);
  }
  res.error = fc3d_error_given_velocity(p, q_norm, r, u);
  ++res.full_error_checks;
  if (res.error <= opt.tolerance) {
    res.status = GaussSeidelStatus::kConverged;
    return res;
  }

  const bool relax = opt.relaxation != 1.0;
  const double omega = opt.relaxation;
  res.status = GaussSeidelStatus::kMaxSweeps;
  for (int sweep = 0; sweep < opt.max_sweeps; ++sweep) {
    const bool forward = opt.order == SweepOrder::kForward || sweep % 2 == 0;
    for (int k = 0; k < m; ++k) {
      const int c = forward ? k : m - 1 - k;
      const LocalCoulombBlock& blk = local[static_cast<std::size_t>(c)];
      const Vec3 r_old = r.segment<3>(3 * c);
      const Vec3 b = op.velocity(c, u, p.q) - blk.W * r_old;   // q_c + sum_{j != c} W_cj r_j
      Vec3 r_new;
      const LocalStatus ls = solve_local_coulomb(blk, b, r_new, nullptr, &sigma_hint[static_cast<std::size_t>(c)]);
      if (ls == LocalStatus::kNotConverged) ++res.local_not_converged;
      if (ls == LocalStatus::kInvalidInput || !r_new.allFinite()) {
        res.status = GaussSeidelStatus::kNumericalFailure;
        res.sweeps = sweep + 1;
        op.begin(p.q, r, u);
        res.error = fc3d_error_given_velocity(p, q_norm, r, u);
        return res;
      }
      if (relax) r_new = project_on_coulomb_cone(omega * r_new + (1.0 - omega) * r_old, blk.mu);
      const Vec3 delta = r_new - r_old;
      if (delta(0) != 0.0 || delta(1) != 0.0 || delta(2) != 0.0) {
        op.apply(c, delta, u);
        r.segment<3>(3 * c) = r_new;
      }
    }
    res.sweeps = sweep + 1;
    op.refresh(p.q, u);
    const double cheap = fc3d_error_given_velocity(p, q_norm, r, u);
    if (!std::isfinite(cheap)) {
      res.status = GaussSeidelStatus::kNumericalFailure;
      op.begin(p.q, r, u);
      res.error = fc3d_error_given_velocity(p, q_norm, r, u);
      return res;
    }
    if (cheap <= opt.tolerance || sweep + 1 == opt.max_sweeps) {
      // Confirm on u recomputed from scratch (this also clears the rounding drift of the updates), unless u
      // is already exactly that (the first sweep from r = 0, above).
      if (sweep == 0 && exact_after_first_sweep) {
        res.error = cheap;
      } else {
        op.begin(p.q, r, u);
        ++res.full_error_checks;
        res.error = fc3d_error_given_velocity(p, q_norm, r, u);
      }
      if (res.error <= opt.tolerance) {
        res.status = GaussSeidelStatus::kConverged;
        return res;
      }
    }
  }
  return res;
}

template GaussSeidelResult gauss_seidel<LocalOperator>(const FrictionContactProblem&, const GaussSeidelOptions&,
                                                       LocalOperator&, const std::vector<LocalCoulombBlock>&,
                                                       std::vector<double>&, Eigen::VectorXd&, Eigen::VectorXd&);
template GaussSeidelResult gauss_seidel<BodyOperator>(const FrictionContactProblem&, const GaussSeidelOptions&,
                                                      BodyOperator&, const std::vector<LocalCoulombBlock>&,
                                                      std::vector<double>&, Eigen::VectorXd&, Eigen::VectorXd&);

namespace {

template <class Op>
GaussSeidelResult run_gauss_seidel(const FrictionContactProblem& p, const GaussSeidelOptions& opt, Op& op,
                                   Eigen::VectorXd& r, Eigen::VectorXd& u) {
  std::vector<LocalCoulombBlock> local;
  const int bad = prepare_blocks(op, p.mu, local);
  if (bad >= 0) {
    GaussSeidelResult res;
    res.status = GaussSeidelStatus::kInvalidInput;
    res.bad_block = bad;
    return res;
  }
  const Eigen::Index n = 3 * static_cast<Eigen::Index>(p.contacts);
  if (!opt.warm_start || r.size() != n || !r.allFinite()) r = Eigen::VectorXd::Zero(n);
  // Per-contact slide root of the previous sweep: the local Newton starts there (2-4 steps instead of ~10).
  std::vector<double> sigma_hint(static_cast<std::size_t>(p.contacts), 0.0);
  return gauss_seidel(p, opt, op, local, sigma_hint, r, u);
}

}  // namespace
}  // namespace detail

GaussSeidelResult solve_gauss_seidel(const FrictionContactProblem& p, const GaussSeidelOptions& opt,
                                     Eigen::VectorXd& r, Eigen::VectorXd& u) {
  GaussSeidelResult res;
  res.problem_status = validate(p);
  if (res.problem_status != ProblemStatus::kOk || !(opt.tolerance >= 0.0) || opt.max_sweeps < 0 ||
      !(opt.relaxation > 0.0 && opt.relaxation < 2.0) || opt.threads < 1) {
    res.status = GaussSeidelStatus::kInvalidInput;
    return res;
  }
  return detail::solve_gauss_seidel_validated(p, opt, r, u);
}

namespace detail {

GaussSeidelResult solve_gauss_seidel_validated(const FrictionContactProblem& p, const GaussSeidelOptions& opt,
                                               Eigen::VectorXd& r, Eigen::VectorXd& u) {
  GaussSeidelResult res;
  if (!p.body_form.empty()) {
    detail::BodyOperator op(p.body_form);
    return detail::run_gauss_seidel(p, opt, op, r, u);
  }
  BlockSparseMatrix3 converted;
  const BlockSparseMatrix3& B = p.W_blocks.empty() ? (converted = to_block_sparse(p.W_dense)) : p.W_blocks;
  detail::LocalOperator op(B);
  if (!op.ok()) {
    res.status = GaussSeidelStatus::kInvalidInput;
    res.problem_status = ProblemStatus::kBadSize;
    res.bad_block = op.bad_contact();
    return res;
  }
  return detail::run_gauss_seidel(p, opt, op, r, u);
}

}  // namespace detail
}  // namespace crush
