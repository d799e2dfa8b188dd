// Friction-contact problems exported from our own runs (data/fclib/, written by `crushbench run` with
// output.export_fclib) solved by our Gauss-Seidel and by Siconos NSGS: both must reach 1e-8 on the
// Siconos error measure. The files: a step of the 10-cube stack (40 redundant contacts, singular W) and a
// step of a single grain jammed between the plates.
#include <algorithm>
#include <filesystem>

#include <gtest/gtest.h>

#include "reference/fclib_io.h"
#include "reference/siconos_fc3d.h"
#include "solver/dynamics/friction_contact.h"

namespace crush {
namespace {

std::vector<std::string> exported_files() {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(std::string(CRUSHBENCH_SOURCE_DIR) + "/data/fclib"))
    if (e.path().extension() == ".hdf5") out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

TEST(ExportedFclib, BothSolversReachTheTolerance) {
  const auto files = exported_files();
  ASSERT_GE(files.size(), 2u);
  for (const std::string& path : files) {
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
