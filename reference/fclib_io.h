// FCLIB HDF5 files (Acary, Bremond, Koziara, Perignon, INRIA RT-0444, 2014) through Debian's libfclib:
// read the local form (W, q, mu) and the global form (M, H, f, w, mu), write both.
//
// Global form (fclib.h): M v = H r + f, u = H^T v + w. Eliminating v = M^-1 (H r + f) gives the local form
//   W = H^T M^-1 H,   q = H^T M^-1 f + w,
// solved here with Eigen's SimplicialLDLT on the sparse SPD M. Problems with equality constraints (G, b)
// are reported as kUnsupported.
//
// libfclib calls exit() on some failures (a missing /solution or /guesses group, a missing dataset): every
// group and dataset is checked with H5Lexists before libfclib is called, and the solution is read
// directly with the HDF5 lite API.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "solver/dynamics/friction_contact.h"

namespace crush {

enum class FclibStatus : std::uint8_t {
  kOk = 0,
  kFileMissing,          // no such file (or not readable)
  kNotHdf5,              // the file exists but is not an HDF5 file
  kNoProblem,            // HDF5 file without /fclib_local or /fclib_global
  kUnsupported,          // spacedim != 3, a local problem with V/R, or a global problem with G
  kReadFailed,           // libfclib returned NULL, or the data are inconsistent (sizes, indices)
  kFactorisationFailed,  // M of a global problem is not SPD (SimplicialLDLT failed)
  kWriteFailed,          // libfclib could not write, or the problem is invalid (validate())
  kNoSolution,           // the file has no /solution/r
};
const char* to_string(FclibStatus s);

enum class FclibForm : std::uint8_t { kLocal = 0, kGlobal };
const char* to_string(FclibForm f);

struct FclibGlobalProblem {
  Eigen::SparseMatrix<double> M;   // n x n, SPD
  Eigen::SparseMatrix<double> H;   // n x 3m
  Eigen::VectorXd f;               // n
  Eigen::VectorXd w;               // 3m
  std::vector<double> mu;          // m
};

struct FclibFile {
  FclibStatus status = FclibStatus::kReadFailed;
  FclibForm form = FclibForm::kLocal;
  FrictionContactProblem problem;   // local form (converted for a global file); W block-sparse
  FclibGlobalProblem global;        // set for a global file only
  std::string title;
  std::string description;
};

// Which form a file holds (kFileMissing / kNoProblem when neither).
FclibStatus probe_fclib(const std::string& path, FclibForm& form);

// Reads a file of either form; a global problem is converted to the local form (and, when it has the
// structure, also to the body form: global_to_body_form).
FclibFile read_fclib(const std::string& path);

FclibStatus read_fclib_local(const std::string& path, FrictionContactProblem& problem);
FclibStatus read_fclib_global(const std::string& path, FclibGlobalProblem& global);
FclibStatus global_to_local(const FclibGlobalProblem& global, FrictionContactProblem& problem);

// Writes the local form (W as compressed rows of its block-sparse form, or of the dense form when that
// is all there is). An existing file at `path` is replaced (written beside it, then renamed over it).
FclibStatus write_fclib_local(const FrictionContactProblem& problem, const std::string& path,
                              const std::string& title = "crushbench", const std::string& description = "",
                              const std::string& math_info = "");

// Writes the global form (M, H, f, w, mu; no G, b), M and H as compressed columns. A file read back with
// read_fclib gives, after global_to_local, the same W and q as global_to_local of `global` (to rounding).
// Sizes and values are checked first (libfclib would end the process on inconsistent sizes); an invalid
// problem gives kWriteFailed and writes nothing. The file is written beside `path` and renamed over it.
FclibStatus write_fclib_global(const std::string& path, const FclibGlobalProblem& global,
                               const std::string& title = "crushbench", const std::string& description = "",
                               const std::string& math_info = "");

// The body form of a problem (W = H M^-1 H^T, friction_contact.h) as the FCLIB global form: M block-diagonal
// (each body's 6x6 mass, the inverse of its inverse mass), H^T = the contacts' Jacobians, f = 0 (v is the
// velocity change the impulses make), w = q. kWriteFailed when the problem has no body form or is invalid.
FclibStatus body_form_to_global(const FrictionContactProblem& problem, FclibGlobalProblem& global);

// The converse, when the global problem is one: M block-diagonal with 6x6 blocks and every contact's three
// columns of H on at most two bodies. Fills problem.body_form and problem.q (= H^T M^-1 f + w) and
// problem.mu; false (problem untouched) otherwise. read_fclib sets the body form of a global file this way
// beside its W, so that our solvers run on it as the world runs them.
bool global_to_body_form(const FclibGlobalProblem& global, FrictionContactProblem& problem);

// Scalar triplets (row, column, value) of a 3m x 3m matrix -> our block CSR: duplicates summed, a block
// that any triplet touches is kept even when its entries are zero, diagonal blocks always present.
BlockSparseMatrix3 triplets_to_block_sparse(int m, const std::vector<Eigen::Triplet<double>>& triplets);

// The stored reactions /solution/r (3m entries), if any.
FclibStatus read_fclib_solution_reactions(const std::string& path, Eigen::VectorXd& r);

}  // namespace crush
