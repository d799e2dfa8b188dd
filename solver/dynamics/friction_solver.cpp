#include "solver/dynamics/friction_solver.h"

#include "solver/dynamics/delassus_operator.h"
#include "solver/dynamics/prox_newton.h"

namespace crush {

const char* to_string(FrictionMethod m) {
  switch (m) {
    case FrictionMethod::kGaussSeidel: return "gauss_seidel";
    case FrictionMethod::kProxNewton: return "prox_newton";
  }
  return "unknown";
}

const std::vector<FrictionMethod>& friction_methods() {
  static const std::vector<FrictionMethod> all = {FrictionMethod::kGaussSeidel, FrictionMethod::kProxNewton};
  return all;
}

bool friction_method_from_string(const std::string& name, FrictionMethod& out) {
  for (FrictionMethod m : friction_methods()) {
    if (name == to_string(m)) {
      out = m;
      return true;
    }
  }
  return false;
}

const char* to_string(FrictionSolveStatus s) {
  switch (s) {
    case FrictionSolveStatus::kConverged: return "converged";
    case FrictionSolveStatus::kMaxSweeps: return "max_sweeps";
    case FrictionSolveStatus::kMaxNewtonIterations: return "max_newton_iterations";
    case FrictionSolveStatus::kLineSearchStalled: return "line_search_stalled";
    case FrictionSolveStatus::kFactorisationFailed: return "factorisation_failed";
    case FrictionSolveStatus::kInvalidInput: return "invalid_input";
    case FrictionSolveStatus::kNumericalFailure: return "numerical_failure";
  }
  return "unknown";
}

namespace {

FrictionSolveStatus from_gs(GaussSeidelStatus s) {
  switch (s) {
    case GaussSeidelStatus::kConverged: return FrictionSolveStatus::kConverged;
    case GaussSeidelStatus::kMaxSweeps: return FrictionSolveStatus::kMaxSweeps;
    case GaussSeidelStatus::kInvalidInput: return FrictionSolveStatus::kInvalidInput;
    case GaussSeidelStatus::kNumericalFailure: return FrictionSolveStatus::kNumericalFailure;
  }
  return FrictionSolveStatus::kNumericalFailure;
}

}  // namespace

FrictionSolverResult solve_friction_contact(const FrictionContactProblem& problem,
                                            const FrictionSolverOptions& options, Eigen::VectorXd& r,
                                            Eigen::VectorXd& u) {
  FrictionSolverResult out;
  out.problem_status = validate(problem);
  if (out.problem_status != ProblemStatus::kOk || !(options.tolerance >= 0.0) || options.max_sweeps < 0 ||
      options.warmup_sweeps < 0 || options.max_newton_iterations < 0 || options.anderson_memory < 0 || options.threads < 1 ||
      !(options.relaxation > 0.0 && options.relaxation < 2.0)) {
    out.status = FrictionSolveStatus::kInvalidInput;
    return out;
  }
  if (options.method == FrictionMethod::kProxNewton) {
    out = solve_prox_newton(problem, options, r, u);
    return out;
  }
  GaussSeidelOptions gs;
  gs.tolerance = options.tolerance;
  gs.max_sweeps = options.max_sweeps;
  gs.warm_start = options.warm_start;
  gs.relaxation = options.relaxation;
  gs.order = options.order;
  gs.threads = options.threads;
  const GaussSeidelResult g = detail::solve_gauss_seidel_validated(problem, gs, r, u);   // validated above
  out.status = from_gs(g.status);
  out.problem_status = g.problem_status;
  out.error = g.error;
  out.sweeps = g.sweeps;
  out.local_not_converged = g.local_not_converged;
  out.bad_block = g.bad_block;
  return out;
}

}  // namespace crush
