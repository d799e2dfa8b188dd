#include "reference/siconos_dat.h"

#include "reference/fclib_io.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

#include <stdexcept>

#include <siconos/numerics/FrictionContactProblem.h>
#include <siconos/numerics/NumericsMatrix.h>
#include <siconos/numerics/SparseBlockMatrix.h>
#include <siconos/numerics/fc3d_compute_error.h>

namespace crush {

const char* to_string(SiconosDatStatus s) {
  switch (s) {
    case SiconosDatStatus::kOk: return "ok";
    case SiconosDatStatus::kFileMissing: return "file_missing";
    case SiconosDatStatus::kUnreadable: return "unreadable";
    case SiconosDatStatus::kUnsupportedDimension: return "unsupported_dimension";
    case SiconosDatStatus::kUnsupportedStorage: return "unsupported_storage";
    case SiconosDatStatus::kMalformedMatrix: return "malformed_matrix";
    case SiconosDatStatus::kTruncated: return "truncated";
    case SiconosDatStatus::kBadValues: return "bad_values";
    case SiconosDatStatus::kReaderFailed: return "reader_failed";
  }
  return "unknown";
}

ChildLimits default_siconos_dat_limits() {
  ChildLimits l;
  l.wall_seconds = 120.0;
  l.cpu_seconds = 60.0;
  l.memory_bytes = std::size_t{4} << 30;
  return l;
}

namespace {

constexpr std::size_t kMaxFileBytes = std::size_t{1} << 31;   // 2 GiB of text: far beyond any FCLIB problem

// Whitespace-separated tokens of the file, scanned in order; every failure names the token's index.
class Scanner {
 public:
  explicit Scanner(std::string text) : text_(std::move(text)) {}

  // Counts tokens (one pass, no allocation per token).
  long long count_tokens() const {
    long long n = 0;
    bool in = false;
    for (char c : text_) {
      const bool ws = c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
      if (!ws && !in) ++n;
      in = !ws;
    }
    return n;
  }

  bool next(std::string& token) {
    while (pos_ < text_.size() && is_space(text_[pos_])) ++pos_;
    if (pos_ >= text_.size()) return false;
    const std::size_t start = pos_;
    while (pos_ < text_.size() && !is_space(text_[pos_])) ++pos_;
    token.assign(text_, start, pos_ - start);
    ++index_;
    return true;
  }
  long long index() const { return index_; }

 private:
  static bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f'; }
  std::string text_;
  std::size_t pos_ = 0;
  long long index_ = 0;
};

// The shape check's state: reads integers and doubles, records the first failure.
struct ShapeReader {
  explicit ShapeReader(Scanner& s) : scan(s) {}
  Scanner& scan;
  SiconosDatStatus status = SiconosDatStatus::kOk;
  std::string detail;
  std::string token;

  bool fail(SiconosDatStatus s, const std::string& what) {
    if (status == SiconosDatStatus::kOk) {
      status = s;
      detail = what;
    }
    return false;
  }
  bool integer(const char* what, long long& out) {
    if (!scan.next(token)) {
      return fail(SiconosDatStatus::kTruncated, std::string("the file ends where ") + what + " (an integer) should be");
    }
    errno = 0;
    char* end = nullptr;
    const long long v = std::strtoll(token.c_str(), &end, 10);
    if (errno != 0 || end == token.c_str() || *end != '\0' || v < -2147483647LL || v > 2147483647LL) {
      return fail(SiconosDatStatus::kUnreadable, "token " + std::to_string(scan.index()) + " '" + shorten(token) +
                                                     "' is not an integer (" + what + ")");
    }
    out = v;
    return true;
  }
  // `count` numbers (doubles) that are only counted and checked to be numbers.
  bool numbers(const char* what, long long count) {
    for (long long k = 0; k < count; ++k) {
      if (!scan.next(token)) {
        return fail(SiconosDatStatus::kTruncated, std::string("the file ends inside ") + what + " (" +
                                                      std::to_string(k) + " of " + std::to_string(count) +
                                                      " numbers present)");
      }
      char* end = nullptr;
      std::strtod(token.c_str(), &end);
      if (end == token.c_str() || *end != '\0') {
        return fail(SiconosDatStatus::kUnreadable, "token " + std::to_string(scan.index()) + " '" + shorten(token) +
                                                       "' is not a number (" + what + ")");
      }
    }
    return true;
  }
  static std::string shorten(const std::string& s) { return s.size() > 24 ? s.substr(0, 24) + "..." : s; }
};

bool read_text(const std::string& path, std::string& text, SiconosDatStatus& status, std::string& detail) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    status = SiconosDatStatus::kFileMissing;
    detail = "cannot open '" + path + "'";
    return false;
  }
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(0, std::ios::beg);
  if (size < 0 || static_cast<unsigned long long>(size) > kMaxFileBytes) {
    status = SiconosDatStatus::kUnreadable;
    detail = "file too large or not a regular file";
    return false;
  }
  text.resize(static_cast<std::size_t>(size));
  if (size > 0 && !in.read(&text[0], size)) {
    status = SiconosDatStatus::kUnreadable;
    detail = "read error";
    return false;
  }
  if (text.size() >= 8 && std::memcmp(text.data(), "\x89HDF\r\n\x1a\n", 8) == 0) {
    status = SiconosDatStatus::kUnreadable;
    detail = "an HDF5 file, not Siconos' text format (read it as FCLIB)";
    return false;
  }
  if (text.find('\0') != std::string::npos) {
    status = SiconosDatStatus::kUnreadable;
    detail = "binary data (a NUL byte), not Siconos' text format";
    return false;
  }
  return true;
}

SiconosDatStatus scan_shape(Scanner& scan, SiconosDatShape& shape, std::string& detail) {
  const long long tokens = scan.count_tokens();
  ShapeReader r(scan);
  long long v = 0;
  if (tokens == 0) {
    detail = "empty file";
    return SiconosDatStatus::kUnreadable;
  }
  if (!r.integer("the dimension", v)) {
    detail = r.detail;
    return r.status;
  }
  shape.dimension = static_cast<int>(v);
  if (shape.dimension != 3) {
    detail = "dimension " + std::to_string(shape.dimension) + " (only 3-D friction contact is supported)";
    return SiconosDatStatus::kUnsupportedDimension;
  }
  if (!r.integer("the number of contacts", v)) {
    detail = r.detail;
    return r.status;
  }
  if (v <= 0) {
    detail = "number of contacts " + std::to_string(v) + " (must be positive)";
    return SiconosDatStatus::kMalformedMatrix;
  }
  if (3 * v > tokens) {   // q alone needs 3m numbers: the file cannot hold this problem
    shape.contacts = static_cast<int>(v);
    detail = "number of contacts " + std::to_string(v) + " but only " + std::to_string(tokens) + " numbers in the file";
    return SiconosDatStatus::kTruncated;
  }
  shape.contacts = static_cast<int>(v);
  const long long n = 3 * v;
  long long storage = 0, s0 = 0, s1 = 0;
  if (!r.integer("the matrix storage", storage) || !r.integer("the matrix rows", s0) ||
      !r.integer("the matrix columns", s1)) {
    detail = r.detail;
    return r.status;
  }
  shape.storage = static_cast<int>(storage);
  shape.size0 = static_cast<int>(s0);
  shape.size1 = static_cast<int>(s1);
  if (storage != 0 && storage != 1) {
    detail = "matrix storage " + std::to_string(storage) + " (only 0 dense and 1 sparse block are supported)";
    return SiconosDatStatus::kUnsupportedStorage;
  }
  if (s0 != n || s1 != n) {
    detail = "W is " + std::to_string(s0) + " x " + std::to_string(s1) + ", expected 3 x " + std::to_string(v) +
             " contacts = " + std::to_string(n);
    return SiconosDatStatus::kMalformedMatrix;
  }
  long long numbers = 0;
  if (storage == 0) {
    long long r0 = 0, r1 = 0;
    if (!r.integer("the dense matrix rows", r0) || !r.integer("the dense matrix columns", r1)) {
      detail = r.detail;
      return r.status;
    }
    if (r0 != s0 || r1 != s1) {
      detail = "dense sizes " + std::to_string(r0) + " x " + std::to_string(r1) + " differ from the header's " +
               std::to_string(s0) + " x " + std::to_string(s1);
      return SiconosDatStatus::kMalformedMatrix;
    }
    if (!r.numbers("the dense matrix", n * n)) {
      detail = r.detail;
      return r.status;
    }
    numbers += n * n;
  } else {
    long long nbblocks = 0, bn0 = 0, bn1 = 0;
    if (!r.integer("the number of blocks", nbblocks)) {
      detail = r.detail;
      return r.status;
    }
    shape.blocks = static_cast<int>(nbblocks);
    if (nbblocks <= 0 || nbblocks > tokens) {
      detail = "number of blocks " + std::to_string(nbblocks) + " (must be between 1 and the file's size)";
      return SiconosDatStatus::kMalformedMatrix;
    }
    if (!r.integer("the number of block rows", bn0) || !r.integer("the number of block columns", bn1)) {
      detail = r.detail;
      return r.status;
    }
    if (bn0 <= 0 || bn0 > n || bn1 <= 0 || bn1 > n) {
      detail = "block rows " + std::to_string(bn0) + ", block columns " + std::to_string(bn1) + " (must be 1.." +
               std::to_string(n) + ")";
      return SiconosDatStatus::kMalformedMatrix;
    }
    std::vector<long long> size_rows(static_cast<std::size_t>(bn0)), size_cols(static_cast<std::size_t>(bn1));
    for (int which = 0; which < 2; ++which) {
      std::vector<long long>& cum = which == 0 ? size_rows : size_cols;
      long long prev = 0;
      for (std::size_t i = 0; i < cum.size(); ++i) {
        if (!r.integer(which == 0 ? "a cumulative block row size" : "a cumulative block column size", cum[i])) {
          detail = r.detail;
          return r.status;
        }
        if (cum[i] <= prev) {
          detail = std::string("cumulative block ") + (which == 0 ? "row" : "column") + " sizes not increasing at " +
                   std::to_string(i) + " (" + std::to_string(cum[i]) + " after " + std::to_string(prev) + ")";
          return SiconosDatStatus::kMalformedMatrix;
        }
        prev = cum[i];
      }
      if (prev != n) {
        detail = std::string("cumulative block ") + (which == 0 ? "row" : "column") + " sizes end at " +
                 std::to_string(prev) + ", not at " + std::to_string(n);
        return SiconosDatStatus::kMalformedMatrix;
      }
    }
    long long filled1 = 0, filled2 = 0;
    if (!r.integer("filled1", filled1) || !r.integer("filled2", filled2)) {
      detail = r.detail;
      return r.status;
    }
    if (filled1 < 1 || filled1 > bn0 + 1 || filled2 != nbblocks) {
      detail = "filled1 " + std::to_string(filled1) + " (must be 1.." + std::to_string(bn0 + 1) + "), filled2 " +
               std::to_string(filled2) + " (must equal the " + std::to_string(nbblocks) + " blocks)";
      return SiconosDatStatus::kMalformedMatrix;
    }
    std::vector<long long> row_first(static_cast<std::size_t>(filled1));
    for (std::size_t i = 0; i < row_first.size(); ++i) {
      if (!r.integer("a block row start (index1_data)", row_first[i])) {
        detail = r.detail;
        return r.status;
      }
      const long long lower = i == 0 ? 0 : row_first[i - 1];
      if ((i == 0 && row_first[i] != 0) || row_first[i] < lower || row_first[i] > nbblocks) {
        detail = "block row starts (index1_data) not increasing from 0 within the blocks at " + std::to_string(i);
        return SiconosDatStatus::kMalformedMatrix;
      }
    }
    if (row_first.back() != nbblocks) {
      detail = "block row starts (index1_data) end at " + std::to_string(row_first.back()) + ", not at the " +
               std::to_string(nbblocks) + " blocks";
      return SiconosDatStatus::kMalformedMatrix;
    }
    std::vector<long long> block_col(static_cast<std::size_t>(filled2));
    for (std::size_t k = 0; k < block_col.size(); ++k) {
      if (!r.integer("a block column (index2_data)", block_col[k])) {
        detail = r.detail;
        return r.status;
      }
      if (block_col[k] < 0 || block_col[k] >= bn1) {
        detail = "block " + std::to_string(k) + " in block column " + std::to_string(block_col[k]) + " (must be 0.." +
                 std::to_string(bn1 - 1) + ")";
        return SiconosDatStatus::kMalformedMatrix;
      }
    }
    for (long long row = 0; row + 1 < filled1; ++row) {
      std::set<long long> seen;
      const std::size_t ur = static_cast<std::size_t>(row);
      for (long long k = row_first[ur]; k < row_first[ur + 1]; ++k) {
        const long long col = block_col[static_cast<std::size_t>(k)];
        if (!seen.insert(col).second) {
          detail = "block row " + std::to_string(row) + " holds block column " + std::to_string(col) + " twice";
          return SiconosDatStatus::kMalformedMatrix;
        }
      }
    }
    for (long long row = 0; row + 1 < filled1; ++row) {
      const std::size_t ur = static_cast<std::size_t>(row);
      const long long rows = size_rows[ur] - (row == 0 ? 0 : size_rows[ur - 1]);
      for (long long k = row_first[ur]; k < row_first[ur + 1]; ++k) {
        const long long col = block_col[static_cast<std::size_t>(k)];
        const std::size_t uc = static_cast<std::size_t>(col);
        const long long cols = size_cols[uc] - (col == 0 ? 0 : size_cols[uc - 1]);
        long long number = 0;
        if (!r.integer("a block number", number)) {
          detail = r.detail;
          return r.status;
        }
        if (number != k) {
          detail = "block numbered " + std::to_string(number) + " where block " + std::to_string(k) + " is expected";
          return SiconosDatStatus::kMalformedMatrix;
        }
        if (!r.numbers("a block", rows * cols)) {
          detail = r.detail;
          return r.status;
        }
        numbers += 1 + rows * cols;
      }
    }
  }
  if (!r.numbers("q", n) || !r.numbers("mu", v)) {
    detail = r.detail;
    return r.status;
  }
  numbers += n + v;
  shape.numbers = numbers;
  return SiconosDatStatus::kOk;
}

// ---------------------------------------------------------------- problem <-> bytes (child to parent)
template <typename T>
void put(std::string& out, const T& v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof v);
}
template <typename T>
bool get(const std::string& in, std::size_t& pos, T& v) {
  if (pos + sizeof v > in.size()) return false;
  std::memcpy(&v, in.data() + pos, sizeof v);
  pos += sizeof v;
  return true;
}

std::string serialise(const FrictionContactProblem& p) {
  std::string out;
  const BlockSparseMatrix3& B = p.W_blocks;
  put(out, static_cast<std::int64_t>(p.contacts));
  put(out, static_cast<std::int64_t>(B.blocks.size()));
  for (int v : B.row_start) put(out, static_cast<std::int64_t>(v));
  for (int v : B.col) put(out, static_cast<std::int64_t>(v));
  for (const Mat3& b : B.blocks) out.append(reinterpret_cast<const char*>(b.data()), 9 * sizeof(double));
  out.append(reinterpret_cast<const char*>(p.q.data()), static_cast<std::size_t>(p.q.size()) * sizeof(double));
  out.append(reinterpret_cast<const char*>(p.mu.data()), p.mu.size() * sizeof(double));
  return out;
}

bool deserialise(const std::string& in, FrictionContactProblem& p) {
  std::size_t pos = 0;
  std::int64_t m = 0, nb = 0;
  if (!get(in, pos, m) || !get(in, pos, nb) || m <= 0 || nb < 0) return false;
  const std::size_t um = static_cast<std::size_t>(m), unb = static_cast<std::size_t>(nb);
  const std::size_t need = (um + 1 + unb) * sizeof(std::int64_t) + unb * 9 * sizeof(double) + 4 * um * sizeof(double);
  if (in.size() != pos + need) return false;
  p = FrictionContactProblem{};
  p.contacts = static_cast<int>(m);
  BlockSparseMatrix3& B = p.W_blocks;
  B.block_rows = static_cast<int>(m);
  B.row_start.resize(um + 1);
  B.col.resize(unb);
  B.blocks.resize(unb);
  for (std::size_t i = 0; i <= um; ++i) {
    std::int64_t v = 0;
    get(in, pos, v);
    B.row_start[i] = static_cast<int>(v);
  }
  for (std::size_t k = 0; k < unb; ++k) {
    std::int64_t v = 0;
    get(in, pos, v);
    B.col[k] = static_cast<int>(v);
  }
  for (std::size_t k = 0; k < unb; ++k) {
    std::memcpy(B.blocks[k].data(), in.data() + pos, 9 * sizeof(double));
    pos += 9 * sizeof(double);
  }
  p.q.resize(3 * static_cast<Eigen::Index>(m));
  std::memcpy(p.q.data(), in.data() + pos, 3 * um * sizeof(double));
  pos += 3 * um * sizeof(double);
  p.mu.resize(um);
  std::memcpy(p.mu.data(), in.data() + pos, um * sizeof(double));
  return true;
}

// Siconos' problem -> ours (in the child). Throws on an inconsistent result so that the parent hears why.
FrictionContactProblem convert(const ::FrictionContactProblem& sp, const SiconosDatShape& shape) {
  if (sp.dimension != 3 || sp.numberOfContacts != shape.contacts || !sp.M || !sp.q || !sp.mu) {
    throw std::runtime_error("Siconos read a problem other than the file's header announces");
  }
  const int m = sp.numberOfContacts;
  const int n = 3 * m;
  const NumericsMatrix& M = *sp.M;
  if (M.size0 != n || M.size1 != n) throw std::runtime_error("Siconos' W has other sizes than the header's");
  FrictionContactProblem p;
  p.contacts = m;
  if (M.storageType == NM_DENSE && M.matrix0) {
    p.W_blocks = to_block_sparse(Eigen::Map<const Eigen::MatrixXd>(M.matrix0, n, n));
  } else if (M.storageType == NM_SPARSE_BLOCK && M.matrix1) {
    const SparseBlockStructuredMatrix& S = *M.matrix1;
    std::vector<Eigen::Triplet<double>> t;
    for (std::size_t row = 0; row + 1 < S.filled1; ++row) {
      const int r0 = row == 0 ? 0 : static_cast<int>(S.blocksize0[row - 1]);
      const int rows = static_cast<int>(S.blocksize0[row]) - r0;
      for (std::size_t k = S.index1_data[row]; k < S.index1_data[row + 1]; ++k) {
        const std::size_t col = S.index2_data[k];
        const int c0 = col == 0 ? 0 : static_cast<int>(S.blocksize1[col - 1]);
        const int cols = static_cast<int>(S.blocksize1[col]) - c0;
        const double* blk = S.block[k];
        for (int c = 0; c < cols; ++c) {
          for (int a = 0; a < rows; ++a) t.emplace_back(r0 + a, c0 + c, blk[a + c * rows]);
        }
      }
    }
    p.W_blocks = triplets_to_block_sparse(m, t);
  } else {
    throw std::runtime_error("Siconos' W has an unexpected storage");
  }
  p.q = Eigen::Map<const Eigen::VectorXd>(sp.q, n);
  p.mu.assign(sp.mu, sp.mu + m);
  return p;
}

}  // namespace

SiconosDatStatus check_siconos_dat_shape(const std::string& path, SiconosDatShape& shape, std::string& detail) {
  shape = SiconosDatShape{};
  detail.clear();
  std::string text;
  SiconosDatStatus status = SiconosDatStatus::kOk;
  if (!read_text(path, text, status, detail)) return status;
  Scanner scan(std::move(text));
  return scan_shape(scan, shape, detail);
}

SiconosDatFile read_siconos_dat(const std::string& path, const ChildLimits& limits) {
  SiconosDatFile out;
  out.status = check_siconos_dat_shape(path, out.shape, out.detail);
  if (out.status != SiconosDatStatus::kOk) return out;
  const SiconosDatShape shape = out.shape;
  const ChildOutcome child = run_in_child(
      [&path, &shape]() -> std::string {
        ::FrictionContactProblem* sp = frictionContact_new_from_filename(path.c_str());
        if (!sp) throw std::runtime_error("frictionContact_new_from_filename returned NULL");
        const FrictionContactProblem p = convert(*sp, shape);
        frictionContactProblem_free(sp);
        return serialise(p);
      },
      limits);
  if (child.status != ChildStatus::kOk) {
    out.status = SiconosDatStatus::kReaderFailed;
    out.detail = "Siconos' reader: " + child.reason();
    return out;
  }
  if (!deserialise(child.payload, out.problem)) {
    out.status = SiconosDatStatus::kReaderFailed;
    out.detail = "the reader's child sent an incomplete problem";
    return out;
  }
  const ProblemStatus ps = validate(out.problem);
  if (ps != ProblemStatus::kOk) {
    out.status = ps == ProblemStatus::kNonFinite ? SiconosDatStatus::kBadValues : SiconosDatStatus::kMalformedMatrix;
    out.detail = std::string("the problem read is invalid: ") + to_string(ps);
    out.problem = FrictionContactProblem{};
    return out;
  }
  out.status = SiconosDatStatus::kOk;
  return out;
}

double siconos_dat_compute_error(const std::string& path, const Eigen::VectorXd& r) {
  SiconosDatShape shape;
  std::string detail;
  if (check_siconos_dat_shape(path, shape, detail) != SiconosDatStatus::kOk) return -1.0;
  if (r.size() != 3 * static_cast<Eigen::Index>(shape.contacts)) return -1.0;
  ::FrictionContactProblem* sp = frictionContact_new_from_filename(path.c_str());
  if (!sp) return -1.0;
  const int n = 3 * sp->numberOfContacts;
  Eigen::VectorXd z = r;
  Eigen::VectorXd w = Eigen::VectorXd::Zero(n);
  const double norm_q = Eigen::Map<const Eigen::VectorXd>(sp->q, n).norm();
  double error = -1.0;
  fc3d_compute_error(sp, z.data(), w.data(), 0.0, nullptr, norm_q, &error);
  frictionContactProblem_free(sp);
  return error;
}

}  // namespace crush
