// crushbench fclib-solve FILE [--tol 1e-8] [--max-iter N] [--json] [--siconos-storage sparse|dense]
//                            [--relaxation 1.0] [--siconos-full-error]
//
// Reads an FCLIB problem (local form, or global form converted to local), solves it with our nonlinear
// Gauss-Seidel and with Siconos' NSGS in the same run, and reports iterations, the Siconos error measure
// reached (solver/dynamics/friction_contact.h: ours computed by our fc3d_error, Siconos' by its own
// fc3d_compute_error on its answer), wall seconds of each solve, and our time over Siconos' time.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "app/command.h"
#include "reference/fclib_io.h"
#include "reference/siconos_fc3d.h"
#include "solver/dynamics/friction_contact.h"

namespace crush::app {
namespace {

struct FclibSolveOptions {
  std::string file;
  double tolerance = 1e-8;
  int max_iterations = 100000;
  bool json = false;
  std::string siconos_storage = "sparse";
  double relaxation = 1.0;
  bool siconos_full_error = false;
};

int run_fclib_solve(const FclibSolveOptions& o) {
  if (!(o.tolerance > 0.0)) throw UsageError("--tol must be positive");
  if (o.max_iterations < 1) throw UsageError("--max-iter must be at least 1");
  SiconosStorage storage;
  if (o.siconos_storage == "sparse") {
    storage = SiconosStorage::kSparseBlock;
  } else if (o.siconos_storage == "dense") {
    storage = SiconosStorage::kDense;
  } else {
    throw UsageError("--siconos-storage must be 'sparse' or 'dense', not '" + o.siconos_storage + "'");
  }

  const FclibFile f = read_fclib(o.file);
  if (f.status != FclibStatus::kOk) {
    throw UsageError("cannot read FCLIB problem '" + o.file + "': " + to_string(f.status));
  }
  const FrictionContactProblem& p = f.problem;

  GaussSeidelOptions gs;
  gs.tolerance = o.tolerance;
  gs.max_sweeps = o.max_iterations;
  gs.relaxation = o.relaxation;
  if (!(o.relaxation > 0.0 && o.relaxation < 2.0)) throw UsageError("--relaxation must be in (0, 2)");
  Eigen::VectorXd r, u;
  const auto t0 = std::chrono::steady_clock::now();
  const GaussSeidelResult ours = solve_gauss_seidel(p, gs, r, u);
  const double ours_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  SiconosOptions so;
  so.solver = SiconosSolver::kNsgs;
  so.storage = storage;
  so.tolerance = o.tolerance;
  so.max_iterations = o.max_iterations;
  so.full_error_evaluation = o.siconos_full_error;
  Eigen::VectorXd rs, us;
  const SiconosResult theirs = solve_with_siconos(p, so, rs, us);
  const double theirs_error = siconos_compute_error(p, rs);
  const double ratio = theirs.seconds > 0.0 ? ours_seconds / theirs.seconds : 0.0;

  if (o.json) {
    nlohmann::ordered_json j;   // keys in the documented order
    j["contacts"] = p.contacts;
    j["solvers"]["crushbench_gs"] = {{"iterations", ours.sweeps}, {"error", ours.error}, {"seconds", ours_seconds}};
    j["solvers"]["siconos_nsgs"] = {
        {"iterations", theirs.iterations}, {"error", theirs_error}, {"seconds", theirs.seconds}};
    j["time_ratio"] = ratio;
    std::cout << j.dump() << "\n";
  } else {
    char line[256];
    std::cout << "file: " << o.file << " (" << to_string(f.form) << " form";
    if (!f.title.empty()) std::cout << ", \"" << f.title << "\"";
    std::cout << ")\ncontacts: " << p.contacts << ", nonzero 3x3 blocks of W: " << p.W_blocks.nonzero_blocks()
              << ", tolerance " << o.tolerance << " on the Siconos 4.4 error measure\n";
    std::snprintf(line, sizeof line, "%-34s %10s %12s %10s  %s\n", "solver", "iterations", "error", "seconds",
                  "status");
    std::cout << line;
    std::snprintf(line, sizeof line, "%-34s %10d %12.3e %10.4f  %s\n", "crushbench_gs", ours.sweeps, ours.error,
                  ours_seconds, to_string(ours.status));
    std::cout << line;
    const std::string name = std::string("siconos_nsgs (") + to_string(storage) +
                             (o.siconos_full_error ? ", full)" : ")");
    std::snprintf(line, sizeof line, "%-34s %10d %12.3e %10.4f  %s\n", name.c_str(), theirs.iterations,
                  theirs_error, theirs.seconds, to_string(theirs.status));
    std::cout << line;
    std::snprintf(line, sizeof line, "time ratio (ours / Siconos): %.3f\n", ratio);
    std::cout << line;
  }
  const bool ok = ours.status == GaussSeidelStatus::kConverged;
  return ok ? kExitOk : kExitFailure;
}

const bool registered = register_command(
    {"fclib-solve", "solve an FCLIB problem with our Gauss-Seidel and with Siconos NSGS, side by side",
     [](CLI::App& sub) {
       auto o = std::make_shared<FclibSolveOptions>();
       sub.add_option("file", o->file, "FCLIB HDF5 file (local or global form)")->required();
       sub.add_option("--tol", o->tolerance, "tolerance on the Siconos error measure")->capture_default_str();
       sub.add_option("--max-iter", o->max_iterations, "iteration cap of both solvers")->capture_default_str();
       sub.add_flag("--json", o->json, "print one JSON object");
       sub.add_option("--siconos-storage", o->siconos_storage, "W for Siconos: sparse (3x3 blocks) or dense")
           ->capture_default_str();
       sub.add_option("--relaxation", o->relaxation, "over-relaxation of our GS (1 = plain, as Siconos NSGS)")
           ->capture_default_str();
       sub.add_flag("--siconos-full-error", o->siconos_full_error,
                    "make NSGS stop on the full error (as ours) instead of its default lighter estimate");
       return [o]() -> int { return run_fclib_solve(*o); };
     }});

}  // namespace
}  // namespace crush::app
