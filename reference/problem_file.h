// One reader for the friction-contact problem files of the benchmarks: FCLIB HDF5 (local or global form,
// reference/fclib_io.h) and Siconos' text format (reference/siconos_dat.h), told apart by content (an HDF5
// signature, whatever the file's name: some Siconos text files are named `.hdf5.dat`).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "reference/child_process.h"
#include "solver/dynamics/friction_contact.h"

namespace crush {

enum class ProblemFormat : std::uint8_t { kFclibLocal = 0, kFclibGlobal, kSiconosDat };
const char* to_string(ProblemFormat f);   // "fclib_local", "fclib_global", "siconos_dat"

struct ProblemFile {
  bool ok = false;
  // The file is readable but not a 3-D friction-contact problem this project solves (a dimension other
  // than 3, FCLIB's spacedim != 3 or a global problem with equality constraints): skipped, not failed.
  bool unsupported = false;
  ProblemFormat format = ProblemFormat::kSiconosDat;
  FrictionContactProblem problem;   // local form, W block-sparse
  std::string status;               // the reader's status name (to_string of FclibStatus / SiconosDatStatus)
  std::string detail;               // one line: what is wrong (empty when ok)
  std::string title;                // FCLIB info/title when there is one
};

// Reads `path` (a missing file gives status "file_missing"). `dat_limits` bound the child process that
// runs Siconos' text reader.
ProblemFile read_problem_file(const std::string& path, const ChildLimits& dat_limits);

// The problem files of a folder (not recursive): regular files whose names end in .hdf5, .h5 or .dat,
// sorted by name.
std::vector<std::string> list_problem_files(const std::string& folder);

}  // namespace crush
