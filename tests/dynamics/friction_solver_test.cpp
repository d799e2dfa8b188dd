#include "solver/dynamics/friction_solver.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "dynamics/friction_test_problems.h"
#include "solver/common/rng.h"

namespace crush {
namespace {

using test::local_form_of;
using test::random_body_form;

// r in K_mu for every contact (to rounding).
void expect_in_cone(const FrictionContactProblem& p, const Eigen::VectorXd& r) {
  for (int c = 0; c < p.contacts; ++c) {
    EXPECT_GE(r(3 * c), 0.0);
    EXPECT_LE(std::hypot(r(3 * c + 1), r(3 * c + 2)), p.mu[static_cast<std::size_t>(c)] * r(3 * c) * (1 + 1e-12) + 1e-300);
  }
}

TEST(FrictionSolver, MethodNamesRoundTrip) {
  ASSERT_EQ(friction_methods().size(), 2u);
  for (FrictionMethod m : friction_methods()) {
    FrictionMethod back{};
    ASSERT_TRUE(friction_method_from_string(to_string(m), back));
    EXPECT_EQ(back, m);
  }
  FrictionMethod out{};
  EXPECT_FALSE(friction_method_from_string("newton", out));
  EXPECT_STREQ(to_string(FrictionSolveStatus::kLineSearchStalled), "line_search_stalled");
  EXPECT_STREQ(to_string(FrictionSolveStatus::kFactorisationFailed), "factorisation_failed");
  EXPECT_STREQ(to_string(FrictionSolveStatus::kMaxNewtonIterations), "max_newton_iterations");
}

TEST(FrictionSolver, BodyFormIsTheSameMatrixAsItsLocalForm) {
  // W = H M^-1 H^T assembled block by block against the dense product, to 1e-14 relative.
  Rng rng(3);
  const FrictionContactProblem p = random_body_form(rng, 5, 14, 0.5);
  ASSERT_EQ(validate(p), ProblemStatus::kOk);
  const int nv = 6 * p.body_form.bodies;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(3 * p.contacts, nv), Minv = Eigen::MatrixXd::Zero(nv, nv);
  for (int c = 0; c < p.contacts; ++c)
    for (int i = 0; i < 2; ++i) {
      const int b = p.body_form.body[static_cast<std::size_t>(c)][static_cast<std::size_t>(i)];
      if (b >= 0) H.block<3, 6>(3 * c, 6 * b) += p.body_form.jacobian[static_cast<std::size_t>(c)][static_cast<std::size_t>(i)];
    }
  for (int b = 0; b < p.body_form.bodies; ++b) Minv.block<6, 6>(6 * b, 6 * b) = p.body_form.inverse_mass[static_cast<std::size_t>(b)];
  const Eigen::MatrixXd W = H * Minv * H.transpose();
  const Eigen::MatrixXd Wb = to_dense(to_block_sparse(p.body_form, p.contacts));
  EXPECT_LE((W - Wb).cwiseAbs().maxCoeff(), 1e-14 * W.cwiseAbs().maxCoeff());
  // u = W r + q through both forms.
  const Eigen::VectorXd r = Eigen::VectorXd::Constant(3 * p.contacts, 0.1);
  Eigen::VectorXd u1, u2;
  compute_velocity(p, r, u1);
  compute_velocity(local_form_of(p), r, u2);
  EXPECT_LE((u1 - u2).norm(), 1e-13 * u1.norm());
}

TEST(FrictionSolver, GaussSeidelGivesTheSameIteratesInBothForms) {
  // The one Gauss-Seidel loop over the two operators: same sweep count, r equal to rounding (1e-10
  // relative after hundreds of sweeps; the forms differ only in the order of the floating-point sums).
  Rng rng(7);
  for (int trial = 0; trial < 5; ++trial) {
    const FrictionContactProblem p = random_body_form(rng, 6, 20, rng.uniform(0.2, 0.8));
    for (SweepOrder order : {SweepOrder::kForward, SweepOrder::kSymmetric}) {
      FrictionSolverOptions o;
      o.tolerance = 1e-9;
      o.max_sweeps = 20000;
      o.order = order;
      Eigen::VectorXd rb, ub, rl, ul;
      const FrictionSolverResult b = solve_friction_contact(p, o, rb, ub);
      const FrictionSolverResult l = solve_friction_contact(local_form_of(p), o, rl, ul);
      ASSERT_EQ(b.status, FrictionSolveStatus::kConverged) << trial;
      ASSERT_EQ(l.status, FrictionSolveStatus::kConverged) << trial;
      EXPECT_NEAR(b.sweeps, l.sweeps, 1) << trial;
      EXPECT_LE((rb - rl).norm(), 1e-6 * rb.norm()) << trial;
      EXPECT_LE(b.error, 1e-9);
      EXPECT_DOUBLE_EQ(fc3d_error(p, rb), b.error);
    }
  }
}

TEST(FrictionSolver, ProxNewtonConvergesTightlyInBothForms) {
  // 1e-10 on the Siconos measure for random multibody problems, including singular W (more contacts than
  // dofs) and large friction.
  Rng rng(11);
  for (int trial = 0; trial < 12; ++trial) {
    const FrictionContactProblem p = random_body_form(rng, 4 + trial % 4, 10 + 3 * trial, rng.uniform(0.1, 1.0));
    for (int form = 0; form < 2; ++form) {
      const FrictionContactProblem q = form == 0 ? p : local_form_of(p);
      for (BodyInnerSolver inner :
           {BodyInnerSolver::kHybrid, BodyInnerSolver::kAlartCurnier, BodyInnerSolver::kPrimalAugmentedLagrangian}) {
        if (form == 1 && inner != BodyInnerSolver::kHybrid) continue;   // the local form has one inner solver
        FrictionSolverOptions o;
        o.method = FrictionMethod::kProxNewton;
        o.body_inner = inner;
        o.tolerance = 1e-10;
        o.max_newton_iterations = 2000;
        Eigen::VectorXd r, u;
        const FrictionSolverResult res = solve_friction_contact(q, o, r, u);
        ASSERT_EQ(res.status, FrictionSolveStatus::kConverged)
            << "trial " << trial << " form " << form << " inner " << static_cast<int>(inner) << " error " << res.error;
        EXPECT_LE(res.error, 1e-10);
        EXPECT_DOUBLE_EQ(fc3d_error(q, r), res.error);
        Eigen::VectorXd u_check;
        compute_velocity(q, r, u_check);
        EXPECT_LE((u - u_check).norm(), 1e-12 * (1.0 + u.norm()));
        expect_in_cone(q, r);
      }
    }
  }
}

// The local form's Newton systems reuse the previous pivot order (klu_refactor) and check each such solve's
// backward error: the solves still converge tightly, most factorisations after the first are
// refactorisations, and the counts add up (the first factorisation of a solve is always a fresh one).
// A rejected refactorisation is factorised afresh: with refactor_tolerance 0 (every inexact solve rejected)
// the iterates are bit for bit those without reuse (refactor_tolerance < 0).
TEST(FrictionSolver, ProxNewtonLocalFormReusesThePivotOrder) {
  Rng rng(17);
  long long refactorisations = 0, rejections = 0, factorisations = 0, rejected_at_zero = 0;
  for (int trial = 0; trial < 16; ++trial) {
    const FrictionContactProblem p =
        local_form_of(random_body_form(rng, 3 + trial % 5, 8 + 4 * trial, rng.uniform(0.1, 1.5)));
    FrictionSolverOptions o;
    o.method = FrictionMethod::kProxNewton;
    o.tolerance = 1e-10;
    o.max_newton_iterations = 2000;
    o.warmup_sweeps = trial % 2 == 0 ? 50 : 2;   // short warm-ups leave more active-set changes to Newton
    Eigen::VectorXd r, u;
    const FrictionSolverResult res = solve_friction_contact(p, o, r, u);
    ASSERT_EQ(res.status, FrictionSolveStatus::kConverged) << "trial " << trial << " error " << res.error;
    EXPECT_DOUBLE_EQ(fc3d_error(p, r), res.error);
    expect_in_cone(p, r);
    if (res.factorisations > 0) {
      EXPECT_LE(res.refactorisations + res.refactor_rejections, res.factorisations - 1) << trial;
    } else {
      EXPECT_EQ(res.refactorisations + res.refactor_rejections, 0);
    }
    refactorisations += res.refactorisations;
    rejections += res.refactor_rejections;
    factorisations += res.factorisations;

    o.refactor_tolerance = -1.0;
    Eigen::VectorXd r_fresh, u_fresh;
    const FrictionSolverResult fresh = solve_friction_contact(p, o, r_fresh, u_fresh);
    ASSERT_EQ(fresh.status, FrictionSolveStatus::kConverged) << trial;
    EXPECT_EQ(fresh.refactorisations + fresh.refactor_rejections, 0);
    // Rounding-level differences in the directions: the same convergence, not the same last digits.
    // The directions differ at rounding level, which a semismooth Newton can amplify into a different
    // path (measured on these 16: the same count on 12, 3 more or fewer on two, 15 against 27 on one).
    o.refactor_tolerance = 0.0;
    Eigen::VectorXd r_zero, u_zero;
    const FrictionSolverResult zero = solve_friction_contact(p, o, r_zero, u_zero);
    EXPECT_EQ(r_zero, r_fresh) << trial;
    EXPECT_EQ(zero.error, fresh.error) << trial;
    EXPECT_EQ(zero.newton_iterations, fresh.newton_iterations) << trial;
    EXPECT_EQ(zero.refactorisations + zero.refactor_rejections, std::max(0, zero.factorisations - 1)) << trial;
    rejected_at_zero += zero.refactor_rejections;
  }
  EXPECT_GT(refactorisations, factorisations / 2);
  EXPECT_GT(rejections, 0);   // the check does reject some (9 of 240 here), and those solves converge too
  EXPECT_GT(rejected_at_zero, factorisations / 2);
}

TEST(FrictionSolver, ProxNewtonSolvesARedundantStackThatStallsGaussSeidel) {
  // A column of 8 unit cubes on the ground, 4 corner contacts per face (24 of 96 normal directions
  // independent: W has a large null space), pressed by a downward drift. Gauss-Seidel needs thousands of
  // sweeps for 1e-10; the Newton method gets there in a few dozen iterations.
  FrictionContactProblem p;
  const int cubes = 8;
  BodyForm& F = p.body_form;
  F.bodies = cubes;
  for (int b = 0; b < cubes; ++b) {
    Mat6 im = Mat6::Zero();
    im.topLeftCorner<3, 3>() = Mat3::Identity();             // mass 1
    im.bottomRightCorner<3, 3>() = Mat3::Identity() * 6.0;   // unit cube: I = 1/6
    F.inverse_mass.push_back(im);
  }
  for (int b = 0; b < cubes; ++b)
    for (int k = 0; k < 4; ++k) {
      const Vec3 corner(k % 2 ? 0.5 : -0.5, k / 2 ? 0.5 : -0.5, -0.5);   // bottom face of cube b
      auto block = [](const Vec3& arm, double sign) {
        Mat36 J;
        for (int d = 0; d < 3; ++d) {
          const Vec3 dir = sign * Vec3::Unit(d == 0 ? 2 : d - 1);   // n = z, t1 = x, t2 = y
          J.block<1, 3>(d, 0) = dir.transpose();
          J.block<1, 3>(d, 3) = arm.cross(dir).transpose();
        }
        return J;
      };
      const Vec3 top_corner(corner.x(), corner.y(), 0.5);
      F.body.push_back({b, b > 0 ? b - 1 : -1});
      F.jacobian.push_back({block(corner, 1.0), b > 0 ? block(top_corner, -1.0) : Mat36::Zero()});
    }
  p.contacts = 4 * cubes;
  p.q = Eigen::VectorXd::Zero(3 * p.contacts);
  for (int c = 0; c < 4; ++c) p.q(3 * c) = -1.0;   // only the ground contacts close: each cube falls as one
  // Every cube carries its own weight: all contacts feel the drift through the bodies.
  Eigen::VectorXd v_free = Eigen::VectorXd::Zero(6 * cubes);
  for (int b = 0; b < cubes; ++b) v_free(6 * b + 2) = -1.0;
  for (int c = 0; c < p.contacts; ++c) {
    Vec3 q = F.jacobian[static_cast<std::size_t>(c)][0] * v_free.segment<6>(6 * F.body[static_cast<std::size_t>(c)][0]);
    if (F.body[static_cast<std::size_t>(c)][1] >= 0)
      q += F.jacobian[static_cast<std::size_t>(c)][1] * v_free.segment<6>(6 * F.body[static_cast<std::size_t>(c)][1]);
    p.q.segment<3>(3 * c) = q;
  }
  p.mu.assign(static_cast<std::size_t>(p.contacts), 0.5);
  ASSERT_EQ(validate(p), ProblemStatus::kOk);
  FrictionSolverOptions o;
  o.tolerance = 1e-10;
  o.max_sweeps = 200;
  Eigen::VectorXd r, u;
  const FrictionSolverResult gs = solve_friction_contact(p, o, r, u);
  EXPECT_EQ(gs.status, FrictionSolveStatus::kMaxSweeps);
  o.method = FrictionMethod::kProxNewton;
  o.max_newton_iterations = 100;
  const FrictionSolverResult pn = solve_friction_contact(p, o, r, u);
  ASSERT_EQ(pn.status, FrictionSolveStatus::kConverged) << pn.error;
  EXPECT_LE(pn.error, 1e-10);
  // The ground carries the weight of all 8 cubes: sum of ground normal impulses = 8 (unit masses, unit drift).
  double ground = 0.0;
  for (int c = 0; c < 4; ++c) ground += r(3 * c);
  EXPECT_NEAR(ground, 8.0, 1e-8);
  expect_in_cone(p, r);
}

TEST(FrictionSolver, CapsAndBadInputAreNamed) {
  Rng rng(17);
  FrictionContactProblem p = random_body_form(rng, 6, 40, 0.8);
  FrictionSolverOptions o;
  o.method = FrictionMethod::kProxNewton;
  o.tolerance = 1e-14;
  o.warmup_sweeps = 0;
  o.max_newton_iterations = 1;
  Eigen::VectorXd r, u;
  const FrictionSolverResult capped = solve_friction_contact(p, o, r, u);
  EXPECT_EQ(capped.status, FrictionSolveStatus::kMaxNewtonIterations);
  EXPECT_EQ(capped.newton_iterations, 1);
  EXPECT_GT(capped.error, 1e-14);
  EXPECT_DOUBLE_EQ(fc3d_error(p, r), capped.error);
  // Bad body forms.
  FrictionContactProblem bad = p;
  bad.body_form.body[3] = {2, 2};
  EXPECT_EQ(validate(bad), ProblemStatus::kBadSize);
  EXPECT_EQ(solve_friction_contact(bad, o, r, u).status, FrictionSolveStatus::kInvalidInput);
  bad = p;
  bad.body_form.body[0] = {7, -1};
  EXPECT_EQ(validate(bad), ProblemStatus::kBadSize);
  bad = p;
  bad.body_form.inverse_mass[1](0, 0) = -1.0;
  EXPECT_EQ(validate(bad), ProblemStatus::kBadInverseMass);
  bad = p;
  bad.body_form.inverse_mass[1](0, 1) += 0.5;   // not symmetric
  EXPECT_EQ(validate(bad), ProblemStatus::kBadInverseMass);
  bad = p;
  bad.body_form.jacobian[2][0](1, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(validate(bad), ProblemStatus::kNonFinite);
  bad = p;
  bad.body_form.jacobian.pop_back();
  EXPECT_EQ(validate(bad), ProblemStatus::kBadSize);
  // Bad options.
  o.relaxation = 2.0;
  EXPECT_EQ(solve_friction_contact(p, o, r, u).status, FrictionSolveStatus::kInvalidInput);
  o.relaxation = 1.0;
  o.anderson_memory = -1;
  EXPECT_EQ(solve_friction_contact(p, o, r, u).status, FrictionSolveStatus::kInvalidInput);
}

// The body form's Alart-Curnier systems are factorised by KLU, the supernodal SparseLU or UMFPACK
// (options.body_factorisation). All converge tightly; kAuto takes KLU where the factors stay sparse (a few
// bodies: the same bits as kKlu) and UMFPACK above its threshold: every pair of 30 bodies in contact gives a
// dense 180 x 180 system, AMD's count ~2e4 flops per row: KLU at a threshold of 1e5 (the same bits as kKlu)
// and UMFPACK at 1e4 (the same bits as kUmfpack).
TEST(FrictionSolver, ProxNewtonBodyFormFactorisesByKluSupernodalLuOrUmfpack) {
  Rng rng(23);
  auto solve = [](const FrictionContactProblem& p, BodyFactorisation f, Eigen::VectorXd& r, double threshold = 1.5e4) {
    FrictionSolverOptions o;
    EXPECT_EQ(o.umfpack_flops_per_row, 1.5e4);
    o.umfpack_flops_per_row = threshold;
    o.method = FrictionMethod::kProxNewton;
    o.body_inner = BodyInnerSolver::kAlartCurnier;   // every factorisation is then one of these systems
    o.body_factorisation = f;
    o.tolerance = 1e-10;
    o.max_newton_iterations = 2000;
    Eigen::VectorXd u;
    return solve_friction_contact(p, o, r, u);
  };
  for (int trial = 0; trial < 6; ++trial) {
    const FrictionContactProblem p = random_body_form(rng, 4 + trial, 12 + 4 * trial, rng.uniform(0.1, 1.0));
    Eigen::VectorXd r_klu, r_slu, r_auto, r_umf;
    const FrictionSolverResult klu = solve(p, BodyFactorisation::kKlu, r_klu);
    const FrictionSolverResult slu = solve(p, BodyFactorisation::kSupernodal, r_slu);
    const FrictionSolverResult automatic = solve(p, BodyFactorisation::kAuto, r_auto);
    const FrictionSolverResult umf = solve(p, BodyFactorisation::kUmfpack, r_umf);
    for (const FrictionSolverResult* res : {&klu, &slu, &umf}) {
      ASSERT_EQ(res->status, FrictionSolveStatus::kConverged) << "trial " << trial << " error " << res->error;
      EXPECT_LE(res->error, 1e-10);
    }
    EXPECT_DOUBLE_EQ(fc3d_error(p, r_slu), slu.error);
    EXPECT_DOUBLE_EQ(fc3d_error(p, r_umf), umf.error);
    expect_in_cone(p, r_slu);
    expect_in_cone(p, r_umf);
    EXPECT_EQ(klu.supernodal_factorisations, 0);
    EXPECT_EQ(klu.umfpack_factorisations, 0);
    EXPECT_GT(slu.factorisations, 0);
    EXPECT_EQ(slu.supernodal_factorisations, slu.factorisations);
    EXPECT_EQ(umf.umfpack_factorisations, umf.factorisations);
    EXPECT_EQ(umf.supernodal_factorisations, 0);
    // The same Newton path up to rounding: the iteration counts of the two LUs differ by at most a few.
    EXPECT_LE(std::abs(umf.newton_iterations - klu.newton_iterations), 3) << trial;
    EXPECT_EQ(automatic.supernodal_factorisations, 0) << trial;
    EXPECT_EQ(automatic.umfpack_factorisations, 0) << trial;
    EXPECT_EQ(automatic.newton_iterations, klu.newton_iterations) << trial;
    EXPECT_EQ(r_auto, r_klu) << trial;
  }
  // 30 bodies, 2000 contacts between random pairs: all but a few of the 435 pairs are coupled.
  const FrictionContactProblem dense = random_body_form(rng, 30, 2000, 0.3);
  Eigen::VectorXd r_slu, r_klu, r_auto, r_low;
  const FrictionSolverResult slu = solve(dense, BodyFactorisation::kSupernodal, r_slu);
  const FrictionSolverResult klu = solve(dense, BodyFactorisation::kKlu, r_klu);
  const FrictionSolverResult automatic = solve(dense, BodyFactorisation::kAuto, r_auto, 1e5);
  const FrictionSolverResult low = solve(dense, BodyFactorisation::kAuto, r_low, 1e4);
  Eigen::VectorXd r_umf;
  const FrictionSolverResult umf = solve(dense, BodyFactorisation::kUmfpack, r_umf);
  ASSERT_EQ(slu.status, FrictionSolveStatus::kConverged) << slu.error;
  ASSERT_EQ(klu.status, FrictionSolveStatus::kConverged) << klu.error;
  ASSERT_EQ(umf.status, FrictionSolveStatus::kConverged) << umf.error;
  EXPECT_LE(umf.error, 1e-10);
  EXPECT_EQ(umf.umfpack_factorisations, umf.factorisations);
  EXPECT_EQ(slu.supernodal_factorisations, slu.factorisations);
  EXPECT_EQ(automatic.umfpack_factorisations, 0);
  EXPECT_EQ(r_auto, r_klu);
  EXPECT_GT(low.umfpack_factorisations, 0);
  EXPECT_EQ(low.umfpack_factorisations, low.factorisations);
  EXPECT_EQ(low.supernodal_factorisations, 0);
  EXPECT_EQ(low.newton_iterations, umf.newton_iterations);
  EXPECT_EQ(r_low, r_umf);
}

// The augmented Lagrangian's Hessian by SimplicialLDLT or CHOLMOD: both converge to the tolerance, the counters
// say which ran, and kAuto below its threshold is SimplicialLDLT to the bit (so every tier keeps its results).
TEST(FrictionSolver, ProxNewtonAugmentedLagrangianFactorisesBySimplicialLdltOrCholmod) {
  Rng rng(29);
  auto solve = [](const FrictionContactProblem& p, PrimalFactorisation f, Eigen::VectorXd& r, double threshold = 6e3) {
    FrictionSolverOptions o;
    EXPECT_EQ(o.cholmod_flops_per_row, 6e3);
    EXPECT_EQ(o.primal_factorisation, PrimalFactorisation::kAuto);
    o.cholmod_flops_per_row = threshold;
    o.method = FrictionMethod::kProxNewton;
    o.body_inner = BodyInnerSolver::kPrimalAugmentedLagrangian;   // every factorisation is then a Hessian's
    o.primal_factorisation = f;
    o.tolerance = 1e-9;
    o.max_newton_iterations = 3000;
    Eigen::VectorXd u;
    return solve_friction_contact(p, o, r, u);
  };
  for (int trial = 0; trial < 5; ++trial) {
    const FrictionContactProblem p = random_body_form(rng, 4 + 2 * trial, 12 + 6 * trial, rng.uniform(0.1, 0.8));
    Eigen::VectorXd r_simplicial, r_cholmod, r_auto, r_low;
    const FrictionSolverResult simplicial = solve(p, PrimalFactorisation::kSimplicial, r_simplicial);
    const FrictionSolverResult cholmod = solve(p, PrimalFactorisation::kSupernodal, r_cholmod);
    const FrictionSolverResult automatic = solve(p, PrimalFactorisation::kAuto, r_auto);
    const FrictionSolverResult low = solve(p, PrimalFactorisation::kAuto, r_low, 0.0);
    for (const FrictionSolverResult* res : {&simplicial, &cholmod, &low}) {
      ASSERT_EQ(res->status, FrictionSolveStatus::kConverged) << "trial " << trial << " error " << res->error;
      EXPECT_LE(res->error, 1e-9);
      EXPECT_GT(res->factorisations, 0);
    }
    EXPECT_DOUBLE_EQ(fc3d_error(p, r_cholmod), cholmod.error);
    expect_in_cone(p, r_cholmod);
    EXPECT_EQ(simplicial.cholmod_factorisations, 0);
    EXPECT_EQ(cholmod.cholmod_factorisations, cholmod.factorisations);
    EXPECT_EQ(low.cholmod_factorisations, low.factorisations);
    EXPECT_EQ(low.newton_iterations, cholmod.newton_iterations) << trial;
    EXPECT_EQ(r_low, r_cholmod) << trial;
    // The two factorisations differ by rounding only, but the paths need not agree: rounding turns the Anderson
    // acceleration's and the line search's decisions (trial 2: 15 Newton iterations against 24), and with more
    // contact rows than body coordinates r is not unique. Each path is judged by its own error (above).
    // Small systems stay below the threshold: kAuto is SimplicialLDLT, bit for bit.
    EXPECT_EQ(automatic.cholmod_factorisations, 0) << trial;
    EXPECT_EQ(automatic.newton_iterations, simplicial.newton_iterations) << trial;
    EXPECT_EQ(r_auto, r_simplicial) << trial;
  }
}

TEST(FrictionSolver, SameProblemSameBits) {
  Rng a(19), b(19);
  const FrictionContactProblem pa = random_body_form(a, 6, 30, 0.6);
  const FrictionContactProblem pb = random_body_form(b, 6, 30, 0.6);
  for (FrictionMethod m : friction_methods()) {
    FrictionSolverOptions o;
    o.method = m;
    o.tolerance = 1e-9;
    Eigen::VectorXd ra, ua, rb, ub;
    const FrictionSolverResult x = solve_friction_contact(pa, o, ra, ua);
    const FrictionSolverResult y = solve_friction_contact(pb, o, rb, ub);
    EXPECT_EQ(x.sweeps, y.sweeps);
    EXPECT_EQ(x.newton_iterations, y.newton_iterations);
    EXPECT_EQ(ra, rb);
  }
}

}  // namespace
}  // namespace crush
