// Coloured Gauss-Seidel (SweepOrder::kColoured) on our exported packed beds (data/fclib/, body form as the
// world assembles it): the same bits for 1, 2 and 3 threads after a fixed number of sweeps, on the
// fragmented CI bed (many colours split over the threads, the top plate in the overflow set) and on the
// deposited 100-grain bed.
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "reference/fclib_io.h"
#include "solver/dynamics/contact_colouring.h"
#include "solver/dynamics/friction_solver.h"

namespace crush {
namespace {

std::string exported(const std::string& name) { return std::string(CRUSHBENCH_SOURCE_DIR) + "/data/fclib/" + name; }

bool same_bits(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

TEST(ColouredFclib, SameBitsForAnyThreadCountOnThePackedBeds) {
  for (const char* name : {"packed_bed_ci_step7300.hdf5", "packed_bed_100_deposited_step4617.hdf5"}) {
    SCOPED_TRACE(name);
    const FclibFile f = read_fclib(exported(name));
    ASSERT_EQ(f.status, FclibStatus::kOk) << to_string(f.status);
    ASSERT_FALSE(f.problem.body_form.empty());
    const FrictionContactProblem& p = f.problem;
    // The colouring: no two contacts of a colour on one body, every contact once.
    const ContactColouring col = colour_contacts(p.body_form, p.contacts);
    std::vector<int> seen(static_cast<std::size_t>(p.contacts), 0), stamp(static_cast<std::size_t>(p.body_form.bodies), -1);
    for (int c : col.overflow) ++seen[static_cast<std::size_t>(c)];
    for (int k = 0; k < col.colours(); ++k)
      for (int i = col.colour_start[static_cast<std::size_t>(k)]; i < col.colour_start[static_cast<std::size_t>(k) + 1]; ++i) {
        const int c = col.order[static_cast<std::size_t>(i)];
        ++seen[static_cast<std::size_t>(c)];
        for (int b : p.body_form.body[static_cast<std::size_t>(c)]) {
          if (b < 0) continue;
          EXPECT_NE(stamp[static_cast<std::size_t>(b)], k);
          stamp[static_cast<std::size_t>(b)] = k;
        }
      }
    for (int c = 0; c < p.contacts; ++c) ASSERT_EQ(seen[static_cast<std::size_t>(c)], 1) << c;

    FrictionSolverOptions o;
    o.order = SweepOrder::kColoured;
    o.tolerance = 0.0;   // exactly max_sweeps sweeps
    o.max_sweeps = 20;
    Eigen::VectorXd r1, u1;
    const FrictionSolverResult a = solve_friction_contact(p, o, r1, u1);
    ASSERT_EQ(a.status, FrictionSolveStatus::kMaxSweeps) << to_string(a.status);
    ASSERT_EQ(a.sweeps, 20);
    for (int threads : {2, 3}) {
      o.threads = threads;
      Eigen::VectorXd r, u;
      const FrictionSolverResult b = solve_friction_contact(p, o, r, u);
      EXPECT_EQ(b.sweeps, a.sweeps);
      EXPECT_EQ(b.local_not_converged, a.local_not_converged);
      EXPECT_TRUE(same_bits(r, r1)) << threads << " threads";
      EXPECT_EQ(std::memcmp(&b.error, &a.error, sizeof(double)), 0) << threads << " threads";
    }
  }
}

}  // namespace
}  // namespace crush
