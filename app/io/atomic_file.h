// Files that are either absent, old or complete, never half written: the data goes to a temporary file
// in the same folder, is flushed to disk, then renamed over the target (rename is atomic on POSIX
// within one file system). summary.json and checkpoint.bin are written this way, so a run killed while
// writing leaves the previous version intact.
#pragma once

#include <cstdint>
#include <string>

namespace crush::io {

enum class IoStatus : std::uint8_t {
  kOk = 0,
  kOpenFailed,    // could not create the temporary file (folder missing, permissions)
  kWriteFailed,   // short write or fsync failure (disk full)
  kRenameFailed,  // the temporary file could not replace the target
  kNotFound,      // reading: no such file
  kReadFailed,    // reading: I/O error
};
const char* to_string(IoStatus s);

// Whether the data is forced to disk before the rename. Either way a killed process never leaves a
// half-written target; kFsync also survives a machine crash (summary.json, checkpoint.bin), at a few
// ms per file, which ParaView frames and snapshots do not need.
enum class Durability : std::uint8_t { kFsync = 0, kNoFsync };

// Writes `data` to `path` atomically (tmp [+ fsync] + rename). On failure the target is untouched.
IoStatus write_file_atomic(const std::string& path, const std::string& data, Durability d = Durability::kFsync);

// Whether `path` could be written later, checked without creating anything: its folder exists and is
// writable, and the path is not a folder or a read-only file. Long commands ask this before they run so
// that a bad --json/--png fails at once and leaves no empty file behind; `why` names the reason.
bool can_write_later(const std::string& path, std::string& why);

// Reads a whole file into `out`.
IoStatus read_whole_file(const std::string& path, std::string& out);

}  // namespace crush::io
