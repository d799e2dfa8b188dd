// Siconos numerics' own text format for the friction-contact problem (`.dat`; some files are named
// `.hdf5.dat` and are text too), read with Debian's Siconos numerics 4.4
// (frictionContact_new_from_filename, FrictionContactProblem.h) and converted to our local form
// (solver/dynamics/friction_contact.h, W block-sparse).
//
// The format (whitespace-separated numbers, as Siconos 4.4 reads them with fscanf):
//   dimension  numberOfContacts
//   W as a NumericsMatrix: storage size0 size1, then
//     storage 0 (dense):        size0 size1 again, then size0*size1 values (column-major)
//     storage 1 (sparse block): nbblocks blocknumber0 blocknumber1, the cumulative block row sizes
//                               (blocknumber0 of them), the cumulative block column sizes (blocknumber1),
//                               filled1 filled2, index1_data (filled1: first block of each block row),
//                               index2_data (filled2: block column of each block), then per block its
//                               number and its rows*cols values (column-major)
//   q (size0 values), mu (numberOfContacts values); anything after that is ignored (Siconos does).
//
// Siconos' reader calls exit() or reads out of bounds on a malformed file, so the file's shape is checked
// here first, by our own scan of the numbers (no Siconos call): dimension, contacts, storage, sizes, the
// sparse-block structure and that every number the shape needs is present. Only a file that passes is
// given to Siconos, and then in a child process (reference/child_process.h) with bounded memory and time;
// the child converts Siconos' matrix to our blocks and sends the problem back through a pipe.
#pragma once

#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "reference/child_process.h"
#include "solver/dynamics/friction_contact.h"

namespace crush {

enum class SiconosDatStatus : std::uint8_t {
  kOk = 0,
  kFileMissing,            // no such file, or it cannot be opened for reading
  kUnreadable,             // empty, binary (a NUL byte or an HDF5 signature), or the header is not two integers
  kUnsupportedDimension,   // dimension != 3 (2-D problems, or a header that is not a friction-contact problem)
  kUnsupportedStorage,     // a matrix storage other than dense (0) or sparse block (1)
  kMalformedMatrix,        // sizes that disagree (W not 3m x 3m, dense sizes repeated differently), a sparse-
                           // block structure out of range or not increasing, a block numbered out of order
  kTruncated,              // the file ends before every number its shape announces (or a token is not a number)
  kBadValues,              // NaN/inf in W or q, or a negative/non-finite mu (validate() of the converted problem)
  kReaderFailed,           // Siconos' reader returned NULL, exited, crashed or hit a limit in the child
};
const char* to_string(SiconosDatStatus s);

// What the header and the matrix structure say (filled as far as the scan got).
struct SiconosDatShape {
  int dimension = 0;
  int contacts = 0;
  int storage = -1;         // 0 dense, 1 sparse block
  int size0 = 0;
  int size1 = 0;
  int blocks = 0;           // sparse block: nbblocks; dense: 0
  long long numbers = 0;    // numbers the shape needs after the header, up to and including mu
};

struct SiconosDatFile {
  SiconosDatStatus status = SiconosDatStatus::kReaderFailed;
  SiconosDatShape shape;
  FrictionContactProblem problem;   // local form, W block-sparse (W_blocks), when status == kOk
  std::string detail;               // one line: what is wrong, where (token index), or the child's reason
};

// Our own scan of the file's shape (no Siconos call). kOk means Siconos 4.4 can read every number the
// shape needs without leaving the file or its arrays.
SiconosDatStatus check_siconos_dat_shape(const std::string& path, SiconosDatShape& shape, std::string& detail);

// Limits of the child that runs Siconos' reader (the shape check bounds the sizes already).
ChildLimits default_siconos_dat_limits();

// Shape check, then Siconos' reader in a child process, then the conversion (W block-sparse, structural
// zeros of stored blocks kept, duplicate blocks summed) and validate().
SiconosDatFile read_siconos_dat(const std::string& path, const ChildLimits& limits = default_siconos_dat_limits());

// Siconos' own fc3d_compute_error (norm |q|_2, as siconos_compute_error) on the problem exactly as
// Siconos reads it from `path` (its own dense or sparse-block matrix, no conversion of ours), at the
// reactions r. Runs Siconos in this process after the shape check: for files that passed it (tests).
// Returns a negative value when the file does not pass or r has the wrong size.
double siconos_dat_compute_error(const std::string& path, const Eigen::VectorXd& r);

}  // namespace crush
