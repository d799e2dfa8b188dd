#include "reference/fclib_io.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/SparseCholesky>
#include <hdf5.h>
#include <hdf5_hl.h>

// fclib.h has no extern "C" guard of its own.
extern "C" {
#include <fclib.h>
}

namespace crush {

const char* to_string(FclibStatus s) {
  switch (s) {
    case FclibStatus::kOk: return "ok";
    case FclibStatus::kFileMissing: return "file_missing";
    case FclibStatus::kNotHdf5: return "not_hdf5";
    case FclibStatus::kNoProblem: return "no_problem";
    case FclibStatus::kUnsupported: return "unsupported";
    case FclibStatus::kReadFailed: return "read_failed";
    case FclibStatus::kFactorisationFailed: return "factorisation_failed";
    case FclibStatus::kWriteFailed: return "write_failed";
    case FclibStatus::kNoSolution: return "no_solution";
  }
  return "unknown";
}

const char* to_string(FclibForm f) { return f == FclibForm::kLocal ? "local" : "global"; }

namespace {

// Silences HDF5's automatic error-stack printing for the lifetime of the guard (our checks report).
class QuietHdf5 {
 public:
  QuietHdf5() {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietHdf5() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }
  QuietHdf5(const QuietHdf5&) = delete;
  QuietHdf5& operator=(const QuietHdf5&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

bool file_exists(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return false;
  std::fclose(f);
  return true;
}

// True when every component of `path` ("/a/b/c") exists in the open file.
bool links_exist(hid_t file, const std::string& path) {
  std::size_t pos = 1;
  while (pos <= path.size()) {
    const std::size_t next = path.find('/', pos);
    const std::string prefix = path.substr(0, next);
    if (H5Lexists(file, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    if (next == std::string::npos) break;
    pos = next + 1;
  }
  return true;
}

// Opens read-only; returns a negative id (and no HDF5 noise) when the file is absent or not HDF5, with
// the reason in `why`.
hid_t open_read(const std::string& path, FclibStatus* why = nullptr) {
  if (!file_exists(path)) {
    if (why) *why = FclibStatus::kFileMissing;
    return -1;
  }
  if (H5Fis_hdf5(path.c_str()) <= 0) {
    if (why) *why = FclibStatus::kNotHdf5;
    return -1;
  }
  const hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (id < 0 && why) *why = FclibStatus::kReadFailed;
  return id;
}

bool has_all(hid_t file, const std::vector<std::string>& paths) {
  for (const auto& p : paths) {
    if (!links_exist(file, p)) return false;
  }
  return true;
}

std::vector<std::string> matrix_datasets(const std::string& group) {
  return {group + "/nzmax", group + "/m", group + "/n", group + "/nz", group + "/p", group + "/i", group + "/x"};
}

// fclib_matrix (triplet, CSC or CSR) -> Eigen triplets with range checks.
bool to_triplets(const fclib_matrix* mat, std::vector<Eigen::Triplet<double>>& out) {
  out.clear();
  if (!mat || mat->m < 0 || mat->n < 0 || !mat->p || !mat->i || !mat->x) return false;
  auto push = [&](int row, int col, double v) {
    if (row < 0 || row >= mat->m || col < 0 || col >= mat->n) return false;
    out.emplace_back(row, col, v);
    return true;
  };
  if (mat->nz >= 0) {   // triplet, CSparse convention: i = row indices, p = column indices
    // (fclib.h's comment says the reverse; the files and Siconos' fclib_interface.c use CSparse's).
    for (int k = 0; k < mat->nz; ++k) {
      if (!push(mat->i[k], mat->p[k], mat->x[k])) return false;
    }
  } else if (mat->nz == -1) {   // compressed columns
    for (int j = 0; j < mat->n; ++j) {
      if (mat->p[j] < 0 || mat->p[j + 1] > mat->nzmax || mat->p[j] > mat->p[j + 1]) return false;
      for (int k = mat->p[j]; k < mat->p[j + 1]; ++k) {
        if (!push(mat->i[k], j, mat->x[k])) return false;
      }
    }
  } else if (mat->nz == -2) {   // compressed rows
    for (int r = 0; r < mat->m; ++r) {
      if (mat->p[r] < 0 || mat->p[r + 1] > mat->nzmax || mat->p[r] > mat->p[r + 1]) return false;
      for (int k = mat->p[r]; k < mat->p[r + 1]; ++k) {
        if (!push(r, mat->i[k], mat->x[k])) return false;
      }
    }
  } else {
    return false;
  }
  return true;
}

Eigen::SparseMatrix<double> to_sparse(int rows, int cols, const std::vector<Eigen::Triplet<double>>& t) {
  Eigen::SparseMatrix<double> S(rows, cols);
  S.setFromTriplets(t.begin(), t.end());   // duplicates are summed, as in CSparse
  return S;
}

// A fresh temporary name in the target's folder (same file system, so the rename is atomic).
std::string temporary_beside(const std::string& path) {
  return path + ".tmp" + std::to_string(static_cast<long long>(::getpid()));
}

FclibStatus rename_over(const std::string& tmp, const std::string& path) {
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    return FclibStatus::kWriteFailed;
  }
  return FclibStatus::kOk;
}

}  // namespace

BlockSparseMatrix3 triplets_to_block_sparse(int m, const std::vector<Eigen::Triplet<double>>& t) {
  struct Entry {
    long long key;
    int local;
    double value;
  };
  std::vector<Entry> entries;
  entries.reserve(t.size() + static_cast<std::size_t>(m));
  for (const auto& e : t) {
    const long long key = static_cast<long long>(e.row() / 3) * m + e.col() / 3;
    entries.push_back({key, (e.row() % 3) + 3 * (e.col() % 3), e.value()});
  }
  for (int i = 0; i < m; ++i) entries.push_back({static_cast<long long>(i) * m + i, 0, 0.0});
  std::stable_sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) { return a.key < b.key; });
  BlockSparseMatrix3 B;
  B.block_rows = m;
  B.row_start.assign(static_cast<std::size_t>(m) + 1, 0);
  long long current = -1;
  for (const Entry& e : entries) {
    if (e.key != current) {
      current = e.key;
      B.col.push_back(static_cast<int>(e.key % m));
      B.blocks.push_back(Mat3::Zero());
      ++B.row_start[static_cast<std::size_t>(e.key / m) + 1];
    }
    B.blocks.back().data()[e.local] += e.value;   // column-major: local = row + 3 col
  }
  for (int i = 0; i < m; ++i) B.row_start[static_cast<std::size_t>(i) + 1] += B.row_start[static_cast<std::size_t>(i)];
  return B;
}

FclibStatus probe_fclib(const std::string& path, FclibForm& form) {
  QuietHdf5 quiet;
  FclibStatus why = FclibStatus::kFileMissing;
  const hid_t file = open_read(path, &why);
  if (file < 0) return why;
  FclibStatus s = FclibStatus::kNoProblem;
  if (H5Lexists(file, "/fclib_local", H5P_DEFAULT) > 0) {
    form = FclibForm::kLocal;
    s = FclibStatus::kOk;
  } else if (H5Lexists(file, "/fclib_global", H5P_DEFAULT) > 0) {
    form = FclibForm::kGlobal;
    s = FclibStatus::kOk;
  }
  H5Fclose(file);
  return s;
}

FclibStatus read_fclib_local(const std::string& path, FrictionContactProblem& problem) {
  QuietHdf5 quiet;
  {
    FclibStatus why = FclibStatus::kFileMissing;
    const hid_t file = open_read(path, &why);
    if (file < 0) return why;
    const bool ok = links_exist(file, "/fclib_local");
    std::vector<std::string> need = matrix_datasets("/fclib_local/W");
    need.push_back("/fclib_local/spacedim");
    need.push_back("/fclib_local/vectors/q");
    need.push_back("/fclib_local/vectors/mu");
    const bool complete = ok && has_all(file, need);
    const bool mixed = ok && (links_exist(file, "/fclib_local/V") || links_exist(file, "/fclib_local/R"));
    H5Fclose(file);
    if (!ok) return FclibStatus::kNoProblem;
    if (!complete) return FclibStatus::kReadFailed;
    if (mixed) return FclibStatus::kUnsupported;
  }
  fclib_local* local = fclib_read_local(path.c_str());
  if (!local) return FclibStatus::kReadFailed;
  FclibStatus status = FclibStatus::kOk;
  std::vector<Eigen::Triplet<double>> t;
  if (local->spacedim != 3) {
    status = FclibStatus::kUnsupported;
  } else if (!local->W || local->W->m != local->W->n || local->W->m % 3 != 0 || !local->q || !local->mu ||
             !to_triplets(local->W, t)) {
    status = FclibStatus::kReadFailed;
  } else {
    const int m = local->W->m / 3;
    problem = FrictionContactProblem{};
    problem.contacts = m;
    problem.W_blocks = triplets_to_block_sparse(m, t);
    problem.q = Eigen::Map<const Eigen::VectorXd>(local->q, 3 * static_cast<Eigen::Index>(m));
    problem.mu.assign(local->mu, local->mu + m);
  }
  fclib_delete_local(local);
  std::free(local);
  return status;
}

FclibStatus read_fclib_global(const std::string& path, FclibGlobalProblem& global) {
  QuietHdf5 quiet;
  {
    FclibStatus why = FclibStatus::kFileMissing;
    const hid_t file = open_read(path, &why);
    if (file < 0) return why;
    const bool ok = links_exist(file, "/fclib_global");
    std::vector<std::string> need = matrix_datasets("/fclib_global/M");
    for (const auto& s : matrix_datasets("/fclib_global/H")) need.push_back(s);
    need.push_back("/fclib_global/spacedim");
    need.push_back("/fclib_global/vectors/f");
    need.push_back("/fclib_global/vectors/w");
    need.push_back("/fclib_global/vectors/mu");
    const bool complete = ok && has_all(file, need);
    const bool constrained = ok && links_exist(file, "/fclib_global/G");
    H5Fclose(file);
    if (!ok) return FclibStatus::kNoProblem;
    if (!complete) return FclibStatus::kReadFailed;
    if (constrained) return FclibStatus::kUnsupported;
  }
  fclib_global* g = fclib_read_global(path.c_str());
  if (!g) return FclibStatus::kReadFailed;
  FclibStatus status = FclibStatus::kOk;
  std::vector<Eigen::Triplet<double>> tm, th;
  if (g->spacedim != 3 || g->G) {
    status = FclibStatus::kUnsupported;
  } else if (!g->M || !g->H || g->M->m != g->M->n || g->H->m != g->M->m || g->H->n % 3 != 0 || !g->f ||
             !g->w || !g->mu || !to_triplets(g->M, tm) || !to_triplets(g->H, th)) {
    status = FclibStatus::kReadFailed;
  } else {
    const int n = g->M->m;
    const int nl = g->H->n;
    global = FclibGlobalProblem{};
    global.M = to_sparse(n, n, tm);
    global.H = to_sparse(n, nl, th);
    global.f = Eigen::Map<const Eigen::VectorXd>(g->f, n);
    global.w = Eigen::Map<const Eigen::VectorXd>(g->w, nl);
    global.mu.assign(g->mu, g->mu + nl / 3);
  }
  fclib_delete_global(g);
  std::free(g);
  return status;
}

FclibStatus global_to_local(const FclibGlobalProblem& g, FrictionContactProblem& problem) {
  const Eigen::Index n = g.M.rows();
  if (g.M.cols() != n || g.H.rows() != n || g.H.cols() % 3 != 0 || g.f.size() != n || g.w.size() != g.H.cols() ||
      static_cast<Eigen::Index>(g.mu.size()) * 3 != g.H.cols()) {
    return FclibStatus::kReadFailed;
  }
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(g.M);
  if (ldlt.info() != Eigen::Success) return FclibStatus::kFactorisationFailed;
  if ((ldlt.vectorD().array() <= 0.0).any()) return FclibStatus::kFactorisationFailed;   // not SPD
  const Eigen::MatrixXd H = Eigen::MatrixXd(g.H);
  const Eigen::MatrixXd X = ldlt.solve(H);   // M^-1 H
  Eigen::MatrixXd W = H.transpose() * X;     // H^T M^-1 H
  W = 0.5 * (W + W.transpose()).eval();      // symmetric in exact arithmetic; drop the rounding asymmetry
  problem = FrictionContactProblem{};
  problem.contacts = static_cast<int>(g.H.cols() / 3);
  problem.W_blocks = to_block_sparse(W);
  problem.q = H.transpose() * ldlt.solve(g.f) + g.w;
  problem.mu = g.mu;
  if (!problem.q.allFinite() || !W.allFinite()) return FclibStatus::kFactorisationFailed;
  return FclibStatus::kOk;
}

FclibStatus body_form_to_global(const FrictionContactProblem& p, FclibGlobalProblem& g) {
  if (p.body_form.empty() || validate(p) != ProblemStatus::kOk) return FclibStatus::kWriteFailed;
  const BodyForm& F = p.body_form;
  const int nb = F.bodies, m = p.contacts;
  std::vector<Eigen::Triplet<double>> mt, ht;
  for (int k = 0; k < nb; ++k) {
    const Mat6 M = F.inverse_mass[static_cast<std::size_t>(k)].inverse();
    for (int j = 0; j < 6; ++j)
      for (int i = 0; i < 6; ++i)
        if (M(i, j) != 0.0) mt.emplace_back(6 * k + i, 6 * k + j, M(i, j));
  }
  for (int c = 0; c < m; ++c)
    for (int side = 0; side < 2; ++side) {
      const int b = F.body[static_cast<std::size_t>(c)][static_cast<std::size_t>(side)];
      if (b < 0) continue;
      const Mat36& J = F.jacobian[static_cast<std::size_t>(c)][static_cast<std::size_t>(side)];
      for (int k = 0; k < 3; ++k)
        for (int i = 0; i < 6; ++i)
          if (J(k, i) != 0.0) ht.emplace_back(6 * b + i, 3 * c + k, J(k, i));   // H = J^T
    }
  g = FclibGlobalProblem{};
  g.M.resize(6 * nb, 6 * nb);
  g.M.setFromTriplets(mt.begin(), mt.end());
  g.H.resize(6 * nb, 3 * m);
  g.H.setFromTriplets(ht.begin(), ht.end());
  g.f = Eigen::VectorXd::Zero(6 * nb);
  g.w = p.q;
  g.mu = p.mu;
  return FclibStatus::kOk;
}

bool global_to_body_form(const FclibGlobalProblem& g, FrictionContactProblem& problem) {
  const Eigen::Index n = g.M.rows();
  if (n == 0 || n % 6 != 0 || g.M.cols() != n || g.H.rows() != n || g.H.cols() % 3 != 0) return false;
  const int nb = static_cast<int>(n / 6), m = static_cast<int>(g.H.cols() / 3);
  if (static_cast<int>(g.mu.size()) != m || g.f.size() != n || g.w.size() != 3 * m) return false;
  BodyForm F;
  F.bodies = nb;
  std::vector<Mat6> mass(static_cast<std::size_t>(nb), Mat6::Zero());
  for (int j = 0; j < g.M.outerSize(); ++j)
    for (Eigen::SparseMatrix<double>::InnerIterator it(g.M, j); it; ++it) {
      if (it.row() / 6 != it.col() / 6) return false;   // not block-diagonal
      mass[static_cast<std::size_t>(it.col() / 6)](it.row() % 6, it.col() % 6) = it.value();
    }
  F.inverse_mass.resize(static_cast<std::size_t>(nb));
  for (int k = 0; k < nb; ++k) {
    const Eigen::LLT<Mat6> llt(mass[static_cast<std::size_t>(k)]);
    if (llt.info() != Eigen::Success) return false;
    F.inverse_mass[static_cast<std::size_t>(k)] = llt.solve(Mat6::Identity());
    F.inverse_mass[static_cast<std::size_t>(k)] =
        0.5 * (F.inverse_mass[static_cast<std::size_t>(k)] + F.inverse_mass[static_cast<std::size_t>(k)].transpose()).eval();
  }
  // Each contact's columns: at most two bodies.
  F.body.assign(static_cast<std::size_t>(m), {-1, -1});
  F.jacobian.assign(static_cast<std::size_t>(m), {Mat36::Zero(), Mat36::Zero()});
  for (int col = 0; col < g.H.outerSize(); ++col) {
    const int c = col / 3, k = col % 3;
    for (Eigen::SparseMatrix<double>::InnerIterator it(g.H, col); it; ++it) {
      if (it.value() == 0.0) continue;
      const int b = static_cast<int>(it.row() / 6);
      auto& bodies = F.body[static_cast<std::size_t>(c)];
      int side = bodies[0] == b ? 0 : bodies[1] == b ? 1 : -1;
      if (side < 0) {
        if (bodies[0] < 0) side = 0;
        else if (bodies[1] < 0) side = 1;
        else return false;   // a third body
        bodies[static_cast<std::size_t>(side)] = b;
      }
      F.jacobian[static_cast<std::size_t>(c)][static_cast<std::size_t>(side)](k, it.row() % 6) = it.value();
    }
  }
  for (int c = 0; c < m; ++c)
    if (F.body[static_cast<std::size_t>(c)][0] < 0) return false;   // a contact on no body
  // q = H^T M^-1 f + w.
  Eigen::VectorXd q = g.w;
  std::vector<Vec6> mf(static_cast<std::size_t>(nb));
  for (int k = 0; k < nb; ++k) mf[static_cast<std::size_t>(k)] = F.inverse_mass[static_cast<std::size_t>(k)] * g.f.segment<6>(6 * k);
  for (int c = 0; c < m; ++c)
    for (int side = 0; side < 2; ++side) {
      const int b = F.body[static_cast<std::size_t>(c)][static_cast<std::size_t>(side)];
      if (b >= 0) q.segment<3>(3 * c) += F.jacobian[static_cast<std::size_t>(c)][static_cast<std::size_t>(side)] * mf[static_cast<std::size_t>(b)];
    }
  problem.contacts = m;
  problem.body_form = std::move(F);
  problem.q = q;
  problem.mu = g.mu;
  return validate(problem) == ProblemStatus::kOk;
}

FclibFile read_fclib(const std::string& path) {
  FclibFile out;
  out.status = probe_fclib(path, out.form);
  if (out.status != FclibStatus::kOk) return out;
  if (out.form == FclibForm::kLocal) {
    out.status = read_fclib_local(path, out.problem);
  } else {
    out.status = read_fclib_global(path, out.global);
    // A body form (6x6 mass blocks, contacts on at most two bodies: the world's export) gives W block by
    // block (to_block_sparse), without the dense n x 3m and 3m x 3m products of global_to_local, which for
    // a fragmented bed of ~2000 contacts took minutes and gigabytes.
    if (out.status == FclibStatus::kOk) {
      out.problem = FrictionContactProblem{};
      out.problem.contacts = static_cast<int>(out.global.H.cols() / 3);
      if (out.global.H.cols() % 3 == 0 && global_to_body_form(out.global, out.problem)) {
        out.problem.W_blocks = to_block_sparse(out.problem.body_form, out.problem.contacts);
      } else {
        out.status = global_to_local(out.global, out.problem);
      }
    }
  }
  if (out.status == FclibStatus::kOk) {
    QuietHdf5 quiet;
    const hid_t file = open_read(path);
    if (file >= 0) {
      const std::string base = out.form == FclibForm::kLocal ? "/fclib_local/info" : "/fclib_global/info";
      auto read_string = [&](const std::string& name, std::string& dst) {
        const std::string p = base + "/" + name;
        if (!links_exist(file, p)) return;
        hsize_t dims = 0;
        H5T_class_t cls{};
        std::size_t size = 0;
        if (H5LTget_dataset_info(file, p.c_str(), &dims, &cls, &size) < 0 || cls != H5T_STRING) return;
        std::vector<char> buf(size + 1, '\0');
        if (H5LTread_dataset_string(file, p.c_str(), buf.data()) >= 0) dst = buf.data();
      };
      read_string("title", out.title);
      read_string("description", out.description);
      H5Fclose(file);
    }
  }
  return out;
}

FclibStatus write_fclib_local(const FrictionContactProblem& problem, const std::string& path,
                              const std::string& title, const std::string& description,
                              const std::string& math_info) {
  if (validate(problem) != ProblemStatus::kOk || problem.contacts <= 0) return FclibStatus::kWriteFailed;
  const int m = problem.contacts;
  const int n = 3 * m;
  BlockSparseMatrix3 converted;
  const BlockSparseMatrix3& B = problem.W_blocks.empty() ? (converted = to_block_sparse(problem.W_dense))
                                                         : problem.W_blocks;
  // Compressed rows: scalar row 3i + a holds, for each block (i, j), the 3 entries of row a.
  std::vector<int> row_ptr(static_cast<std::size_t>(n) + 1, 0);
  std::vector<int> col_idx;
  std::vector<double> values;
  col_idx.reserve(B.blocks.size() * 9);
  values.reserve(B.blocks.size() * 9);
  for (int i = 0; i < m; ++i) {
    for (int a = 0; a < 3; ++a) {
      for (int k = B.row_start[static_cast<std::size_t>(i)]; k < B.row_start[static_cast<std::size_t>(i) + 1]; ++k) {
        const int j = B.col[static_cast<std::size_t>(k)];
        for (int c = 0; c < 3; ++c) {
          col_idx.push_back(3 * j + c);
          values.push_back(B.blocks[static_cast<std::size_t>(k)](a, c));
        }
      }
      row_ptr[static_cast<std::size_t>(3 * i + a) + 1] = static_cast<int>(values.size());
    }
  }
  fclib_matrix W{};
  W.nzmax = static_cast<int>(values.size());
  W.m = n;
  W.n = n;
  W.p = row_ptr.data();
  W.i = col_idx.data();
  W.x = values.data();
  W.nz = -2;
  W.info = nullptr;
  std::vector<double> q(problem.q.data(), problem.q.data() + n);
  std::vector<double> mu = problem.mu;
  std::vector<char> t(title.begin(), title.end()), d(description.begin(), description.end()),
      mi(math_info.begin(), math_info.end());
  t.push_back('\0');
  d.push_back('\0');
  mi.push_back('\0');
  fclib_info info{};
  info.title = t.data();
  info.description = d.data();
  info.math_info = mi.data();
  fclib_local local{};
  local.W = &W;
  local.V = nullptr;
  local.R = nullptr;
  local.mu = mu.data();
  local.q = q.data();
  local.s = nullptr;
  local.spacedim = 3;
  local.info = &info;
  // fclib_write_local opens an existing file read-write and would fail on existing datasets: write a
  // fresh temporary file beside the target, then rename it over the target (atomic on POSIX).
  const std::string tmp = temporary_beside(path);
  std::remove(tmp.c_str());
  QuietHdf5 quiet;
  if (fclib_write_local(&local, tmp.c_str()) != 1) {
    std::remove(tmp.c_str());
    return FclibStatus::kWriteFailed;
  }
  return rename_over(tmp, path);
}

FclibStatus write_fclib_global(const std::string& path, const FclibGlobalProblem& g, const std::string& title,
                               const std::string& description, const std::string& math_info) {
  const Eigen::Index n = g.M.rows();
  const Eigen::Index nl = g.H.cols();
  // libfclib ends the process (its ASSERT) on inconsistent sizes: check everything first.
  if (n <= 0 || g.M.cols() != n || g.H.rows() != n || nl <= 0 || nl % 3 != 0 || g.f.size() != n ||
      g.w.size() != nl || static_cast<Eigen::Index>(g.mu.size()) * 3 != nl) {
    return FclibStatus::kWriteFailed;
  }
  if (!g.f.allFinite() || !g.w.allFinite()) return FclibStatus::kWriteFailed;
  for (double mu : g.mu) {
    if (!std::isfinite(mu) || mu < 0.0) return FclibStatus::kWriteFailed;
  }
  // Compressed columns (fclib nz = -1), which is Eigen's own column-major compressed storage.
  Eigen::SparseMatrix<double> M = g.M, H = g.H;
  M.makeCompressed();
  H.makeCompressed();
  for (const Eigen::SparseMatrix<double>* S : {&M, &H}) {
    for (Eigen::Index k = 0; k < S->nonZeros(); ++k) {
      if (!std::isfinite(S->valuePtr()[k])) return FclibStatus::kWriteFailed;
    }
  }
  auto as_fclib = [](Eigen::SparseMatrix<double>& S, std::vector<int>& p, std::vector<int>& i) {
    p.assign(S.outerIndexPtr(), S.outerIndexPtr() + S.outerSize() + 1);
    i.assign(S.innerIndexPtr(), S.innerIndexPtr() + S.nonZeros());
    fclib_matrix m{};
    m.nzmax = static_cast<int>(S.nonZeros());
    m.m = static_cast<int>(S.rows());
    m.n = static_cast<int>(S.cols());
    m.p = p.data();
    m.i = i.data();
    m.x = S.valuePtr();
    m.nz = -1;
    m.info = nullptr;
    return m;
  };
  std::vector<int> mp, mi_, hp, hi;
  fclib_matrix fm = as_fclib(M, mp, mi_);
  fclib_matrix fh = as_fclib(H, hp, hi);
  std::vector<double> f(g.f.data(), g.f.data() + n), w(g.w.data(), g.w.data() + nl), mu = g.mu;
  std::vector<char> t(title.begin(), title.end()), d(description.begin(), description.end()),
      mi(math_info.begin(), math_info.end());
  t.push_back('\0');
  d.push_back('\0');
  mi.push_back('\0');
  fclib_info info{};
  info.title = t.data();
  info.description = d.data();
  info.math_info = mi.data();
  fclib_global global{};
  global.M = &fm;
  global.H = &fh;
  global.G = nullptr;
  global.mu = mu.data();
  global.f = f.data();
  global.b = nullptr;
  global.w = w.data();
  global.spacedim = 3;
  global.info = &info;
  const std::string tmp = temporary_beside(path);
  std::remove(tmp.c_str());
  QuietHdf5 quiet;
  if (fclib_write_global(&global, tmp.c_str()) != 1) {
    std::remove(tmp.c_str());
    return FclibStatus::kWriteFailed;
  }
  return rename_over(tmp, path);
}

FclibStatus read_fclib_solution_reactions(const std::string& path, Eigen::VectorXd& r) {
  QuietHdf5 quiet;
  FclibStatus why = FclibStatus::kFileMissing;
  const hid_t file = open_read(path, &why);
  if (file < 0) return why;
  FclibStatus s = FclibStatus::kNoSolution;
  if (links_exist(file, "/solution/r")) {
    hsize_t dims[2] = {0, 0};
    H5T_class_t cls{};
    std::size_t size = 0;
    int rank = 0;
    if (H5LTget_dataset_ndims(file, "/solution/r", &rank) >= 0 && rank == 1 &&
        H5LTget_dataset_info(file, "/solution/r", dims, &cls, &size) >= 0 && cls == H5T_FLOAT) {
      r.resize(static_cast<Eigen::Index>(dims[0]));
      s = H5LTread_dataset_double(file, "/solution/r", r.data()) >= 0 ? FclibStatus::kOk : FclibStatus::kReadFailed;
    } else {
      s = FclibStatus::kReadFailed;
    }
  }
  H5Fclose(file);
  return s;
}

}  // namespace crush
