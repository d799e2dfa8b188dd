#include "app/io/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace crush::io {

const char* to_string(IoStatus s) {
  switch (s) {
    case IoStatus::kOk: return "ok";
    case IoStatus::kOpenFailed: return "open_failed";
    case IoStatus::kWriteFailed: return "write_failed";
    case IoStatus::kRenameFailed: return "rename_failed";
    case IoStatus::kNotFound: return "not_found";
    case IoStatus::kReadFailed: return "read_failed";
  }
  return "unknown";
}

IoStatus write_file_atomic(const std::string& path, const std::string& data, Durability d) {
  // The pid in the name keeps two processes writing into one folder from sharing a temporary file.
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  // A file or link left at the temporary name (a killed process of the same pid) is removed first, and the
  // temporary is created anew without following links, so no other file is ever written through it.
  ::unlink(tmp.c_str());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd < 0) return IoStatus::kOpenFailed;
  std::size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::write(fd, data.data() + done, data.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;  // a signal (SIGINT while checkpointing) is not a failure
      ::close(fd);
      ::unlink(tmp.c_str());
      return IoStatus::kWriteFailed;
    }
    done += static_cast<std::size_t>(n);
  }
  if ((d == Durability::kFsync && ::fsync(fd) != 0) || ::close(fd) != 0) {
    ::unlink(tmp.c_str());
    return IoStatus::kWriteFailed;
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    ::unlink(tmp.c_str());
    return IoStatus::kRenameFailed;
  }
  return IoStatus::kOk;
}

bool can_write_later(const std::string& path, std::string& why) {
  if (path.empty()) {
    why = "empty path";
    return false;
  }
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) {
      why = "is a folder";
      return false;
    }
    if (::access(path.c_str(), W_OK) != 0) {
      why = "is not writable";
      return false;
    }
  }
  const std::size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
  if (::stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
    why = "folder '" + dir + "' does not exist";
    return false;
  }
  if (::access(dir.c_str(), W_OK | X_OK) != 0) {
    why = "folder '" + dir + "' is not writable";
    return false;
  }
  return true;
}

IoStatus read_whole_file(const std::string& path, std::string& out) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return IoStatus::kNotFound;
  std::ostringstream s;
  s << f.rdbuf();
  if (f.bad()) return IoStatus::kReadFailed;
  out = s.str();
  return IoStatus::kOk;
}

}  // namespace crush::io
