// crushbench fclib-solve FILE [--tol 1e-8] [--max-iter N] [--json] [--method gauss_seidel]
//                            [--siconos nsgs|nsn_ac|prox|none] [--siconos-storage sparse|dense]
//                            [--relaxation 1.0] [--siconos-full-error] [--timeout-s S] [--memory-mb M]
//
// Reads a friction-contact problem, FCLIB HDF5 (local form, or global form converted to local) or
// Siconos' text format (.dat, also when named .hdf5.dat), told apart by content
// (reference/problem_file.h), solves it with one of our methods (solve_friction_contact,
// solver/dynamics/friction_solver.h) and with a Siconos solver in the same run, and reports iterations,
// the error reached (our fc3d_error, Siconos 4.4's fc3d_compute_error to 1e-12, on both answers), the
// seconds of each solve (the solve alone) and our time over Siconos'. Each solve runs in a child process
// (reference/fclib_profile.h) so that a crash of the peer (Siconos PROX can abort) is reported as its
// failure. Exit 0 when our answer reaches the tolerance, 1 when it does not, 2 on bad input.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "app/command.h"
#include "reference/fclib_profile.h"
#include "reference/problem_file.h"
#include "reference/siconos_fc3d.h"
#include "solver/dynamics/friction_solver.h"

namespace crush::app {
namespace {

struct FclibSolveOptions {
  std::string file;
  double tolerance = 1e-8;
  int max_iterations = 100000;
  bool json = false;
  std::string method = "gauss_seidel";
  std::string siconos = "nsgs";
  std::string siconos_storage = "sparse";
  double relaxation = 1.0;
  bool siconos_full_error = false;
  double timeout_s = 600.0;
  double memory_mb = 8192.0;
};

ProfileSolver our_solver(FrictionMethod method, int max_iterations, double relaxation) {
  FrictionSolverOptions o;
  o.method = method;
  o.max_sweeps = max_iterations;
  o.max_newton_iterations = max_iterations;
  o.relaxation = relaxation;
  return crush_profile_solver(std::string("crush_") + to_string(method), o);
}

ProfileSolver siconos_solver(SiconosSolver which, SiconosStorage storage, int max_iterations, bool full_error) {
  ProfileSolver s;
  s.name = std::string("siconos_") + (which == SiconosSolver::kNsgs ? "nsgs" : which == SiconosSolver::kNsnAc ? "nsn_ac" : "prox");
  s.solve = [=](const FrictionContactProblem& p, double tolerance) {
    SiconosOptions o;
    o.solver = which;
    o.storage = storage;
    o.tolerance = tolerance;
    o.max_iterations = max_iterations;
    o.full_error_evaluation = full_error;
    SolveAttempt a;
    Eigen::VectorXd u;
    const SiconosResult res = solve_with_siconos(p, o, a.r, u);
    a.seconds = res.seconds;
    a.iterations = res.iterations;
    a.solver_status = std::string(to_string(res.status)) + " (info " + std::to_string(res.info) + ")";
    return a;
  };
  return s;
}

int run_fclib_solve(const FclibSolveOptions& o) {
  if (!(o.tolerance > 0.0) || !std::isfinite(o.tolerance)) throw UsageError("--tol must be positive");
  if (o.max_iterations < 1) throw UsageError("--max-iter must be at least 1");
  if (!(o.relaxation > 0.0 && o.relaxation < 2.0)) throw UsageError("--relaxation must be in (0, 2)");
  if (!(o.timeout_s > 0.0) || !std::isfinite(o.timeout_s)) throw UsageError("--timeout-s must be positive");
  if (!(o.memory_mb >= 64.0) || !std::isfinite(o.memory_mb)) throw UsageError("--memory-mb must be at least 64");
  FrictionMethod method{};
  if (!friction_method_from_string(o.method, method)) {
    std::string known;
    for (FrictionMethod m : friction_methods()) known += (known.empty() ? "" : ", ") + std::string(to_string(m));
    throw UsageError("--method: unknown method '" + o.method + "' (known: " + known + ")");
  }
  SiconosStorage storage;
  if (o.siconos_storage == "sparse") {
    storage = SiconosStorage::kSparseBlock;
  } else if (o.siconos_storage == "dense") {
    storage = SiconosStorage::kDense;
  } else {
    throw UsageError("--siconos-storage must be 'sparse' or 'dense', not '" + o.siconos_storage + "'");
  }
  bool with_siconos = true;
  SiconosSolver peer = SiconosSolver::kNsgs;
  if (o.siconos == "nsgs") {
    peer = SiconosSolver::kNsgs;
  } else if (o.siconos == "nsn_ac") {
    peer = SiconosSolver::kNsnAc;
  } else if (o.siconos == "prox") {
    peer = SiconosSolver::kProx;
  } else if (o.siconos == "none") {
    with_siconos = false;
  } else {
    throw UsageError("--siconos must be nsgs, nsn_ac, prox or none, not '" + o.siconos + "'");
  }

#ifdef _OPENMP
  omp_set_num_threads(1);   // the solves run in forked children (reference/child_process.h)
#endif
  ProfileRunOptions run;
  run.limits.cpu_seconds = o.timeout_s;
  run.limits.wall_seconds = 2.0 * o.timeout_s + 1.0;
  run.limits.memory_bytes = static_cast<std::size_t>(o.memory_mb * 1024.0 * 1024.0);
  run.min_seconds = 0.0;
  run.max_repetitions = 1;

  const ProblemFile f = read_problem_file(o.file, run.limits);
  if (!f.ok) {
    throw UsageError("cannot read problem '" + o.file + "': " + f.status + (f.detail.empty() ? "" : " (" + f.detail + ")"));
  }
  const FrictionContactProblem& p = f.problem;

  const ProfileSolver ours_solver = our_solver(method, o.max_iterations, o.relaxation);
  const ProfileRecord ours = run_profile_solve(p, ours_solver, o.tolerance, run);
  ProfileSolver peer_solver;
  ProfileRecord theirs;
  if (with_siconos) {
    peer_solver = siconos_solver(peer, storage, o.max_iterations, o.siconos_full_error);
    theirs = run_profile_solve(p, peer_solver, o.tolerance, run);
  }
  const double ratio = with_siconos && ours.seconds > 0.0 && theirs.seconds > 0.0 ? ours.seconds / theirs.seconds : 0.0;

  auto num = [](double x) { return std::isfinite(x) && x >= 0.0 ? nlohmann::ordered_json(x) : nlohmann::ordered_json(nullptr); };
  if (o.json) {
    nlohmann::ordered_json j;   // keys in the documented order
    j["file"] = o.file;
    j["format"] = to_string(f.format);
    j["contacts"] = p.contacts;
    j["tolerance"] = o.tolerance;
    auto rec = [&](const ProfileRecord& r) {
      return nlohmann::ordered_json{{"status", to_string(r.outcome)},   {"iterations", r.iterations},
                                    {"error", num(r.error)},            {"seconds", num(r.seconds)},
                                    {"solver_status", r.solver_status}, {"reason", r.reason}};
    };
    j["solvers"][ours_solver.name] = rec(ours);
    if (with_siconos) j["solvers"][peer_solver.name] = rec(theirs);
    j["time_ratio"] = num(ratio);
    std::cout << j.dump() << "\n";
  } else {
    char line[512];
    std::cout << "file: " << o.file << " (" << to_string(f.format);
    if (!f.title.empty()) std::cout << ", \"" << f.title << "\"";
    std::cout << ")\ncontacts: " << p.contacts << ", nonzero 3x3 blocks of W: " << p.W_blocks.nonzero_blocks()
              << ", tolerance " << o.tolerance << " on the Siconos 4.4 error measure\n";
    std::snprintf(line, sizeof line, "%-34s %10s %12s %10s  %s\n", "solver", "iterations", "error", "seconds", "status");
    std::cout << line;
    auto print = [&](const std::string& name, const ProfileRecord& r) {
      std::snprintf(line, sizeof line, "%-34s %10d %12.3e %10.4f  %s%s%s\n", name.c_str(), r.iterations, r.error,
                    r.seconds, to_string(r.outcome), r.reason.empty() ? "" : ": ", r.reason.c_str());
      std::cout << line;
    };
    print(ours_solver.name, ours);
    if (with_siconos) {
      const std::string name = peer_solver.name + " (" + to_string(storage) +
                               (o.siconos_full_error && peer == SiconosSolver::kNsgs ? ", full)" : ")");
      print(name, theirs);
      std::snprintf(line, sizeof line, "time ratio (ours / Siconos): %.3g\n", ratio);
      std::cout << line;
    }
  }
  return ours.solved() ? kExitOk : kExitFailure;
}

const bool registered = register_command(
    {"fclib-solve", "solve an FCLIB or Siconos .dat problem with one of our methods and with a Siconos solver",
     [](CLI::App& sub) {
       auto o = std::make_shared<FclibSolveOptions>();
       sub.add_option("file", o->file, "problem file: FCLIB HDF5 (local or global form) or Siconos .dat")->required();
       sub.add_option("--tol", o->tolerance, "tolerance on the Siconos error measure")->capture_default_str();
       sub.add_option("--max-iter", o->max_iterations, "iteration cap of both solvers")->capture_default_str();
       sub.add_flag("--json", o->json, "print one JSON object");
       sub.add_option("--method", o->method, "our method (friction_methods())")->capture_default_str();
       sub.add_option("--siconos", o->siconos, "the peer: nsgs, nsn_ac, prox or none")->capture_default_str();
       sub.add_option("--siconos-storage", o->siconos_storage, "W for Siconos: sparse (3x3 blocks) or dense")
           ->capture_default_str();
       sub.add_option("--relaxation", o->relaxation, "over-relaxation of our GS (1 = plain, as Siconos NSGS)")
           ->capture_default_str();
       sub.add_flag("--siconos-full-error", o->siconos_full_error,
                    "make NSGS stop on the full error (as ours) instead of its default lighter estimate");
       sub.add_option("--timeout-s", o->timeout_s, "CPU-time limit of each solve (wall 2 S + 1)")->capture_default_str();
       sub.add_option("--memory-mb", o->memory_mb, "address-space limit of each solve, MB")->capture_default_str();
       return [o]() -> int { return run_fclib_solve(*o); };
     }});

}  // namespace
}  // namespace crush::app
