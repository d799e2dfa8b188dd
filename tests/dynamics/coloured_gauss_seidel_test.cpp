// SweepOrder::kColoured (friction_contact.h) and its colouring (contact_colouring.h): the colouring is a
// partition with no two contacts of a colour on one body, the hub bodies' contacts serial; the solve gives
// the same bits for 1, 2 and 3 threads and converges on an analytic case; degenerate cases (no contact,
// one, all on one body, the local form) reduce to the serial orders bit for bit.
#include <cstring>
#include <vector>

#include <gtest/gtest.h>

#include "dynamics/friction_test_problems.h"
#include "solver/common/rng.h"
#include "solver/dynamics/contact_colouring.h"
#include "solver/dynamics/friction_contact.h"
#include "solver/dynamics/friction_solver.h"

namespace crush {
namespace {

using test::local_form_of;
using test::random_body_form;

bool same_bits(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

// Every contact in exactly one colour or in the overflow set; no two contacts of a colour on one body;
// the overflow set exactly the contacts of hub bodies; each colour and the overflow set in contact order.
void expect_valid_colouring(const BodyForm& F, int m, const ContactColouring& col, int hub_degree) {
  std::vector<int> seen(static_cast<std::size_t>(m), 0);
  std::vector<int> degree(static_cast<std::size_t>(F.bodies), 0);
  for (int c = 0; c < m; ++c)
    for (int b : F.body[static_cast<std::size_t>(c)])
      if (b >= 0) ++degree[static_cast<std::size_t>(b)];
  auto on_hub = [&](int c) {
    for (int b : F.body[static_cast<std::size_t>(c)])
      if (b >= 0 && degree[static_cast<std::size_t>(b)] > hub_degree) return true;
    return false;
  };
  ASSERT_EQ(col.colour_start.front(), 0);
  ASSERT_EQ(col.colour_start.back(), static_cast<int>(col.order.size()));
  std::vector<int> stamp(static_cast<std::size_t>(F.bodies), -1);
  for (int k = 0; k < col.colours(); ++k) {
    EXPECT_GT(col.colour_size(k), 0) << "colour " << k << " empty";
    for (int i = col.colour_start[static_cast<std::size_t>(k)]; i < col.colour_start[static_cast<std::size_t>(k) + 1]; ++i) {
      const int c = col.order[static_cast<std::size_t>(i)];
      ASSERT_GE(c, 0);
      ASSERT_LT(c, m);
      ++seen[static_cast<std::size_t>(c)];
      EXPECT_FALSE(on_hub(c)) << c;
      if (i > col.colour_start[static_cast<std::size_t>(k)]) {
        EXPECT_LT(col.order[static_cast<std::size_t>(i) - 1], c);
      }
      for (int b : F.body[static_cast<std::size_t>(c)]) {
        if (b < 0) continue;
        EXPECT_NE(stamp[static_cast<std::size_t>(b)], k) << "colour " << k << " has two contacts on body " << b;
        stamp[static_cast<std::size_t>(b)] = k;
      }
    }
  }
  for (std::size_t i = 0; i < col.overflow.size(); ++i) {
    const int c = col.overflow[i];
    ++seen[static_cast<std::size_t>(c)];
    EXPECT_TRUE(on_hub(c)) << c;
    if (i > 0) {
      EXPECT_LT(col.overflow[i - 1], c);
    }
  }
  for (int c = 0; c < m; ++c) EXPECT_EQ(seen[static_cast<std::size_t>(c)], 1) << "contact " << c;
}

// A random body form with a hub: body 0 (a "plate") carries `hub_contacts` extra contacts with the others.
FrictionContactProblem random_with_hub(Rng& rng, int bodies, int contacts, int hub_contacts) {
  FrictionContactProblem p = random_body_form(rng, bodies, contacts + hub_contacts, 0.5);
  for (int i = 0; i < hub_contacts; ++i) {
    auto& b = p.body_form.body[static_cast<std::size_t>(contacts + i)];
    const int other = 1 + i % (bodies - 1);
    b = {other, 0};
    // Jacobian of body 0: reuse the block of the other side with the opposite sign (any valid block).
    p.body_form.jacobian[static_cast<std::size_t>(contacts + i)][1] = -p.body_form.jacobian[static_cast<std::size_t>(contacts + i)][0];
  }
  // q = H^T v_free again (feasible), for the new bodies of the hub contacts.
  Eigen::VectorXd v_free(6 * bodies);
  for (int i = 0; i < 6 * bodies; ++i) v_free(i) = rng.uniform(-1.0, 1.0);
  for (int b = 0; b < bodies; ++b) v_free(6 * b + 2) -= 1.0;
  for (int c = 0; c < p.contacts; ++c) {
    Vec3 q = Vec3::Zero();
    for (int s = 0; s < 2; ++s) {
      const int b = p.body_form.body[static_cast<std::size_t>(c)][static_cast<std::size_t>(s)];
      if (b >= 0) q += p.body_form.jacobian[static_cast<std::size_t>(c)][static_cast<std::size_t>(s)] * v_free.segment<6>(6 * b);
    }
    p.q.segment<3>(3 * c) = q;
  }
  return p;
}

TEST(ContactColouring, PartitionWithoutSharedBodiesAndHubsSerial) {
  Rng rng(21);
  for (int trial = 0; trial < 6; ++trial) {
    const int bodies = 20 + 40 * trial, contacts = 3 * bodies, hub = trial % 2 == 0 ? 0 : 150;
    const FrictionContactProblem p = random_with_hub(rng, bodies, contacts, hub);
    ASSERT_EQ(validate(p), ProblemStatus::kOk);
    for (int hub_degree : {kColouringHubDegree, 8, 0}) {
      SCOPED_TRACE(testing::Message() << "trial " << trial << " hub_degree " << hub_degree);
      const ContactColouring col = colour_contacts(p.body_form, p.contacts, hub_degree);
      expect_valid_colouring(p.body_form, p.contacts, col, hub_degree);
      if (hub > 0 && hub_degree == kColouringHubDegree) {
        EXPECT_TRUE(col.hub[0]);
        EXPECT_GE(static_cast<int>(col.overflow.size()), hub);
      }
      if (hub_degree > 0) {
        EXPECT_LE(col.colours(), 2 * hub_degree - 1);   // greedy's bound
      }
    }
  }
}

TEST(ContactColouring, DegenerateCases) {
  BodyForm none;
  none.bodies = 3;
  none.inverse_mass.assign(3, Mat6::Identity());
  const ContactColouring empty = colour_contacts(none, 0);
  EXPECT_EQ(empty.colours(), 0);
  EXPECT_TRUE(empty.order.empty());
  EXPECT_TRUE(empty.overflow.empty());

  Rng rng(5);
  FrictionContactProblem one = random_body_form(rng, 2, 1, 0.3);
  const ContactColouring c1 = colour_contacts(one.body_form, 1);
  EXPECT_EQ(c1.colours(), 1);
  EXPECT_EQ(c1.order, std::vector<int>{0});

  // All contacts on one body with the ground: one colour per contact in contact order (up to the hub
  // degree), or all in the overflow set beyond it.
  for (int m : {10, kColouringHubDegree + 1}) {
    FrictionContactProblem star = random_body_form(rng, 1, m, 0.3);
    const ContactColouring c = colour_contacts(star.body_form, m);
    expect_valid_colouring(star.body_form, m, c, kColouringHubDegree);
    if (m <= kColouringHubDegree) {
      EXPECT_EQ(c.colours(), m);
      EXPECT_TRUE(c.overflow.empty());
    } else {
      EXPECT_EQ(c.colours(), 0);
      EXPECT_EQ(static_cast<int>(c.overflow.size()), m);
    }
  }
}

FrictionSolverOptions coloured(int threads, double tolerance, int max_sweeps) {
  FrictionSolverOptions o;
  o.order = SweepOrder::kColoured;
  o.threads = threads;
  o.tolerance = tolerance;
  o.max_sweeps = max_sweeps;
  return o;
}

TEST(ColouredGaussSeidel, SameBitsForAnyThreadCount) {
  // Large enough that the colours are split over threads (kMinParallelColourSize is 64 contacts), with a
  // hub body in the overflow set; a fixed number of sweeps and a converged solve, plain and relaxed.
  Rng rng(31);
  const FrictionContactProblem p = random_with_hub(rng, 400, 900, 100);
  ASSERT_EQ(validate(p), ProblemStatus::kOk);
  const ContactColouring col = colour_contacts(p.body_form, p.contacts);
  ASSERT_GT(col.colours(), 1);
  ASSERT_GE(col.colour_size(0), 128);   // split over the threads
  ASSERT_FALSE(col.overflow.empty());
  for (double relaxation : {1.0, 1.3}) {
    for (int sweeps : {7, 60}) {
      SCOPED_TRACE(testing::Message() << "relaxation " << relaxation << " sweeps " << sweeps);
      Eigen::VectorXd r1, u1;
      FrictionSolverOptions o1 = coloured(1, 1e-7, sweeps);
      o1.relaxation = relaxation;
      const FrictionSolverResult a = solve_friction_contact(p, o1, r1, u1);
      ASSERT_TRUE(a.status == FrictionSolveStatus::kConverged || a.status == FrictionSolveStatus::kMaxSweeps)
          << to_string(a.status);
      for (int threads : {2, 3}) {
        FrictionSolverOptions o = o1;
        o.threads = threads;
        Eigen::VectorXd r, u;
        const FrictionSolverResult b = solve_friction_contact(p, o, r, u);
        EXPECT_EQ(b.status, a.status) << threads;
        EXPECT_EQ(b.sweeps, a.sweeps) << threads;
        EXPECT_EQ(b.local_not_converged, a.local_not_converged) << threads;
        EXPECT_TRUE(same_bits(r, r1)) << threads << " threads: r differs";
        EXPECT_TRUE(same_bits(u, u1)) << threads << " threads: u differs";
        EXPECT_EQ(std::memcmp(&b.error, &a.error, sizeof(double)), 0) << threads;
      }
    }
  }
}

TEST(ColouredGaussSeidel, ConvergesOnAnalyticColumns) {
  // 40 columns of 4 point masses (translation only) on the ground, contact i of a column between its mass
  // i-1 and mass i (mass -1: the ground), every mass falling at v with a sideways drift w_j <= mu v (per
  // column): all contacts stick, the masses stop, and contact i carries the momentum of the 4 - i masses
  // above it, r_i = (4 - i) m (v, -w_j, 0) in its frame (normal up, t1 along the drift). The colouring is
  // red-black (2 colours of 80, split over the threads). Solved to 1e-10 on fc3d_error, every r within
  // 1e-8 relative of the exact one, the same bits on 1 and 2 threads.
  constexpr int kColumns = 40, kHeight = 4, n = kColumns * kHeight;
  const double mass = 2.0, v = 1.5, mu = 0.5;
  FrictionContactProblem p;
  p.contacts = n;
  BodyForm& F = p.body_form;
  F.bodies = n;
  Mat6 im = Mat6::Identity();
  im.topLeftCorner<3, 3>() /= mass;
  F.inverse_mass.assign(static_cast<std::size_t>(n), im);
  Mat36 up = Mat36::Zero();   // rows: n = z, t1 = x, t2 = y
  up(0, 2) = 1.0;
  up(1, 0) = 1.0;
  up(2, 1) = 1.0;
  p.q = Eigen::VectorXd::Zero(3 * n);
  std::vector<Vec3> exact;
  for (int j = 0; j < kColumns; ++j) {
    const double w = 0.7 * mu * v * (j % 5) / 4.0;
    for (int i = 0; i < kHeight; ++i) {
      const int c = j * kHeight + i;
      F.body.push_back({c, i > 0 ? c - 1 : -1});
      F.jacobian.push_back({up, i > 0 ? Mat36(-up) : Mat36::Zero()});
      // Relative free velocity: zero between masses of a column, (-v, w, 0) against the ground.
      if (i == 0) p.q.segment<3>(3 * c) = Vec3(-v, w, 0.0);
      exact.push_back((kHeight - i) * mass * Vec3(v, -w, 0.0));
    }
  }
  p.mu.assign(static_cast<std::size_t>(n), mu);
  ASSERT_EQ(validate(p), ProblemStatus::kOk);
  const ContactColouring col = colour_contacts(F, n);
  ASSERT_EQ(col.colours(), 2);
  EXPECT_EQ(col.colour_size(0), n / 2);

  Eigen::VectorXd r1;
  for (int threads : {1, 2}) {
    Eigen::VectorXd r, u;
    const FrictionSolverResult res = solve_friction_contact(p, coloured(threads, 1e-10, 10000), r, u);
    ASSERT_EQ(res.status, FrictionSolveStatus::kConverged) << res.error;
    EXPECT_LE(res.error, 1e-10);
    EXPECT_DOUBLE_EQ(fc3d_error(p, r), res.error);
    for (int c = 0; c < n; ++c)
      EXPECT_LE((r.segment<3>(3 * c) - exact[static_cast<std::size_t>(c)]).norm(), 1e-8 * exact[static_cast<std::size_t>(c)].norm())
          << "contact " << c;
    if (threads == 1) {
      r1 = r;
    } else {
      EXPECT_TRUE(same_bits(r, r1));
    }
  }
}

TEST(ColouredGaussSeidel, DegenerateCasesAreTheSerialOrders) {
  Rng rng(41);
  // No contact.
  FrictionContactProblem none;
  none.body_form.bodies = 2;
  none.body_form.inverse_mass.assign(2, Mat6::Identity());
  Eigen::VectorXd r, u;
  FrictionSolverResult res = solve_friction_contact(none, coloured(2, 1e-8, 100), r, u);
  EXPECT_EQ(res.status, FrictionSolveStatus::kConverged);
  EXPECT_EQ(r.size(), 0);

  // One contact, and all contacts on one body (one colour each, in contact order; beyond the hub degree
  // all in the overflow set, in contact order): the coloured sequence is the symmetric order, bit for bit.
  for (int m : {1, 12, kColouringHubDegree + 8}) {
    SCOPED_TRACE(m);
    const FrictionContactProblem p = random_body_form(rng, 1, m, 0.4);
    FrictionSolverOptions sym = coloured(1, 1e-9, 5000);
    sym.order = SweepOrder::kSymmetric;
    Eigen::VectorXd rs, us, rc, uc;
    const FrictionSolverResult a = solve_friction_contact(p, sym, rs, us);
    const FrictionSolverResult b = solve_friction_contact(p, coloured(2, 1e-9, 5000), rc, uc);
    EXPECT_EQ(a.status, b.status);
    EXPECT_EQ(a.sweeps, b.sweeps);
    EXPECT_TRUE(same_bits(rs, rc));
  }

  // The local form has no bodies: kColoured runs the symmetric order.
  const FrictionContactProblem p = local_form_of(random_body_form(rng, 8, 30, 0.5));
  FrictionSolverOptions sym = coloured(1, 1e-9, 5000);
  sym.order = SweepOrder::kSymmetric;
  Eigen::VectorXd rs, us, rc, uc;
  const FrictionSolverResult a = solve_friction_contact(p, sym, rs, us);
  const FrictionSolverResult b = solve_friction_contact(p, coloured(2, 1e-9, 5000), rc, uc);
  EXPECT_EQ(a.sweeps, b.sweeps);
  EXPECT_TRUE(same_bits(rs, rc));

  // Threads must be positive.
  res = solve_friction_contact(p, coloured(0, 1e-9, 10), r, u);
  EXPECT_EQ(res.status, FrictionSolveStatus::kInvalidInput);
}

TEST(ColouredGaussSeidel, HubDegreeZeroIsTheSymmetricOrderBitForBit) {
  // Every contact in the overflow set: the coloured code runs contact order forward and backward, i.e.
  // the symmetric order, with the same arithmetic (relaxed too).
  Rng rng(71);
  const FrictionContactProblem p = random_with_hub(rng, 200, 500, 70);
  for (double relaxation : {1.0, 1.4}) {
    GaussSeidelOptions o;
    o.tolerance = 1e-9;
    o.max_sweeps = 300;
    o.relaxation = relaxation;
    o.order = SweepOrder::kSymmetric;
    Eigen::VectorXd rs, us, rc, uc;
    const GaussSeidelResult a = solve_gauss_seidel(p, o, rs, us);
    o.order = SweepOrder::kColoured;
    o.colouring_hub_degree = 0;
    o.threads = 2;
    const GaussSeidelResult b = solve_gauss_seidel(p, o, rc, uc);
    EXPECT_EQ(b.colours, 0);
    EXPECT_EQ(b.overflow_contacts, p.contacts);
    EXPECT_EQ(a.status, b.status);
    EXPECT_EQ(a.sweeps, b.sweeps);
    EXPECT_EQ(a.full_error_checks, b.full_error_checks);
    EXPECT_TRUE(same_bits(rs, rc)) << relaxation;
    EXPECT_TRUE(same_bits(us, uc)) << relaxation;
    EXPECT_EQ(std::memcmp(&a.error, &b.error, sizeof(double)), 0);
  }
}

TEST(ColouredGaussSeidel, ThreadsDoNotChangeTheSerialOrders) {
  Rng rng(51);
  const FrictionContactProblem p = random_with_hub(rng, 300, 700, 80);
  for (SweepOrder order : {SweepOrder::kForward, SweepOrder::kSymmetric}) {
    FrictionSolverOptions o = coloured(1, 1e-8, 300);
    o.order = order;
    Eigen::VectorXd r1, u1, r2, u2;
    const FrictionSolverResult a = solve_friction_contact(p, o, r1, u1);
    o.threads = 2;
    const FrictionSolverResult b = solve_friction_contact(p, o, r2, u2);
    EXPECT_EQ(a.sweeps, b.sweeps);
    EXPECT_TRUE(same_bits(r1, r2)) << to_string(order);
  }
}

TEST(ColouredGaussSeidel, ProxNewtonWarmUpSameBitsForAnyThreadCount) {
  Rng rng(61);
  const FrictionContactProblem p = random_with_hub(rng, 300, 700, 80);
  FrictionSolverOptions o = coloured(1, 1e-8, 1000);
  o.method = FrictionMethod::kProxNewton;
  o.max_newton_iterations = 30;
  Eigen::VectorXd r1, u1, r2, u2;
  const FrictionSolverResult a = solve_friction_contact(p, o, r1, u1);
  o.threads = 2;
  const FrictionSolverResult b = solve_friction_contact(p, o, r2, u2);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.sweeps, b.sweeps);
  EXPECT_EQ(a.newton_iterations, b.newton_iterations);
  EXPECT_TRUE(same_bits(r1, r2));
}

}  // namespace
}  // namespace crush
