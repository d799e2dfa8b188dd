// The proximal-point Newton method of solve_friction_contact (FrictionMethod::kProxNewton).
//
// Why: on rigid packings with several coplanar points per face contact, W is rank-deficient and Gauss-Seidel
// stalls near 1e-5 (BM_SweepsToTolerance; the FCLIB study of Acary, Bremond & Huber, 2018, reports the same
// for NSGS at 1e-8); a plain semismooth Newton has a singular Jacobian there. The proximal point iteration
// (Rockafellar 1976; Siconos' fc3d_proximal) solves a sequence of regularised problems
//   u = (W + Lambda) r + q - Lambda r_k,   Lambda = diag(alpha_c I_3),  alpha_c = alpha W_cc,NN,
// each one well posed, whose solutions converge to a solution of the original problem; at a fixed point
// r = r_k and the regularisation vanishes, so the answer is the exact Coulomb solution, not a smoothed one.
//
// The scheme:
//  1. Gauss-Seidel warm-up (the shared sweeps of friction_contact.h) until options.warmup_tolerance or
//     options.warmup_sweeps: it settles most of the active set cheaply.
//  2. Proximal steps. alpha (relative to each contact's W_NN, so unit-free) starts at kAlphaStart: almost no
//     regularisation, a near-plain semismooth Newton, which the warm start usually lets converge; it grows
//     tenfold after a stall and shrinks tenfold after a step whose inner solve was easy. Inside, a
//     semismooth Newton on the Alart-Curnier function F(r) = Phi(r, u + Lambda (r - r_k)) (alart_curnier.h,
//     rho_c = 1 / W_cc,NN): solve (A + B Lambda + B W) dr = -F, Armijo backtracking on |F|^2 / 2, until
//     |F| <= kInnerReduction |F(r_k)|. Then r_k = r, the iterate is projected on the cones and the exact
//     error decides. (Measured: Siconos PROX's rule alpha = 5 error made Capsules take 107 Newton steps,
//     the 124-point step 250 of the CI bed 81; alpha from 1e-6 takes 35 and 39.)
//  3. The linear solve, by form of W (both sparse direct: SuiteSparse's KLU, or for a body form with dense
//     factors SuiteSparse's UMFPACK, options.body_factorisation and umfpack_flops_per_row):
//     local form: the 3m x 3m matrix (A + B Lambda) + B W on W's block pattern;
//     body form:  with C = A + B Lambda (invertible for alpha > 0) and G = C^-1 B, eliminate dr:
//       (M + sum_c J_c^T G_c J_c) dv = -sum_c J_c^T C_c^-1 F_c,   dr_c = C_c^-1 (-F_c - B_c J_c dv),
//     a 6n x 6n system over the bodies (n << m in a packing: ~30 points per grain), whose matrix stays
//     nonsingular however redundant the contacts are (M is positive definite).
// Failures are named and counted: an inner solve without descent, or with too little (kSlowSteps), raises
// alpha tenfold (counted in line_search_failures; at kAlphaMax the solve stops with kLineSearchStalled), a
// failed factorisation is
// kFactorisationFailed, the Newton cap kMaxNewtonIterations.
#pragma once

#include <Eigen/Core>

#include "solver/dynamics/friction_solver.h"

namespace crush {

namespace prox_newton_tol {
// Alart-Curnier phase: alpha's start. Augmented-Lagrangian phase: alpha = kSigma * error at its start
// (Siconos PROX's sigma, with its exponent nu = 1). Unit: ratio to W_cc,NN (per error for kSigma).
inline constexpr double kAlphaStart = 1e-6;
inline constexpr double kSigma = 5.0;
// Bounds of alpha. kAlphaMin keeps the body-form matrix's condition near 1 / kAlphaMin (double precision
// leaves ~1e-8 relative in the Newton direction, which the next proximal step corrects). Unit: ratio to W_NN.
inline constexpr double kAlphaMin = 1e-9;
inline constexpr double kAlphaMax = 1e3;
// An inner Newton solve stops when |F| has dropped by this factor from its value at the proximal centre.
inline constexpr double kInnerReduction = 1e-2;
// Cap on Newton steps inside one proximal step.
inline constexpr int kMaxInner = 30;
// A proximal step whose inner solve took at most kEasyInner Newton steps multiplies alpha by kAlphaShrink
// (and alpha never exceeds kSigma * error after it): less regularisation, faster outer contraction.
inline constexpr int kEasyInner = 3;
inline constexpr double kAlphaShrink = 0.1;
// An inner solve whose merit |F|^2 fell by less than this factor in kSlowSteps consecutive Newton steps
// stops and counts as a stall (alpha grows tenfold): the semismooth Newton is cycling between active sets.
inline constexpr double kSlowReduction = 0.5;
inline constexpr int kSlowSteps = 10;
// Body form (augmented Lagrangian): an inner solve stops when the contact velocity error of its momentum
// residual, |J M^-1 g|, is below kInnerFraction times the current error times the error's normalisation
// max(|q|, |r|, |u|) (and never below kInnerFraction times the tolerance). A proximal step that raised the
// error more than kErrorGrowth-fold undoes the last shrink of alpha.
inline constexpr double kInnerFraction = 0.1;
// The augmented Lagrangian's smallest alpha and its inner cap: below ~1e-6 the penalty rho = 1 / (alpha W_NN)
// amplifies the rounding of y beyond what the inner target asks (the residual stalls at ~1e-9 |g|).
inline constexpr double kPrimalAlphaMin = 1e-6;
inline constexpr int kPrimalMaxInner = 10;
// Body form, hybrid inner solver: the Alart-Curnier steps give way to the augmented Lagrangian after this
// many stalls (measured on the first 400 loading steps of the CI bed at 1e-6: 41.6 Newton steps per step;
// on a dense 50-grain bed state, 1256 points, where Alart-Curnier alone does not converge, 313).
inline constexpr int kHybridStalls = 4;
// Hybrid, cycling (options.hybrid_cycle): the augmented Lagrangian gives way to Alart-Curnier again after
// kStagnationSteps proximal steps without lowering the best error below kStagnationGain times its value at the
// last improvement; each later phase is allowed twice the stalls or stagnant steps of the one before.
// Measured (README, "The contact solve"; bench_nscd BM_HybridCycle): two capped steps of a prox-loaded CI bed
// that the one-switch hybrid leaves at 1.5e-5 and 3.1e-4 after 3000 Newton iterations converge to 1e-6 in 278
// and 871, CI-bed step 6432 takes 267 instead of 489; the deposited 100-grain bed at 1e-8 is worse (capped at
// 4.7e-8 instead of converging in 2493).
inline constexpr int kStagnationSteps = 20;
inline constexpr double kStagnationGain = 0.5;
inline constexpr double kErrorGrowth = 10.0;
// Armijo: accept t when |F(r + t dr)|^2 <= (1 - 2 kArmijo t) |F(r)|^2; t halves at most kMaxHalvings times.
inline constexpr double kArmijo = 1e-4;
inline constexpr int kMaxHalvings = 30;
}  // namespace prox_newton_tol

// Called by solve_friction_contact for FrictionMethod::kProxNewton (the problem is validated there).
FrictionSolverResult solve_prox_newton(const FrictionContactProblem& problem, const FrictionSolverOptions& options,
                                       Eigen::VectorXd& r, Eigen::VectorXd& u);

}  // namespace crush
