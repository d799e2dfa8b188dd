// The solves of a performance profile over friction-contact problems (FCLIB and Siconos' text files):
// each solve of one problem by one solver at one tolerance runs in a forked child process
// (reference/child_process.h) with bounded address space, CPU time and wall time, so that a solver that
// crashes, calls exit(), loops or grows is recorded as that solver's failure on that problem and the run
// goes on. The child times only the solve (steady clock; Siconos' setup of its own structures is
// excluded, reference/siconos_fc3d.h), then measures the answer with our fc3d_error (Siconos 4.4's
// fc3d_compute_error to 1e-12, solver/dynamics/friction_contact.h), so every solver is judged by the
// same measure: a solver solves a problem at a tolerance when that error is <= the tolerance, whatever
// the solver itself reported.
//
// Short solves are repeated in the same child until they have taken min_seconds in total (at most
// max_repetitions times) and the median time is reported; every repetition starts from r = 0.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "reference/child_process.h"
#include "solver/dynamics/friction_contact.h"
#include "solver/dynamics/friction_solver.h"

namespace crush {

// What one solve of a solver returns inside the child.
struct SolveAttempt {
  Eigen::VectorXd r;                  // the reactions (3m)
  int iterations = 0;                 // the solver's own count (sweeps, Newton or proximal steps)
  double seconds = 0.0;               // the solve alone (steady clock), measured by the solver's wrapper
  std::string solver_status;          // the solver's own status name ("converged", "max_sweeps", ...)
};

struct ProfileSolver {
  std::string name;   // "crush_gauss_seidel", "siconos_nsgs", ... (the --methods names)
  std::function<SolveAttempt(const FrictionContactProblem& problem, double tolerance)> solve;
};

// Caps handed to the solvers (the limits of the child stop them too).
struct ProfileSolverCaps {
  int max_iterations = 100000;   // our Gauss-Seidel sweeps; Siconos NSGS, NSN_AC iterations, PROX steps
};

// One of our solvers: solve_friction_contact with `options` (its tolerance replaced by the one asked),
// the solve timed alone; iterations are Newton iterations when there were any, else sweeps.
ProfileSolver crush_profile_solver(const std::string& name, const FrictionSolverOptions& options);

// Our methods (every entry of friction_methods(), named "crush_" + to_string(method), through
// solve_friction_contact with the tolerance and the sweep cap, other options at their defaults), then
// Siconos NSGS, NSN_AC and PROX ("siconos_nsgs", "siconos_nsn_ac", "siconos_prox"; W in Siconos'
// sparse-block format, Siconos' default options but the tolerance and the iteration cap). The iterations
// reported are sweeps for Gauss-Seidel, Newton iterations for a Newton method, proximal steps for PROX.
//
// NSGS stops on the full fc3d_compute_error (its error evaluation set to FULL), the measure it is judged
// by: its default stopping test (LIGHT_WITH_FULL_FINAL, the relative change of r) does not track that
// error. Measured with `crushbench fclib-solve .../Capsules-i101-404.dat --tol 1e-6`: by default NSGS ran
// its 100 000-iteration cap (12.5 s) and ended at 4.4e-9; with FULL it stopped after 153 iterations
// (0.024 s), the same count as our Gauss-Seidel.
std::vector<ProfileSolver> profile_solvers(const ProfileSolverCaps& caps = {});

enum class ProfileOutcome : std::uint8_t {
  kSolved = 0,      // fc3d_error <= tolerance
  kNotConverged,    // an answer came back with fc3d_error > tolerance (or not finite)
  kCrashed,         // the child ended by a signal (segfault, abort, ...)
  kExited,          // the child exited (e.g. exit() inside a library) without an answer
  kTimeout,         // the CPU-time or the wall-time limit
  kOutOfMemory,     // std::bad_alloc under the address-space limit
  kInvalid,         // the solver returned reactions of the wrong size, or threw
};
const char* to_string(ProfileOutcome o);

struct ProfileRecord {
  ProfileOutcome outcome = ProfileOutcome::kInvalid;
  double error = -1.0;        // fc3d_error of the answer; negative when there is no answer
  int iterations = 0;
  double seconds = -1.0;      // median over the repetitions; negative when there is no answer
  int repetitions = 0;
  std::string solver_status;  // what the solver said of itself
  std::string reason;         // one line; empty when solved
  bool solved() const { return outcome == ProfileOutcome::kSolved; }
};

struct ProfileRunOptions {
  ChildLimits limits;            // per solve (all repetitions of one solve share the child)
  double min_seconds = 0.02;     // repeat a solve until its repetitions took this long in total ...
  int max_repetitions = 25;      // ... but at most this many times
};

// One solve (with its repetitions) of `problem` by `solver` at `tolerance` in a child process.
ProfileRecord run_profile_solve(const FrictionContactProblem& problem, const ProfileSolver& solver,
                                double tolerance, const ProfileRunOptions& options);

}  // namespace crush
