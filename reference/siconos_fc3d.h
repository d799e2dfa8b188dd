// Adapter to Debian's Siconos numerics 4.4 for the 3D frictional contact problem (solver/dynamics/
// friction_contact.h): fills Siconos' FrictionContactProblem from ours, runs fc3d_driver with NSGS (500),
// PROX (502) or NSN_AC (504), and gives back reactions, velocities, iterations, the error Siconos reports, seconds and a
// status. Also exposes Siconos' own fc3d_compute_error, to check ours against it.
#pragma once

#include <cstdint>

#include <Eigen/Core>

#include "solver/dynamics/friction_contact.h"

namespace crush {

// NSGS: nonsmooth Gauss-Seidel with Siconos' hybrid local solver. NSN_AC: semismooth Newton on the
// Alart-Curnier formulation. PROX (fc3d_proximal): proximal point iterations, each solving the problem
// with W + alpha I and q - alpha r_k by an inner solver. The PROX settings used here are Siconos 4.4's own
// defaults (read from solver_options_create(502) on this machine): inner solver NSN_AC (504), at most
// 200 inner iterations per proximal step (prox_inner_max_iterations), inner tolerance adaptive
// (the current error divided by the internal error ratio 10), alpha variable: alpha = sigma error^nu
// with sigma 5 and nu 1 after a converged inner solve, alpha x 10 after a failed one.
enum class SiconosSolver : std::uint8_t { kNsgs = 0, kNsnAc, kProx };
const char* to_string(SiconosSolver s);   // "NSGS", "NSN_AC", "PROX"

// How W is handed to Siconos: dense column-major (NM_DENSE) or Siconos' sparse-block format
// (NM_SPARSE_BLOCK, 3x3 blocks, built from the same blocks as ours).
enum class SiconosStorage : std::uint8_t { kDense = 0, kSparseBlock };
const char* to_string(SiconosStorage s);

enum class SiconosStatus : std::uint8_t {
  kConverged = 0,   // fc3d_driver info == 0
  kNotConverged,    // info != 0: iteration cap or solver failure; r is what Siconos returned
  kInvalidInput,    // validate() failed, or conversion to the sparse-block format failed
};
const char* to_string(SiconosStatus s);

struct SiconosOptions {
  SiconosSolver solver = SiconosSolver::kNsgs;
  SiconosStorage storage = SiconosStorage::kDense;
  double tolerance = 1e-8;
  int max_iterations = 100000;
  bool warm_start = false;   // start from the r passed to solve_with_siconos (else r = 0)
  // NSGS only: evaluate the full fc3d_compute_error every iteration and stop on it (the same test as our
  // GS). By default NSGS 4.4 stops on its own lighter estimate (relative change of r), which may stop
  // before or long after the full error reaches the tolerance.
  bool full_error_evaluation = false;
  // PROX only: cap on the inner NSN_AC iterations of each proximal step (Siconos' default 200);
  // max_iterations caps the proximal (outer) steps.
  int prox_inner_max_iterations = 200;
};

struct SiconosResult {
  SiconosStatus status = SiconosStatus::kInvalidInput;
  int info = -1;                 // fc3d_driver's return value
  int iterations = 0;            // iparam[SICONOS_IPARAM_ITER_DONE] (PROX: proximal steps)
  int inner_iterations = 0;      // PROX: inner solver iterations summed over the steps; else 0
  double reported_error = 0.0;   // dparam[SICONOS_DPARAM_RESIDU], Siconos' own (solver-specific) estimate
  double seconds = 0.0;          // wall time of fc3d_driver alone (setup excluded)
  double setup_seconds = 0.0;    // filling the Siconos structures
};

// Solves with Siconos; r and u are resized to 3m (r is read first when options.warm_start).
SiconosResult solve_with_siconos(const FrictionContactProblem& problem, const SiconosOptions& options,
                                 Eigen::VectorXd& r, Eigen::VectorXd& u);

// Siconos' fc3d_compute_error on (r), with norm = |q|_2 as fc3d_nsgs passes it. Returns a negative value
// when the problem is invalid.
double siconos_compute_error(const FrictionContactProblem& problem, const Eigen::VectorXd& r);

}  // namespace crush
