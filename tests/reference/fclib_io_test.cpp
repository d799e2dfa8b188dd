#include "reference/fclib_io.h"

#include <cstdio>
#include <fstream>
#include <limits>
#include <vector>
#include <string>

#include <gtest/gtest.h>

#include "solver/common/rng.h"
#include "solver/dynamics/friction_contact.h"

namespace crush {
namespace {

const std::string kFclibDir = CRUSHBENCH_SOURCE_DIR "/../shared/fclib/";
const std::string kCapsules = kFclibDir + "Capsules-i125-1213.hdf5";
const std::string kPerioBox = kFclibDir + "LMGC_100_PR_PerioBox-i00361-60-03000.hdf5";
const std::string kBoxStacks = kFclibDir + "Box_Stacks-i0122-82-5.hdf5";

bool present(const std::string& path) {
  std::ifstream f(path);
  return f.good();
}

#define REQUIRE_FILE(path)                                                                        \
  if (!present(path)) GTEST_SKIP() << "FCLIB file " << (path) << " absent (shared data not beside the checkout)"

std::string temp_path(const std::string& name) {
  return std::string(CRUSHBENCH_BINARY_DIR) + "/fclib_io_test_" + name + ".hdf5";
}

TEST(FclibIo, MissingFileIsNamed) {
  FclibForm form{};
  EXPECT_EQ(probe_fclib("/nonexistent/none.hdf5", form), FclibStatus::kFileMissing);
  const FclibFile f = read_fclib("/nonexistent/none.hdf5");
  EXPECT_EQ(f.status, FclibStatus::kFileMissing);
  FrictionContactProblem p;
  EXPECT_EQ(read_fclib_local("/nonexistent/none.hdf5", p), FclibStatus::kFileMissing);
}

TEST(FclibIo, NonHdf5FileIsNamed) {
  const std::string path = temp_path("not_hdf5");
  {
    std::ofstream out(path);
    out << "this is not an HDF5 file\n";
  }
  EXPECT_EQ(read_fclib(path).status, FclibStatus::kNotHdf5);
  Eigen::VectorXd r;
  EXPECT_EQ(read_fclib_solution_reactions(path, r), FclibStatus::kNotHdf5);
  std::remove(path.c_str());
}

TEST(FclibIo, ReadsCapsulesLocal) {
  REQUIRE_FILE(kCapsules);
  const FclibFile f = read_fclib(kCapsules);
  ASSERT_EQ(f.status, FclibStatus::kOk) << to_string(f.status);
  EXPECT_EQ(f.form, FclibForm::kLocal);
  EXPECT_EQ(f.problem.contacts, 286);
  EXPECT_EQ(validate(f.problem), ProblemStatus::kOk);
  // This W is not symmetric: diagonal blocks differ from their transpose by up to 0.0094 against
  // |W|_max = 7.07 (measured; 1% of the entry concerned). The pattern is symmetric. Keep that as a fact,
  // since the local solver must accept it (tol::kLocalBlockAsymmetry).
  const Eigen::MatrixXd W = to_dense(f.problem.W_blocks);
  const double asym = (W - W.transpose()).cwiseAbs().maxCoeff() / W.cwiseAbs().maxCoeff();
  EXPECT_GT(asym, 1e-4);
  EXPECT_LT(asym, 1e-2);
}

TEST(FclibIo, ReadsPerioBoxLocal) {
  REQUIRE_FILE(kPerioBox);
  const FclibFile f = read_fclib(kPerioBox);
  ASSERT_EQ(f.status, FclibStatus::kOk) << to_string(f.status);
  EXPECT_EQ(f.form, FclibForm::kLocal);
  EXPECT_EQ(f.problem.contacts, 60);
  EXPECT_EQ(validate(f.problem), ProblemStatus::kOk);
}

TEST(FclibIo, ReadsBoxStacksGlobalAndConverts) {
  REQUIRE_FILE(kBoxStacks);
  const FclibFile f = read_fclib(kBoxStacks);
  ASSERT_EQ(f.status, FclibStatus::kOk) << to_string(f.status);
  EXPECT_EQ(f.form, FclibForm::kGlobal);
  ASSERT_GT(f.problem.contacts, 0);
  EXPECT_EQ(validate(f.problem), ProblemStatus::kOk);
  EXPECT_EQ(f.global.H.cols(), 3 * f.problem.contacts);
  // W = H^T M^-1 H against a dense check; q = H^T M^-1 f + w.
  const Eigen::MatrixXd M = Eigen::MatrixXd(f.global.M);
  const Eigen::MatrixXd H = Eigen::MatrixXd(f.global.H);
  const Eigen::MatrixXd W = H.transpose() * M.llt().solve(H);
  const Eigen::MatrixXd Wb = to_dense(f.problem.W_blocks);
  EXPECT_LT((W - Wb).norm(), 1e-10 * W.norm());
  const Eigen::VectorXd q = H.transpose() * M.llt().solve(f.global.f) + f.global.w;
  EXPECT_LT((q - f.problem.q).norm(), 1e-10 * (q.norm() + 1.0));
}

// The stored /solution of Capsules is r = 0 (see shared/fclib/README.md): reading it must work, and it is
// not a solution of the problem (its error is large), which is why tests compare error measures instead.
TEST(FclibIo, ReadsStoredSolutionWithoutExiting) {
  REQUIRE_FILE(kCapsules);
  Eigen::VectorXd r;
  const FclibStatus s = read_fclib_solution_reactions(kCapsules, r);
  if (s == FclibStatus::kNoSolution) GTEST_SKIP() << "no /solution/r in the file";
  ASSERT_EQ(s, FclibStatus::kOk);
  EXPECT_EQ(r.size(), 3 * 286);
}

TEST(FclibIo, WrittenFileWithoutSolutionReportsNoSolution) {
  Rng rng(1);
  FrictionContactProblem p;
  p.contacts = 2;
  p.W_dense = Eigen::MatrixXd::Identity(6, 6);
  p.q = Eigen::VectorXd::Constant(6, -1.0);
  p.mu = {0.3, 0.4};
  const std::string path = temp_path("nosolution");
  ASSERT_EQ(write_fclib_local(p, path), FclibStatus::kOk);
  Eigen::VectorXd r;
  EXPECT_EQ(read_fclib_solution_reactions(path, r), FclibStatus::kNoSolution);
  std::remove(path.c_str());
}

// Write, read back, identical: every block entry, q and mu bit for bit, and the block structure.
TEST(FclibIo, WriteReadRoundTripIsIdentical) {
  Rng rng(2024);
  const int m = 17;
  FrictionContactProblem p;
  p.contacts = m;
  p.W_blocks.block_rows = m;
  p.W_blocks.row_start.push_back(0);
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < m; ++j) {
      if (i == j || rng.uniform() < 0.2) {
        Mat3 blk;
        for (int k = 0; k < 9; ++k) blk.data()[k] = rng.uniform(-1.0, 1.0);
        if (i == j) blk = blk * blk.transpose() + Mat3::Identity();
        p.W_blocks.col.push_back(j);
        p.W_blocks.blocks.push_back(blk);
      }
    }
    p.W_blocks.row_start.push_back(static_cast<int>(p.W_blocks.blocks.size()));
  }
  p.q.resize(3 * m);
  for (int k = 0; k < 3 * m; ++k) p.q(k) = rng.uniform(-1.0, 1.0);
  for (int c = 0; c < m; ++c) p.mu.push_back(rng.uniform(0.0, 1.0));
  const std::string path = temp_path("roundtrip");
  ASSERT_EQ(write_fclib_local(p, path, "round trip", "crushbench test"), FclibStatus::kOk);
  // Writing twice to the same path replaces the file.
  ASSERT_EQ(write_fclib_local(p, path, "round trip", "crushbench test"), FclibStatus::kOk);
  const FclibFile back = read_fclib(path);
  ASSERT_EQ(back.status, FclibStatus::kOk);
  EXPECT_EQ(back.form, FclibForm::kLocal);
  EXPECT_EQ(back.title, "round trip");
  EXPECT_EQ(back.description, "crushbench test");
  ASSERT_EQ(back.problem.contacts, m);
  EXPECT_EQ(back.problem.q, p.q);
  EXPECT_EQ(back.problem.mu, p.mu);
  EXPECT_EQ(back.problem.W_blocks.row_start, p.W_blocks.row_start);
  EXPECT_EQ(back.problem.W_blocks.col, p.W_blocks.col);
  ASSERT_EQ(back.problem.W_blocks.blocks.size(), p.W_blocks.blocks.size());
  for (std::size_t k = 0; k < p.W_blocks.blocks.size(); ++k) EXPECT_EQ(back.problem.W_blocks.blocks[k], p.W_blocks.blocks[k]);
  std::remove(path.c_str());
}

// A random global problem: M SPD and sparse (block diagonal masses and inertias with couplings), H
// sparse (each contact touches one or two bodies).
FclibGlobalProblem random_global(Rng& rng, int bodies, int contacts) {
  const int n = 6 * bodies;
  std::vector<Eigen::Triplet<double>> tm, th;
  for (int b = 0; b < bodies; ++b) {
    Eigen::Matrix<double, 6, 6> A;
    for (int k = 0; k < 36; ++k) A.data()[k] = rng.uniform(-1.0, 1.0);
    const Eigen::Matrix<double, 6, 6> S = A * A.transpose() + 6.0 * Eigen::Matrix<double, 6, 6>::Identity();
    for (int i = 0; i < 6; ++i) {
      for (int j = 0; j < 6; ++j) tm.emplace_back(6 * b + i, 6 * b + j, S(i, j));
    }
  }
  for (int c = 0; c < contacts; ++c) {
    const int b1 = static_cast<int>(rng.uniform(0.0, bodies - 1e-9));
    const int b2 = (b1 + 1) % bodies;
    for (int a = 0; a < 3; ++a) {
      for (int i = 0; i < 6; ++i) {
        th.emplace_back(6 * b1 + i, 3 * c + a, rng.uniform(-1.0, 1.0));
        if (c % 2 == 0) th.emplace_back(6 * b2 + i, 3 * c + a, rng.uniform(-1.0, 1.0));
      }
    }
  }
  FclibGlobalProblem g;
  g.M.resize(n, n);
  g.M.setFromTriplets(tm.begin(), tm.end());
  g.H.resize(n, 3 * contacts);
  g.H.setFromTriplets(th.begin(), th.end());
  g.f.resize(n);
  for (int i = 0; i < n; ++i) g.f(i) = rng.uniform(-1.0, 1.0);
  g.w.resize(3 * contacts);
  for (int i = 0; i < 3 * contacts; ++i) g.w(i) = rng.uniform(-0.1, 0.1);
  for (int c = 0; c < contacts; ++c) g.mu.push_back(rng.uniform(0.1, 0.9));
  return g;
}

void expect_same_local(const FrictionContactProblem& a, const FrictionContactProblem& b) {
  ASSERT_EQ(a.contacts, b.contacts);
  const Eigen::MatrixXd Wa = to_dense(a.W_blocks), Wb = to_dense(b.W_blocks);
  EXPECT_LE((Wa - Wb).cwiseAbs().maxCoeff(), 1e-15 * Wa.cwiseAbs().maxCoeff());
  EXPECT_LE((a.q - b.q).cwiseAbs().maxCoeff(), 1e-15 * a.q.cwiseAbs().maxCoeff());
  EXPECT_EQ(a.mu, b.mu);
}

// Write the global form, read it back, convert both to the local form: the same W and q to 1e-15.
TEST(FclibIo, GlobalWriteReadRoundTrip) {
  Rng rng(77);
  const FclibGlobalProblem g = random_global(rng, 7, 11);
  FrictionContactProblem local;
  ASSERT_EQ(global_to_local(g, local), FclibStatus::kOk);
  const std::string path = temp_path("global_roundtrip");
  ASSERT_EQ(write_fclib_global(path, g, "global round trip", "crushbench bodies"), FclibStatus::kOk);
  ASSERT_EQ(write_fclib_global(path, g, "global round trip", "crushbench bodies"), FclibStatus::kOk);   // replaces
  FclibForm form{};
  ASSERT_EQ(probe_fclib(path, form), FclibStatus::kOk);
  EXPECT_EQ(form, FclibForm::kGlobal);
  const FclibFile back = read_fclib(path);
  ASSERT_EQ(back.status, FclibStatus::kOk) << to_string(back.status);
  EXPECT_EQ(back.form, FclibForm::kGlobal);
  EXPECT_EQ(back.title, "global round trip");
  EXPECT_EQ(back.description, "crushbench bodies");
  // The data themselves come back exactly.
  EXPECT_EQ(Eigen::MatrixXd(back.global.M), Eigen::MatrixXd(g.M));
  EXPECT_EQ(Eigen::MatrixXd(back.global.H), Eigen::MatrixXd(g.H));
  EXPECT_EQ(back.global.f, g.f);
  EXPECT_EQ(back.global.w, g.w);
  expect_same_local(local, back.problem);
  std::remove(path.c_str());
}

TEST(FclibIo, BoxStacksGlobalRewrittenReadsTheSame) {
  REQUIRE_FILE(kBoxStacks);
  const FclibFile f = read_fclib(kBoxStacks);
  ASSERT_EQ(f.status, FclibStatus::kOk);
  const std::string path = temp_path("boxstacks_rewritten");
  ASSERT_EQ(write_fclib_global(path, f.global, f.title, f.description), FclibStatus::kOk);
  const FclibFile back = read_fclib(path);
  ASSERT_EQ(back.status, FclibStatus::kOk) << to_string(back.status);
  expect_same_local(f.problem, back.problem);
  std::remove(path.c_str());
}

TEST(FclibIo, GlobalWriteRejectsInconsistentProblemsAndKeepsTheOldFile) {
  Rng rng(5);
  const FclibGlobalProblem good = random_global(rng, 3, 4);
  const std::string path = temp_path("global_keep");
  ASSERT_EQ(write_fclib_global(path, good), FclibStatus::kOk);
  std::vector<FclibGlobalProblem> bad(6, good);
  bad[0].f.resize(3);                              // f of the wrong size
  bad[1].w.resize(5);                              // w of the wrong size
  bad[2].mu.pop_back();                            // mu of the wrong size
  bad[3].mu[0] = -0.1;                             // negative friction
  bad[4].f(0) = std::numeric_limits<double>::quiet_NaN();
  bad[5].H.resize(bad[5].M.rows(), 7);             // H columns not a multiple of 3
  for (std::size_t k = 0; k < bad.size(); ++k) {
    EXPECT_EQ(write_fclib_global(path, bad[k]), FclibStatus::kWriteFailed) << k;
  }
  const FclibFile back = read_fclib(path);
  ASSERT_EQ(back.status, FclibStatus::kOk);
  EXPECT_EQ(back.global.f, good.f);
  EXPECT_EQ(write_fclib_global("/nonexistent/dir/x.hdf5", good), FclibStatus::kWriteFailed);
  std::remove(path.c_str());
}

TEST(FclibIo, WriteRejectsInvalidProblem) {
  FrictionContactProblem p;
  p.contacts = 2;
  p.q = Eigen::VectorXd::Zero(5);
  EXPECT_EQ(write_fclib_local(p, temp_path("invalid")), FclibStatus::kWriteFailed);
}

}  // namespace
}  // namespace crush

namespace crush {
namespace {

// A small body-form problem: 4 bodies, 9 contacts, some against a fixed wall.
FrictionContactProblem small_body_form(Rng& rng) {
  FrictionContactProblem p;
  const int nb = 4, m = 9;
  p.contacts = m;
  p.body_form.bodies = nb;
  for (int k = 0; k < nb; ++k) {
    Mat6 A = Mat6::Zero();
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) A(i, j) = rng.uniform(-1.0, 1.0);
    p.body_form.inverse_mass.push_back(A * A.transpose() + Mat6::Identity());
    p.body_form.inverse_mass.back() = 0.5 * (p.body_form.inverse_mass.back() + p.body_form.inverse_mass.back().transpose()).eval();
  }
  for (int c = 0; c < m; ++c) {
    const int a = c % nb, b = c % 3 == 0 ? -1 : (c + 1) % nb;
    Mat36 J0, J1;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 6; ++j) {
        J0(i, j) = rng.uniform(-1.0, 1.0);
        J1(i, j) = rng.uniform(-1.0, 1.0);
      }
    p.body_form.body.push_back({a, b});
    p.body_form.jacobian.push_back({J0, b >= 0 ? J1 : Mat36::Zero()});
  }
  p.q.resize(3 * m);
  for (int i = 0; i < 3 * m; ++i) p.q(i) = rng.uniform(-1.0, 1.0);
  p.mu.assign(static_cast<std::size_t>(m), 0.4);
  return p;
}

// The world's problems are written in the global form and read back as the same body form and W: the
// masses to 1e-12 relative (M is stored, the inverse is taken twice), the Jacobians and q exactly.
TEST(FclibIo, BodyFormRoundTripThroughTheGlobalForm) {
  Rng rng(5);
  const FrictionContactProblem p = small_body_form(rng);
  ASSERT_EQ(validate(p), ProblemStatus::kOk);
  FclibGlobalProblem g;
  ASSERT_EQ(body_form_to_global(p, g), FclibStatus::kOk);
  const std::string path = temp_path("body_form");
  ASSERT_EQ(write_fclib_global(path, g, "body form"), FclibStatus::kOk);
  const FclibFile back = read_fclib(path);
  std::remove(path.c_str());
  ASSERT_EQ(back.status, FclibStatus::kOk) << to_string(back.status);
  ASSERT_FALSE(back.problem.body_form.empty());
  const BodyForm& F = back.problem.body_form;
  ASSERT_EQ(F.bodies, p.body_form.bodies);
  for (int k = 0; k < F.bodies; ++k) {
    const Mat6& a = F.inverse_mass[static_cast<std::size_t>(k)];
    const Mat6& b = p.body_form.inverse_mass[static_cast<std::size_t>(k)];
    EXPECT_LE((a - b).cwiseAbs().maxCoeff(), 1e-12 * b.cwiseAbs().maxCoeff());
  }
  // The same bodies and blocks per contact (their order within a contact is the global form's row order).
  for (int c = 0; c < p.contacts; ++c) {
    const auto& bb = F.body[static_cast<std::size_t>(c)];
    const auto& pb = p.body_form.body[static_cast<std::size_t>(c)];
    const int swap = bb[0] == pb[0] ? 0 : 1;
    ASSERT_EQ(bb[static_cast<std::size_t>(swap)], pb[0]) << c;
    ASSERT_EQ(bb[static_cast<std::size_t>(1 - swap)], pb[1]) << c;
    EXPECT_EQ(F.jacobian[static_cast<std::size_t>(c)][static_cast<std::size_t>(swap)], p.body_form.jacobian[static_cast<std::size_t>(c)][0]);
    if (pb[1] >= 0) {
      EXPECT_EQ(F.jacobian[static_cast<std::size_t>(c)][static_cast<std::size_t>(1 - swap)], p.body_form.jacobian[static_cast<std::size_t>(c)][1]);
    }
  }
  EXPECT_EQ(back.problem.q, p.q);
  // Its W (from the dense global_to_local) equals the body form's.
  const Eigen::MatrixXd W = to_dense(to_block_sparse(p.body_form, p.contacts));
  EXPECT_LE((to_dense(back.problem.W_blocks) - W).cwiseAbs().maxCoeff(), 1e-12 * W.cwiseAbs().maxCoeff());
  // A problem without a body form has no global form.
  FrictionContactProblem local;
  local.contacts = p.contacts;
  local.W_blocks = to_block_sparse(p.body_form, p.contacts);
  local.q = p.q;
  local.mu = p.mu;
  EXPECT_EQ(body_form_to_global(local, g), FclibStatus::kWriteFailed);
}

// A global problem that is not a body form (M coupling two bodies, a contact on three bodies) keeps only
// its local form.
TEST(FclibIo, GlobalProblemsThatAreNotBodyFormsStayLocal) {
  Rng rng(6);
  const FrictionContactProblem p = small_body_form(rng);
  FclibGlobalProblem g;
  ASSERT_EQ(body_form_to_global(p, g), FclibStatus::kOk);
  FrictionContactProblem out;
  ASSERT_TRUE(global_to_body_form(g, out));
  FclibGlobalProblem coupled = g;
  coupled.M.coeffRef(0, 6) = 0.01;
  coupled.M.coeffRef(6, 0) = 0.01;
  EXPECT_FALSE(global_to_body_form(coupled, out));
  FclibGlobalProblem three = g;
  three.H.coeffRef(18, 0) = 1.0;   // contact 0 (bodies 0 and 1... or the wall) on body 3 as well
  three.H.coeffRef(12, 0) = 1.0;
  EXPECT_FALSE(global_to_body_form(three, out));
}

}  // namespace
}  // namespace crush
