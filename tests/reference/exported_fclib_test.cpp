// Friction-contact problems exported from our own runs (data/fclib/, written by `crushbench run` with
// output.export_fclib; data/fclib/README.md says which run and step each is). Every file reads back with
// its body form (the world's own factored W). Two small ones are solved to 1e-8 by our Gauss-Seidel and by
// Siconos NSGS: a step of the 10-cube stack (40 redundant contacts, singular W) and a step of a single
// grain jammed between the plates. The packed-bed steps are the hard cases of the performance profile
// (crushbench fclib-profile; not every solver reaches 1e-8 there within its limits, so no test asks it),
// except the CI bed's step 6250, which prox Newton solves to 1e-8 in about 20 Newton iterations.
#include <algorithm>
#include <filesystem>

#include <gtest/gtest.h>

#include "reference/fclib_io.h"
#include "reference/siconos_fc3d.h"
#include "solver/dynamics/friction_contact.h"
#include "solver/dynamics/friction_solver.h"

namespace crush {
namespace {

std::vector<std::string> exported_files() {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(std::string(CRUSHBENCH_SOURCE_DIR) + "/data/fclib"))
    if (e.path().extension() == ".hdf5") out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

std::string exported(const std::string& name) { return std::string(CRUSHBENCH_SOURCE_DIR) + "/data/fclib/" + name; }

TEST(ExportedFclib, EveryFileReadsWithItsBodyForm) {
  const auto files = exported_files();
  ASSERT_GE(files.size(), 7u);
  for (const std::string& path : files) {
    SCOPED_TRACE(path);
    const FclibFile f = read_fclib(path);
    ASSERT_EQ(f.status, FclibStatus::kOk) << to_string(f.status);
    ASSERT_GT(f.problem.contacts, 0);
    EXPECT_EQ(validate(f.problem), ProblemStatus::kOk);
    if (f.form == FclibForm::kGlobal) {
      EXPECT_FALSE(f.problem.body_form.empty());
    }
  }
}

TEST(ExportedFclib, ProxNewtonSolvesACappedStepOfTheCiBed) {
  const FclibFile f = read_fclib(exported("packed_bed_ci_step6250.hdf5"));
  ASSERT_EQ(f.status, FclibStatus::kOk);
  FrictionSolverOptions o;
  o.method = FrictionMethod::kProxNewton;
  o.tolerance = 1e-8;
  Eigen::VectorXd r, u;
  const FrictionSolverResult res = solve_friction_contact(f.problem, o, r, u);
  EXPECT_EQ(res.status, FrictionSolveStatus::kConverged) << to_string(res.status);
  EXPECT_LE(fc3d_error(f.problem, r), 1e-8);
  EXPECT_LT(res.newton_iterations, 100);
}

TEST(ExportedFclib, BothSolversReachTheTolerance) {
  for (const std::string& path : {exported("single_grain_jammed_step9000.hdf5"), exported("stack10_step60.hdf5")}) {
    SCOPED_TRACE(path);
    const FclibFile f = read_fclib(path);
    ASSERT_EQ(f.status, FclibStatus::kOk) << to_string(f.status);
    ASSERT_GT(f.problem.contacts, 0);
    GaussSeidelOptions go;
    go.tolerance = 1e-8;
    go.max_sweeps = 200000;
    Eigen::VectorXd r, u;
    const GaussSeidelResult ours = solve_gauss_seidel(f.problem, go, r, u);
    EXPECT_EQ(ours.status, GaussSeidelStatus::kConverged);
    EXPECT_LE(fc3d_error(f.problem, r), 1e-8);
    SiconosOptions so;
    so.tolerance = 1e-8;
    so.max_iterations = 200000;
    so.full_error_evaluation = true;
    so.storage = SiconosStorage::kSparseBlock;
    Eigen::VectorXd rs, us;
    const SiconosResult theirs = solve_with_siconos(f.problem, so, rs, us);
    EXPECT_EQ(theirs.status, SiconosStatus::kConverged) << to_string(theirs.status);
    EXPECT_LE(fc3d_error(f.problem, rs), 1.01e-8);
  }
}

}  // namespace
}  // namespace crush
