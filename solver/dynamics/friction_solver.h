// The one entry point to the friction-contact solvers: every caller (World::step, `crushbench
// fclib-solve`, the FCLIB benchmarks and the performance profile) solves a FrictionContactProblem
// (solver/dynamics/friction_contact.h: local form W, or the body form W = H M^-1 H^T that the world
// assembles) through solve_friction_contact(), with the method named in the options.
//
// Convergence is decided everywhere by Siconos' error measure fc3d_error (friction_contact.h), computed
// from u = W r + q recomputed from scratch for the returned r.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "solver/dynamics/friction_contact.h"

namespace crush {

enum class FrictionMethod : std::uint8_t {
  // Nonlinear (projected) Gauss-Seidel with the exact local solver per contact (Siconos NSGS's scheme).
  kGaussSeidel = 0,
  // Gauss-Seidel sweeps to settle the active set, then a proximal-point iteration on the Alart-Curnier
  // formulation with a semismooth Newton inside (sparse direct factorisation, Armijo line search).
  kProxNewton,
};
const char* to_string(FrictionMethod m);
// Every method, in a fixed order (benchmarks and profiles run them all).
const std::vector<FrictionMethod>& friction_methods();
// "gauss_seidel" / "prox_newton" (the to_string names); false for anything else.
bool friction_method_from_string(const std::string& name, FrictionMethod& out);

// How kProxNewton solves the proximal steps of a body-form problem (prox_newton.h): the Alart-Curnier
// semismooth Newton that the local form uses (fast where the active set settles), the augmented Lagrangian
// in the body velocities (robust: convex steps with De Saxce's term held fixed), or the first until it
// stalls and then the second.
enum class BodyInnerSolver : std::uint8_t { kHybrid = 0, kAlartCurnier, kPrimalAugmentedLagrangian };

// How kProxNewton factorises a body-form problem's Alart-Curnier system (6n x 6n over the bodies, prox_newton.h):
// SuiteSparse's KLU (left-looking, scalar: fast where the factors stay sparse, as in a packed bed),
// SuiteSparse's UMFPACK (multifrontal, dense fronts through the BLAS: fast where fill makes the factors dense,
// as in a grain crushed into hundreds of fragments that tile it), Eigen's supernodal SparseLU (dense kernels
// of its own; slower than UMFPACK on every system measured, kept for comparisons), or, kAuto, UMFPACK only
// where AMD's flop count of the LU (from the system's pattern) exceeds
// FrictionSolverOptions::umfpack_flops_per_row, else KLU.
enum class BodyFactorisation : std::uint8_t { kAuto = 0, kKlu, kSupernodal, kUmfpack };

// How kProxNewton factorises the augmented Lagrangian's Hessian of a body-form problem (symmetric positive
// definite, 6n x 6n over the bodies, prox_newton.cpp's PrimalSystem): Eigen's SimplicialLDLT (scalar, up-looking:
// fast while the factor stays sparse), SuiteSparse's CHOLMOD supernodal LLT (dense supernodes through the BLAS:
// fast where the factor fills in), or, kAuto, CHOLMOD only where AMD's flop count of the LDL^T (from the
// Hessian's pattern) exceeds FrictionSolverOptions::cholmod_flops_per_row, else SimplicialLDLT.
enum class PrimalFactorisation : std::uint8_t { kAuto = 0, kSimplicial, kSupernodal };

struct FrictionSolverOptions {
  FrictionMethod method = FrictionMethod::kGaussSeidel;
  double tolerance = 1e-8;      // on fc3d_error
  bool warm_start = false;      // start from the r passed in (else from r = 0)
  // Gauss-Seidel (the method itself, or the warm-up sweeps of kProxNewton).
  int max_sweeps = 100000;      // one sweep = one local solve per contact
  double relaxation = 1.0;      // r_c <- P_K(omega r_c_new + (1 - omega) r_c_old); 1 = plain
  SweepOrder order = SweepOrder::kForward;
  // OpenMP threads of the kColoured sweeps on a body form (>= 1); the other orders run serially. The
  // result is the same for any count.
  int threads = 1;
  // kProxNewton: the Gauss-Seidel warm-up stops at this error or after this many sweeps, whichever first.
  double warmup_tolerance = 1e-4;
  int warmup_sweeps = 50;
  // kProxNewton: cap on Newton iterations (linear solves) over all proximal steps (the scene's default,
  // solver.newton_max_iterations, scene.h says why).
  int max_newton_iterations = 1000;
  // kProxNewton on a local-form problem: a Newton system after the first may be factorised in the previous
  // one's pivot order (KLU's klu_refactor: no pivot search, 1.65x faster per solve on Capsules-i103-990),
  // kept when its solve's normwise backward error |A dr + F| / (|A| |dr| + |F|) (inf-norms) is at most
  // this, else factorised afresh with pivoting. < 0: always afresh (the iterates before pivot reuse).
  double refactor_tolerance = 1e-10;
  // kProxNewton on a body-form problem: the inner solve of each proximal step (prox_newton.h).
  BodyInnerSolver body_inner = BodyInnerSolver::kHybrid;
  // kProxNewton on a body-form problem: the sparse LU of its Alart-Curnier systems (above), and kAuto's
  // threshold in flops per row. 1.5e4 by paired measurement (the same problems from the same warm starts,
  // CPU per solve, medians of 2-3 runs, UMFPACK / KLU, the BLAS on one thread; README, "The contact solve"):
  // the 500-fragment tiled grain of bench_scene 0.34x (7e4-2.6e5 flops per row), the deposited 1000-grain bed
  // 0.95x (2.2e4), but a 50-grain tiled bed 1.22x (1.1e4), the deposited 100-grain bed 1.8x (1.8e3) and the
  // 50-fragment grain 1.5x: between 1.1e4 and 2.2e4. No CI or nightly scene reaches it (their single-grain
  // systems stay below 2e3 flops per row), so they factorise by KLU as before, to the bit.
  BodyFactorisation body_factorisation = BodyFactorisation::kAuto;
  double umfpack_flops_per_row = 1.5e4;
  // kProxNewton on a body-form problem: the Cholesky factorisation of its augmented Lagrangian steps (above),
  // and kAuto's threshold in flops per row of the LDL^T. 6e3 by measurement (README, "The contact solve"; CPU,
  // CHOLMOD / SimplicialLDLT, two runs): in the solver, on the first loading step of deposited beds, 0.28-0.39x
  // at 3000 grains (3.4e4 flops per row) and 0.36-0.63x at 1000 (1.1e4), but 0.99-1.13x at 100 (1.9e3); alone
  // the Hessians 0.17x at 10 000 grains (1.1e5) and 0.32x on the 500-fragment grain (1.3e5), but 1.4x on CI-bed
  // step 7300 (3.2e3) and 1.8x on step 4736 of a prox-loaded bed (1.8e3). No CI or nightly scene reaches it.
  PrimalFactorisation primal_factorisation = PrimalFactorisation::kAuto;
  double cholmod_flops_per_row = 6e3;
  // kProxNewton, augmented Lagrangian steps (body form): Anderson acceleration of the outer iteration on
  // the multipliers and De Saxce's term, over the last `anderson_memory` steps (anderson.h); 0: off.
  // 5 by measurement (README, "The contact solve": never more than 2% more Newton iterations on our exported
  // steps, up to 6x fewer; a third fewer capped steps in the CI bed to its first fracture at 1e-6).
  int anderson_memory = 5;
  // kProxNewton, body form, hybrid inner solver: after the augmented Lagrangian stagnates, Alart-Curnier steps
  // again, and so on (prox_newton.h). false: one switch, then the augmented Lagrangian to the cap (the
  // behaviour before; for comparisons).
  bool hybrid_cycle = true;
  // When set, kProxNewton appends one entry per proximal step (for benchmarks and tests).
  struct TraceEntry {
    int prox_step;
    double alpha;            // regularisation of the step, relative to W_NN
    int newton_iterations;   // cumulative
    double error;            // fc3d_error after the step
    bool stalled;            // the inner solve stopped for lack of progress
  };
  std::vector<TraceEntry>* trace = nullptr;
};

enum class FrictionSolveStatus : std::uint8_t {
  kConverged = 0,         // fc3d_error (recomputed from scratch) <= tolerance
  kMaxSweeps,             // Gauss-Seidel: the sweep cap was reached
  kMaxNewtonIterations,   // prox Newton: the Newton cap was reached
  kLineSearchStalled,     // prox Newton: no descent along the Newton direction, and no progress by sweeps
  kFactorisationFailed,   // prox Newton: the sparse factorisation failed
  kInvalidInput,          // validate() failed, or a diagonal block is not a Delassus block (bad_block)
  kNumericalFailure,      // NaN/inf appeared during the iterations
};
const char* to_string(FrictionSolveStatus s);

struct FrictionSolverResult {
  FrictionSolveStatus status = FrictionSolveStatus::kInvalidInput;
  ProblemStatus problem_status = ProblemStatus::kOk;
  double error = 0.0;              // fc3d_error of the returned r, from u recomputed from scratch
  int sweeps = 0;                  // Gauss-Seidel sweeps (warm-up included)
  int newton_iterations = 0;       // linear solves
  int prox_iterations = 0;         // proximal steps (outer iterations)
  int factorisations = 0;
  int line_search_failures = 0;    // Newton steps whose line search found no descent (named, counted)
  int factorisation_failures = 0;
  int anderson_steps = 0;          // Anderson extrapolations taken (they lowered the error)
  int anderson_rejections = 0;     // extrapolations not taken (the plain step was kept, the history reset)
  int phase_switches = 0;          // hybrid: returns from the augmented Lagrangian to Alart-Curnier
  // prox Newton, local form: factorisations that reused the previous pivot order (klu_refactor; counted in
  // factorisations), and those that tried it and were factorised afresh (refactorisation failed, or its
  // solve missed refactor_tolerance).
  int refactorisations = 0;
  int refactor_rejections = 0;
  // prox Newton, body form: factorisations by the supernodal LU and by UMFPACK (counted in factorisations; the
  // others: KLU).
  int supernodal_factorisations = 0;
  int umfpack_factorisations = 0;
  // prox Newton, body form: augmented Lagrangian factorisations by CHOLMOD (counted in factorisations; the
  // others of that phase: SimplicialLDLT).
  int cholmod_factorisations = 0;
  long long local_not_converged = 0;  // local solves that hit their cap (their last iterate was used)
  int bad_block = -1;              // first contact whose diagonal block was rejected
};

// Solves u = W r + q with r_c in K_mu, u_hat_c in K*_mu, r_c . u_hat_c = 0 (friction_contact.h) by the
// method of the options. r and u are resized to 3m; on return u = W r + q for the returned r.
FrictionSolverResult solve_friction_contact(const FrictionContactProblem& problem,
                                            const FrictionSolverOptions& options, Eigen::VectorXd& r,
                                            Eigen::VectorXd& u);

}  // namespace crush
