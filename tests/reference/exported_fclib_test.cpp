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
  ASSERT_GE(files.size(), 9u);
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

// Step 6432 of the CI bed (154 points, before the grains break): the augmented Lagrangian alone creeps
// (its error still ~1e-5 after 3000 Newton iterations, measured), because De Saxce's term converges only
// linearly; with Anderson acceleration of its outer iteration it reaches 1e-8 (in 486 Newton iterations,
// measured). The test gives each 1500 iterations.
TEST(ExportedFclib, AndersonAccelerationSolvesAStepTheAugmentedLagrangianCreepsOn) {
  const FclibFile f = read_fclib(exported("packed_bed_ci_step6432.hdf5"));
  ASSERT_EQ(f.status, FclibStatus::kOk);
  ASSERT_FALSE(f.problem.body_form.empty());
  FrictionSolverOptions o;
  o.method = FrictionMethod::kProxNewton;
  o.body_inner = BodyInnerSolver::kPrimalAugmentedLagrangian;
  o.tolerance = 1e-8;
  o.max_newton_iterations = 1500;
  Eigen::VectorXd r, u;
  o.anderson_memory = 0;
  const FrictionSolverResult plain = solve_friction_contact(f.problem, o, r, u);
  EXPECT_EQ(plain.status, FrictionSolveStatus::kMaxNewtonIterations) << to_string(plain.status);
  EXPECT_GT(plain.error, 1e-6);
  EXPECT_EQ(plain.anderson_steps + plain.anderson_rejections, 0);
  o.anderson_memory = 5;
  const FrictionSolverResult aa = solve_friction_contact(f.problem, o, r, u);
  EXPECT_EQ(aa.status, FrictionSolveStatus::kConverged) << to_string(aa.status);
  EXPECT_LE(fc3d_error(f.problem, r), 1e-8);
  EXPECT_GT(aa.anderson_steps, 0);
  EXPECT_LT(aa.newton_iterations, 1000);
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

// Step 4340 of seed 4's CI bed loaded with prox Newton at 1e-6 (a step before the first fracture that the
// run left at its 200-Newton cap): the hybrid that switches once to the augmented Lagrangian still sits at
// ~1e-5 after 3000 Newton iterations, because the augmented Lagrangian's outer iteration wanders there
// (measured); cycling back to Alart-Curnier when it stagnates converges to 1e-6 in about 300 (measured 278).
// Each gets 1500.
TEST(ExportedFclib, CyclingHybridSolvesAStepTheOneSwitchHybridCapsOn) {
  const FclibFile f = read_fclib(exported("packed_bed_ci_prox_seed4_step4340.hdf5"));
  ASSERT_EQ(f.status, FclibStatus::kOk);
  ASSERT_FALSE(f.problem.body_form.empty());
  FrictionSolverOptions o;
  o.method = FrictionMethod::kProxNewton;
  o.tolerance = 1e-6;
  o.max_newton_iterations = 1500;
  Eigen::VectorXd r, u;
  o.hybrid_cycle = false;
  const FrictionSolverResult once = solve_friction_contact(f.problem, o, r, u);
  EXPECT_EQ(once.status, FrictionSolveStatus::kMaxNewtonIterations) << to_string(once.status);
  EXPECT_GT(once.error, 1e-6);
  EXPECT_EQ(once.phase_switches, 0);
  o.hybrid_cycle = true;
  const FrictionSolverResult cycled = solve_friction_contact(f.problem, o, r, u);
  EXPECT_EQ(cycled.status, FrictionSolveStatus::kConverged) << to_string(cycled.status);
  EXPECT_LE(fc3d_error(f.problem, r), 1e-6);
  EXPECT_GT(cycled.phase_switches, 0);
  EXPECT_LT(cycled.newton_iterations, 1000);
}

}  // namespace
}  // namespace crush
