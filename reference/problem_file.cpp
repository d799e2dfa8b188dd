#include "reference/problem_file.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "reference/fclib_io.h"
#include "reference/siconos_dat.h"

namespace crush {

const char* to_string(ProblemFormat f) {
  switch (f) {
    case ProblemFormat::kFclibLocal: return "fclib_local";
    case ProblemFormat::kFclibGlobal: return "fclib_global";
    case ProblemFormat::kSiconosDat: return "siconos_dat";
  }
  return "unknown";
}

namespace {

bool has_hdf5_signature(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char sig[8] = {};
  if (!in.read(sig, sizeof sig)) return false;
  return std::memcmp(sig, "\x89HDF\r\n\x1a\n", 8) == 0;
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

ProblemFile read_problem_file(const std::string& path, const ChildLimits& dat_limits) {
  ProblemFile out;
  {
    std::ifstream probe(path, std::ios::binary);
    std::error_code ec;
    if (!probe || std::filesystem::is_directory(path, ec)) {
      out.status = "file_missing";
      out.detail = "cannot open '" + path + "'";
      return out;
    }
  }
  if (has_hdf5_signature(path)) {
    // libfclib and HDF5 trust the file's structure: a damaged file can crash them (SIGSEGV in H5Fclose
    // under fclib_read_local) or end the process (libfclib prints its error and calls exit(1)). The same
    // read runs first in a child process under `dat_limits`; only a file the child read to the end is read
    // here.
    const ChildOutcome probe = run_in_child(
        [&path] {
          const FclibFile f = read_fclib(path);
          return std::string(to_string(f.status));
        },
        dat_limits);
    if (probe.status != ChildStatus::kOk) {
      out.status = "reader_failed";
      std::string why = probe.reason();
      for (char& c : why)
        if (c == '\n' || c == '\r') c = ' ';
      out.detail = "the FCLIB/HDF5 reader failed on this file (" + why + "): a damaged or non-FCLIB HDF5 file";
      return out;
    }
    const FclibFile f = read_fclib(path);
    out.format = f.form == FclibForm::kGlobal ? ProblemFormat::kFclibGlobal : ProblemFormat::kFclibLocal;
    out.status = to_string(f.status);
    out.title = f.title;
    if (f.status == FclibStatus::kOk) {
      out.ok = true;
      out.problem = f.problem;
    } else {
      out.unsupported = f.status == FclibStatus::kUnsupported;
      out.detail = std::string("FCLIB reader: ") + to_string(f.status);
    }
    return out;
  }
  out.format = ProblemFormat::kSiconosDat;
  SiconosDatFile d = read_siconos_dat(path, dat_limits);
  out.status = to_string(d.status);
  out.detail = d.detail;
  if (d.status == SiconosDatStatus::kOk) {
    out.ok = true;
    out.problem = std::move(d.problem);
  } else {
    out.unsupported = d.status == SiconosDatStatus::kUnsupportedDimension;
  }
  return out;
}

std::vector<std::string> list_problem_files(const std::string& folder) {
  std::vector<std::string> out;
  std::error_code ec;
  for (std::filesystem::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    if (!it->is_regular_file(ec)) continue;
    const std::string name = it->path().filename().string();
    if (ends_with(name, ".hdf5") || ends_with(name, ".h5") || ends_with(name, ".dat")) {
      out.push_back(it->path().string());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace crush
