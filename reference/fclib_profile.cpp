#include "reference/fclib_profile.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "reference/siconos_fc3d.h"
#include "solver/dynamics/blas_threads.h"
#include "solver/dynamics/friction_solver.h"

namespace crush {

const char* to_string(ProfileOutcome o) {
  switch (o) {
    case ProfileOutcome::kSolved: return "solved";
    case ProfileOutcome::kNotConverged: return "not_converged";
    case ProfileOutcome::kCrashed: return "crashed";
    case ProfileOutcome::kExited: return "exited";
    case ProfileOutcome::kTimeout: return "timeout";
    case ProfileOutcome::kOutOfMemory: return "out_of_memory";
    case ProfileOutcome::kInvalid: return "invalid";
  }
  return "unknown";
}

ProfileSolver crush_profile_solver(const std::string& name, const FrictionSolverOptions& options) {
  ProfileSolver s;
  s.name = name;
  s.solve = [options](const FrictionContactProblem& p, double tolerance) {
    FrictionSolverOptions o = options;
    o.tolerance = tolerance;
    SolveAttempt a;
    Eigen::VectorXd u;
    const auto t0 = std::chrono::steady_clock::now();
    const FrictionSolverResult res = solve_friction_contact(p, o, a.r, u);
    a.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    a.iterations = res.newton_iterations > 0 ? res.newton_iterations : res.sweeps;
    a.solver_status = to_string(res.status);
    return a;
  };
  return s;
}

std::vector<ProfileSolver> profile_solvers(const ProfileSolverCaps& caps) {
  std::vector<ProfileSolver> out;
  // Our methods; prox Newton once per inner solver of its body-form steps (the scene key
  // solver.newton_inner): "crush_prox_newton" is the default (hybrid), "_ac" Alart-Curnier alone, "_al" the
  // augmented Lagrangian alone (on a local-form problem all three run the same Alart-Curnier Newton).
  struct Variant {
    FrictionMethod method;
    BodyInnerSolver inner;
    const char* suffix;
  };
  std::vector<Variant> variants;
  for (FrictionMethod m : friction_methods()) {
    variants.push_back({m, BodyInnerSolver::kHybrid, ""});
    if (m == FrictionMethod::kProxNewton) {
      variants.push_back({m, BodyInnerSolver::kAlartCurnier, "_ac"});
      variants.push_back({m, BodyInnerSolver::kPrimalAugmentedLagrangian, "_al"});
    }
  }
  for (const Variant& v : variants) {
    FrictionSolverOptions o;
    o.method = v.method;
    o.body_inner = v.inner;
    o.max_sweeps = caps.max_iterations;
    // The iteration cap of every solver (Siconos NSN_AC's Newton iterations too): the time limit decides.
    o.max_newton_iterations = caps.max_iterations;
    out.push_back(crush_profile_solver(std::string("crush_") + to_string(v.method) + v.suffix, o));
  }
  const std::pair<SiconosSolver, const char*> peers[] = {
      {SiconosSolver::kNsgs, "siconos_nsgs"}, {SiconosSolver::kNsnAc, "siconos_nsn_ac"}, {SiconosSolver::kProx, "siconos_prox"}};
  for (const auto& [which, name] : peers) {
    ProfileSolver s;
    s.name = name;
    const int max_iterations = caps.max_iterations;
    const SiconosSolver solver = which;
    s.solve = [solver, max_iterations](const FrictionContactProblem& p, double tolerance) {
      SiconosOptions o;
      o.solver = solver;
      o.storage = SiconosStorage::kSparseBlock;
      o.tolerance = tolerance;
      o.max_iterations = max_iterations;
      o.full_error_evaluation = solver == SiconosSolver::kNsgs;   // stop on the measure it is judged by
      SolveAttempt a;
      Eigen::VectorXd u;
      const SiconosResult res = solve_with_siconos(p, o, a.r, u);
      a.seconds = res.seconds;
      a.iterations = res.iterations;
      a.solver_status = std::string(to_string(res.status)) + " (info " + std::to_string(res.info) + ")";
      return a;
    };
    out.push_back(std::move(s));
  }
  return out;
}

namespace {

// The child's report: fixed-size numbers, then the solver's status text.
struct Report {
  double error = -1.0;
  double seconds = -1.0;
  std::int32_t iterations = 0;
  std::int32_t repetitions = 0;
  std::int32_t size_ok = 0;
};

std::string format_g(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

}  // namespace

ProfileRecord run_profile_solve(const FrictionContactProblem& problem, const ProfileSolver& solver, double tolerance,
                                const ProfileRunOptions& options) {
  const ChildOutcome child = run_in_child(
      [&]() -> std::string {
        // Every solver on one thread, the BLAS included: Siconos' NSN_AC and PROX factorise through LAPACK, and
        // with the pthread OpenBLAS's thread per core (this machine's libblas.so.3, blas_threads.h) they took
        // 6-9x longer on Confeti-ex13-Fc3D-SBM while the other core was busy (NSN_AC 0.09-0.12 s against
        // 0.013 s, PROX 0.83-0.98 s against 0.11-0.15 s; `fclib-solve` with and without OPENBLAS_NUM_THREADS=1).
        detail::use_single_threaded_blas();
        std::vector<double> times;
        SolveAttempt a;
        double total = 0.0;
        const int max_reps = std::max(1, options.max_repetitions);
        do {
          a = solver.solve(problem, tolerance);
          times.push_back(a.seconds);
          total += a.seconds;
        } while (total < options.min_seconds && static_cast<int>(times.size()) < max_reps);
        std::sort(times.begin(), times.end());
        const std::size_t k = times.size();
        Report rep;
        rep.seconds = k % 2 == 1 ? times[k / 2] : 0.5 * (times[k / 2 - 1] + times[k / 2]);
        rep.iterations = a.iterations;
        rep.repetitions = static_cast<std::int32_t>(k);
        rep.size_ok = a.r.size() == 3 * static_cast<Eigen::Index>(problem.contacts) ? 1 : 0;
        rep.error = rep.size_ok ? fc3d_error(problem, a.r) : -1.0;
        std::string out(reinterpret_cast<const char*>(&rep), sizeof rep);
        out += a.solver_status;
        return out;
      },
      options.limits);

  ProfileRecord rec;
  switch (child.status) {
    case ChildStatus::kOk: break;
    case ChildStatus::kSignalled: rec.outcome = ProfileOutcome::kCrashed; break;
    case ChildStatus::kCpuLimit:
    case ChildStatus::kWallTimeout: rec.outcome = ProfileOutcome::kTimeout; break;
    case ChildStatus::kOutOfMemory: rec.outcome = ProfileOutcome::kOutOfMemory; break;
    case ChildStatus::kExited:
    case ChildStatus::kStartFailed: rec.outcome = ProfileOutcome::kExited; break;
    case ChildStatus::kException: rec.outcome = ProfileOutcome::kInvalid; break;
  }
  if (child.status != ChildStatus::kOk) {
    rec.reason = child.reason();
    return rec;
  }
  if (child.payload.size() < sizeof(Report)) {
    rec.outcome = ProfileOutcome::kInvalid;
    rec.reason = "incomplete report from the child";
    return rec;
  }
  Report rep;
  std::memcpy(&rep, child.payload.data(), sizeof rep);
  rec.solver_status = child.payload.substr(sizeof rep);
  rec.iterations = rep.iterations;
  rec.repetitions = rep.repetitions;
  rec.seconds = rep.seconds;
  if (!rep.size_ok) {
    rec.outcome = ProfileOutcome::kInvalid;
    rec.reason = "the solver returned reactions of the wrong size (status " + rec.solver_status + ")";
    rec.seconds = -1.0;
    return rec;
  }
  rec.error = rep.error;
  if (std::isfinite(rep.error) && rep.error >= 0.0 && rep.error <= tolerance) {
    rec.outcome = ProfileOutcome::kSolved;
  } else {
    rec.outcome = ProfileOutcome::kNotConverged;
    rec.reason = "fc3d_error " + format_g(rep.error) + " > tolerance " + format_g(tolerance) + " (solver status " +
                 rec.solver_status + ")";
  }
  return rec;
}

}  // namespace crush
