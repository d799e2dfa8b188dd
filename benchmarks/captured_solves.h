// Friction-contact problems captured from a world's steps (World::set_solve_observer) with their warm starts
// and options, and solved again with the body form's LU set (FrictionSolverOptions::body_factorisation) or the
// augmented Lagrangian's Cholesky (primal_factorisation): the paired factorisation benchmarks of bench_scene
// (Factorisation/*) and bench_nscd (BM_DepositedPackingFactorisation, BM_DepositedPackingPrimalFactorisation).
#pragma once

#include <algorithm>
#include <vector>

#include <Eigen/Core>

#include "solver/dynamics/friction_solver.h"
#include "solver/dynamics/world.h"

namespace crush::bench {

struct CapturedSolve {
  FrictionContactProblem problem;
  Eigen::VectorXd r0;
  FrictionSolverOptions options;
};

// An observer that appends every solve of the world to `out`.
inline World::SolveObserver capture_into(std::vector<CapturedSolve>& out) {
  return [&out](const FrictionContactProblem& p, const Eigen::VectorXd& r0, const FrictionSolverOptions& o) {
    out.push_back({p, r0, o});
  };
}

struct ResolveTotals {
  long newton = 0, supernodal = 0, umfpack = 0, cholmod = 0, unconverged = 0, contacts = 0;
  double max_error = 0.0;
};

// Solves each captured problem again from its warm start with its options as `set` changes them; adds to `t`.
template <class SetOptions>
void resolve_all(const std::vector<CapturedSolve>& solves, const SetOptions& set, ResolveTotals& t) {
  for (const CapturedSolve& k : solves) {
    FrictionSolverOptions o = k.options;
    set(o);
    Eigen::VectorXd r = k.r0, u;
    const FrictionSolverResult res = solve_friction_contact(k.problem, o, r, u);
    t.newton += res.newton_iterations;
    t.supernodal += res.supernodal_factorisations;
    t.umfpack += res.umfpack_factorisations;
    t.cholmod += res.cholmod_factorisations;
    t.unconverged += res.status == FrictionSolveStatus::kConverged ? 0 : 1;
    t.contacts += k.problem.contacts;
    t.max_error = std::max(t.max_error, res.error);
  }
}

// The same with the body form's LU `f`.
inline void resolve_all(const std::vector<CapturedSolve>& solves, BodyFactorisation f, ResolveTotals& t) {
  resolve_all(solves, [f](FrictionSolverOptions& o) { o.body_factorisation = f; }, t);
}

}  // namespace crush::bench
