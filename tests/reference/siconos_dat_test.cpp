// Siconos' text format (reference/siconos_dat.h): the shared problems of ../shared/fclib/siconos-dat/
// read through Siconos numerics 4.4 in a child process and converted to our block-sparse local form,
// checked against the sizes the files state and against Siconos' own fc3d_compute_error on its own
// reading of the same file (1e-12 relative); synthetic files for the format's details; bad files (missing,
// empty, garbage, binary, truncated, wrong dimension, malformed matrix, bad values) give their named
// status and never end the test process.
#include "reference/siconos_dat.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "reference/fclib_io.h"
#include "solver/common/rng.h"
#include "solver/dynamics/friction_contact.h"

namespace crush {
namespace {

const std::string kDatDir = CRUSHBENCH_SOURCE_DIR "/../shared/fclib/siconos-dat/";

std::vector<std::string> shared_dat_files() {
  std::vector<std::string> out;
  std::error_code ec;
  for (std::filesystem::directory_iterator it(kDatDir, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->path().extension() == ".dat") out.push_back(it->path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

#define REQUIRE_SHARED_DAT(files)                                                                        \
  do {                                                                                                   \
    if ((files).empty()) {                                                                               \
      GTEST_SKIP() << "Siconos .dat files absent: " << kDatDir << " (shared data not beside the checkout)"; \
    }                                                                                                    \
  } while (false)

std::string temp_path(const std::string& name) {
  return std::string(CRUSHBENCH_BINARY_DIR) + "/siconos_dat_test_" + name + ".dat";
}

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = temp_path(name);
  std::ofstream out(path, std::ios::binary);
  out << text;
  return path;
}

std::string basename(const std::string& path) { return std::filesystem::path(path).filename().string(); }

// A dense problem in Siconos' text format: W column-major as Siconos reads it into its dense storage.
std::string dense_text(int m, const std::vector<double>& w_colmajor, const std::vector<double>& q,
                       const std::vector<double>& mu) {
  std::ostringstream s;
  s.precision(17);
  const int n = 3 * m;
  s << "3\n" << m << "\n0\n" << n << "\n" << n << "\n" << n << "\t" << n << "\n";
  for (double v : w_colmajor) s << v << " ";
  s << "\n";
  for (double v : q) s << v << " ";
  s << "\n";
  for (double v : mu) s << v << " ";
  s << "\n";
  return s.str();
}

// One contact, W = [[4,1,0],[2,5,0],[0,0,6]] (not symmetric, so the storage order shows).
std::string one_contact_text() {
  return dense_text(1, {4, 2, 0, 1, 5, 0, 0, 0, 6}, {-1.0, 0.5, 0.25}, {0.3});
}

// A 2-contact sparse-block problem with blocks (0,0), (0,1), (1,1) numbered 0, 1, 2.
std::string sbm_text(const std::string& tweak = "") {
  std::ostringstream s;
  s << "3\n2\n1\n6\n6\n";
  s << "3\n2\n2\n3 6\n3 6\n3\n3\n0 2 3\n";
  s << (tweak == "bad_column" ? "0 5 1\n" : "0 1 1\n");
  s << (tweak == "bad_number" ? "7\n" : "0\n") << "2 0 0 0 2 0 0 0 2\n";
  s << "1\n0.5 0 0 0 0 0 0 0 0\n";
  s << "2\n3 0 0 0 3 0 0 0 3\n";
  if (tweak == "truncated") return s.str();
  s << "-1 0 0 -2 0.1 0\n0.5 0.4\n";
  return s.str();
}

TEST(SiconosDat, SyntheticDenseIsReadColumnMajor) {
  const std::string path = write_temp("dense1", one_contact_text());
  const SiconosDatFile f = read_siconos_dat(path);
  ASSERT_EQ(f.status, SiconosDatStatus::kOk) << f.detail;
  EXPECT_EQ(f.shape.dimension, 3);
  EXPECT_EQ(f.shape.contacts, 1);
  EXPECT_EQ(f.shape.storage, 0);
  ASSERT_EQ(f.problem.contacts, 1);
  ASSERT_EQ(f.problem.W_blocks.nonzero_blocks(), 1);
  const Mat3& W = f.problem.W_blocks.blocks[0];
  EXPECT_EQ(W(0, 0), 4.0);
  EXPECT_EQ(W(1, 0), 2.0);   // the second number of the file is row 1, column 0
  EXPECT_EQ(W(0, 1), 1.0);
  EXPECT_EQ(W(1, 1), 5.0);
  EXPECT_EQ(W(2, 2), 6.0);
  EXPECT_EQ(f.problem.q(0), -1.0);
  EXPECT_EQ(f.problem.q(2), 0.25);
  EXPECT_EQ(f.problem.mu[0], 0.3);
  std::remove(path.c_str());
}

TEST(SiconosDat, SyntheticSparseBlockKeepsItsBlocks) {
  const std::string path = write_temp("sbm", sbm_text());
  const SiconosDatFile f = read_siconos_dat(path);
  ASSERT_EQ(f.status, SiconosDatStatus::kOk) << f.detail;
  EXPECT_EQ(f.shape.storage, 1);
  EXPECT_EQ(f.shape.blocks, 3);
  ASSERT_EQ(f.problem.contacts, 2);
  // Blocks (0,0), (0,1) and (1,1); (1,0) is absent.
  EXPECT_EQ(f.problem.W_blocks.nonzero_blocks(), 3);
  const Eigen::MatrixXd W = to_dense(f.problem.W_blocks);
  EXPECT_EQ(W(0, 0), 2.0);
  EXPECT_EQ(W(0, 3), 0.5);
  EXPECT_EQ(W(3, 0), 0.0);
  EXPECT_EQ(W(4, 4), 3.0);
  EXPECT_EQ(f.problem.q(3), -2.0);
  EXPECT_EQ(f.problem.mu[1], 0.4);
  std::remove(path.c_str());
}

// Every shared file: read, the contacts and matrix sizes the file states, the stored blocks kept, and
// our error measure on the converted problem equal to Siconos' fc3d_compute_error on Siconos' own
// reading of the file, at a random r and at an approximate solution.
TEST(SiconosDat, SharedFilesMatchTheirSizesAndSiconosError) {
  const auto files = shared_dat_files();
  REQUIRE_SHARED_DAT(files);
  // Contacts of the files the shared README names with one count.
  const std::map<std::string, int> stated = {
      {"Confeti-ex03-Fc3D-SBM.dat", 54}, {"Confeti-ex13-Fc3D-SBM.dat", 107}, {"Confeti-ex13-4contact-Fc3D-SBM.dat", 4},
      {"OneObject-i100000-316.hdf5.dat", 25}, {"OneObject-i1028-138.hdf5.dat", 23}, {"NESpheres_10_1.dat", 9}};
  EXPECT_GE(files.size(), 20u);
  Rng rng(11);
  for (const std::string& path : files) {
    SCOPED_TRACE(path);
    const SiconosDatFile f = read_siconos_dat(path);
    ASSERT_EQ(f.status, SiconosDatStatus::kOk) << f.detail;
    const int m = f.problem.contacts;
    EXPECT_EQ(m, f.shape.contacts);
    EXPECT_EQ(f.shape.size0, 3 * m);
    EXPECT_EQ(f.shape.size1, 3 * m);
    EXPECT_EQ(f.problem.W_blocks.block_rows, m);
    EXPECT_EQ(f.problem.q.size(), 3 * m);
    EXPECT_EQ(static_cast<int>(f.problem.mu.size()), m);
    EXPECT_EQ(validate(f.problem), ProblemStatus::kOk);
    if (f.shape.storage == 1) {
      // Every stored block is kept; only missing diagonal blocks may be added.
      EXPECT_GE(f.problem.W_blocks.nonzero_blocks(), f.shape.blocks);
      EXPECT_LE(f.problem.W_blocks.nonzero_blocks(), f.shape.blocks + m);
    }
    const auto it = stated.find(basename(path));
    if (it != stated.end()) {
      EXPECT_EQ(m, it->second);
    }

    Eigen::VectorXd r(3 * m);
    for (int c = 0; c < m; ++c) {
      r(3 * c) = rng.uniform(0.0, 1.0);
      r(3 * c + 1) = rng.uniform(-0.3, 0.3);
      r(3 * c + 2) = rng.uniform(-0.3, 0.3);
    }
    GaussSeidelOptions go;
    go.tolerance = 1e-4;
    go.max_sweeps = 2000;
    Eigen::VectorXd rs, us;
    solve_gauss_seidel(f.problem, go, rs, us);
    for (const Eigen::VectorXd* x : {&r, &rs}) {
      const double theirs = siconos_dat_compute_error(path, *x);
      const double ours = fc3d_error(f.problem, *x);
      ASSERT_GE(theirs, 0.0);
      // 1e-12 relative; an error at the round-off level (small problems that one sweep solves exactly,
      // error ~1e-16) differs in its own rounding (u = W r + q summed in another order), so the bound
      // has an absolute floor of 1e-15 (about 5 machine epsilons of the normalised residual).
      EXPECT_NEAR(ours, theirs, 1e-12 * theirs + 1e-15) << "ours " << ours << " Siconos " << theirs;
      if (x == &r) {
        EXPECT_GT(theirs, 1e-3);   // the random r is far from a solution: the strict 1e-12 applies
      }
    }
  }
}

// The same problem stored dense and sparse-block (Siconos' FC3D_Example1 pair) converts to the same W.
TEST(SiconosDat, DenseAndSparseBlockFilesOfOneProblemAgree) {
  const std::string dense = kDatDir + "FC3D_Example1.dat";
  const std::string sbm = kDatDir + "FC3D_Example1_SBM.dat";
  if (!std::ifstream(dense).good() || !std::ifstream(sbm).good()) GTEST_SKIP() << "FC3D_Example1 files absent";
  const SiconosDatFile a = read_siconos_dat(dense);
  const SiconosDatFile b = read_siconos_dat(sbm);
  ASSERT_EQ(a.status, SiconosDatStatus::kOk) << a.detail;
  ASSERT_EQ(b.status, SiconosDatStatus::kOk) << b.detail;
  EXPECT_EQ(a.shape.storage, 0);
  EXPECT_EQ(b.shape.storage, 1);
  EXPECT_EQ(to_dense(a.problem.W_blocks), to_dense(b.problem.W_blocks));
  EXPECT_EQ(a.problem.q, b.problem.q);
  EXPECT_EQ(a.problem.mu, b.problem.mu);
}

struct BadFile {
  const char* name;
  std::string text;
  SiconosDatStatus expected;
};

class SiconosDatBadFiles : public ::testing::TestWithParam<int> {};

std::vector<BadFile> bad_files() {
  const std::string good = one_contact_text();
  std::string nan_q = dense_text(1, {4, 2, 0, 1, 5, 0, 0, 0, 6}, {-1.0, 0.5, 0.25}, {0.3});
  nan_q.replace(nan_q.rfind("-1 "), 2, "nan");
  return {
      {"empty", "", SiconosDatStatus::kUnreadable},
      {"spaces", "  \n\t\n", SiconosDatStatus::kUnreadable},
      {"garbage", "hello world, not a problem\n", SiconosDatStatus::kUnreadable},
      {"binary", std::string("3\n1\n\0\x01\x02", 7), SiconosDatStatus::kUnreadable},
      {"hdf5_signature", std::string("\x89HDF\r\n\x1a\n rest", 13), SiconosDatStatus::kUnreadable},
      {"dimension2", "2\n1\n0\n2\n2\n2 2\n1 0 0 1\n1 1\n0.3\n", SiconosDatStatus::kUnsupportedDimension},
      {"dimension_float", "3.5\n1\n", SiconosDatStatus::kUnreadable},
      {"contacts_zero", "3\n0\n0\n0\n0\n", SiconosDatStatus::kMalformedMatrix},
      {"contacts_negative", "3\n-4\n", SiconosDatStatus::kMalformedMatrix},
      {"contacts_huge", "3\n100000000\n0\n300000000\n300000000\n", SiconosDatStatus::kTruncated},
      {"storage2", "3\n1\n2\n3\n3\n", SiconosDatStatus::kUnsupportedStorage},
      {"size_mismatch", "3\n1\n0\n6\n6\n6 6\n", SiconosDatStatus::kMalformedMatrix},
      {"dense_sizes_differ", "3\n1\n0\n3\n3\n3 2\n", SiconosDatStatus::kMalformedMatrix},
      {"truncated_header", "3\n", SiconosDatStatus::kTruncated},
      {"truncated_matrix", good.substr(0, good.find("0 0 6")), SiconosDatStatus::kTruncated},
      {"truncated_mu", good.substr(0, good.rfind('\n', good.size() - 2) + 1), SiconosDatStatus::kTruncated},
      {"word_in_matrix", "3\n1\n0\n3\n3\n3 3\n1 0 0 0 one 0 0 0 1\n0 0 0\n0.3\n", SiconosDatStatus::kUnreadable},
      {"nan_q", nan_q, SiconosDatStatus::kBadValues},
      {"negative_mu", dense_text(1, {4, 2, 0, 1, 5, 0, 0, 0, 6}, {-1.0, 0.5, 0.25}, {-0.3}),
       SiconosDatStatus::kBadValues},
      {"sbm_bad_column", sbm_text("bad_column"), SiconosDatStatus::kMalformedMatrix},
      {"sbm_bad_number", sbm_text("bad_number"), SiconosDatStatus::kMalformedMatrix},
      {"sbm_truncated", sbm_text("truncated"), SiconosDatStatus::kTruncated},
      {"sbm_no_blocks", "3\n1\n1\n3\n3\n0\n", SiconosDatStatus::kMalformedMatrix},
      {"sbm_sizes_not_increasing", "3\n2\n1\n6\n6\n1\n2\n2\n3 3\n3 6\n", SiconosDatStatus::kMalformedMatrix},
      {"sbm_sizes_wrong_end", "3\n2\n1\n6\n6\n1\n2\n2\n3 5\n3 6\n", SiconosDatStatus::kMalformedMatrix},
      {"sbm_filled2_mismatch", "3\n1\n1\n3\n3\n1\n1\n1\n3\n3\n2\n2\n", SiconosDatStatus::kMalformedMatrix},
      {"sbm_row_start_beyond", "3\n1\n1\n3\n3\n1\n1\n1\n3\n3\n2\n1\n0 4\n", SiconosDatStatus::kMalformedMatrix},
      {"sbm_duplicate_block", "3\n1\n1\n3\n3\n2\n1\n1\n3\n3\n2\n2\n0 2\n0 0\n", SiconosDatStatus::kMalformedMatrix},
  };
}

TEST_P(SiconosDatBadFiles, NamedStatusNeverACrash) {
  const BadFile b = bad_files()[static_cast<std::size_t>(GetParam())];
  SCOPED_TRACE(b.name);
  const std::string path = write_temp(std::string("bad_") + b.name, b.text);
  const SiconosDatFile f = read_siconos_dat(path);
  EXPECT_EQ(f.status, b.expected) << to_string(f.status) << ": " << f.detail;
  EXPECT_FALSE(f.detail.empty());
  EXPECT_EQ(f.detail.find('\n'), std::string::npos) << "one line: " << f.detail;
  EXPECT_EQ(f.problem.contacts, 0);
  std::remove(path.c_str());
}

INSTANTIATE_TEST_SUITE_P(Cases, SiconosDatBadFiles, ::testing::Range(0, static_cast<int>(bad_files().size())));

// A reader child that does not come back (here: killed at once by a wall limit of 1 us) is a named
// reader failure with the child's reason, not a crash or a hang of the caller.
TEST(SiconosDat, ReaderChildFailureIsNamed) {
  const std::string path = write_temp("reader_fails", one_contact_text());
  ChildLimits l = default_siconos_dat_limits();
  l.wall_seconds = 1e-6;
  const SiconosDatFile f = read_siconos_dat(path, l);
  EXPECT_EQ(f.status, SiconosDatStatus::kReaderFailed);
  EXPECT_NE(f.detail.find("wall-time"), std::string::npos) << f.detail;
  EXPECT_EQ(f.problem.contacts, 0);
  std::remove(path.c_str());
}

TEST(SiconosDat, MissingFileIsNamed) {
  const SiconosDatFile f = read_siconos_dat("/nonexistent/none.dat");
  EXPECT_EQ(f.status, SiconosDatStatus::kFileMissing);
  EXPECT_LT(siconos_dat_compute_error("/nonexistent/none.dat", Eigen::VectorXd::Zero(3)), 0.0);
}

TEST(SiconosDat, SharedFileCutShortIsTruncated) {
  const auto files = shared_dat_files();
  REQUIRE_SHARED_DAT(files);
  for (const char* name : {"Capsules-i101-404.dat", "Confeti-ex03-Fc3D-SBM.dat"}) {
    SCOPED_TRACE(name);
    std::ifstream in(kDatDir + name, std::ios::binary);
    if (!in) continue;
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string text = ss.str();
    // Cut in the middle of the numbers, at a line end so that no half number remains.
    const std::size_t cut = text.find('\n', text.size() / 2);
    const std::string path = write_temp("cut", text.substr(0, cut));
    const SiconosDatFile f = read_siconos_dat(path);
    EXPECT_EQ(f.status, SiconosDatStatus::kTruncated) << f.detail;
    std::remove(path.c_str());
  }
}

TEST(SiconosDat, ErrorOfWrongSizeReactionsIsNegative) {
  const std::string path = write_temp("dense_err", one_contact_text());
  EXPECT_LT(siconos_dat_compute_error(path, Eigen::VectorXd::Zero(6)), 0.0);
  EXPECT_GE(siconos_dat_compute_error(path, Eigen::VectorXd::Zero(3)), 0.0);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace crush
