#include "app/io/ensemble_runner.h"

// The C API only: Open MPI's deprecated C++ bindings are not needed and not warning-free.
#define OMPI_SKIP_MPICXX 1
#include <mpi.h>

#include <algorithm>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <stdexcept>

#include "app/io/atomic_file.h"
#include "app/io/record_json.h"
#include "app/io/scene_file.h"

namespace crush::io {

namespace {

// Open MPI's handles are macros with C casts; keep them behind one function so -Wold-style-cast stays quiet.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wold-style-cast"
MPI_Comm world() { return MPI_COMM_WORLD; }
MPI_Datatype uint64_type() { return MPI_UINT64_T; }
MPI_Datatype char_type() { return MPI_CHAR; }
MPI_Datatype int_type() { return MPI_INT; }
MPI_Op land_op() { return MPI_LAND; }
MPI_Errhandler errors_return() { return MPI_ERRORS_RETURN; }
MPI_Status* status_ignore() { return MPI_STATUS_IGNORE; }
#pragma GCC diagnostic pop

constexpr int kTagLength = 1;                  // one uint64: the byte length of the record text that follows
constexpr int kTagChunk = 2;                   // a piece of the record text
constexpr std::size_t kChunkBytes = 1u << 30;  // below INT_MAX (MPI counts are int)

bool g_session_created = false;  // MPI_Init may run once per process

std::string mpi_error(int code) {
  char text[MPI_MAX_ERROR_STRING];
  int len = 0;
  if (MPI_Error_string(code, text, &len) != MPI_SUCCESS) return "MPI error " + std::to_string(code);
  return std::string(text, static_cast<std::size_t>(len));
}

bool send_text(const std::string& text, std::string& why) {
  const std::uint64_t n = text.size();
  int rc = MPI_Send(&n, 1, uint64_type(), 0, kTagLength, world());
  for (std::size_t off = 0; rc == MPI_SUCCESS && off < text.size(); off += kChunkBytes) {
    const std::size_t len = std::min(kChunkBytes, text.size() - off);
    rc = MPI_Send(text.data() + off, static_cast<int>(len), char_type(), 0, kTagChunk, world());
  }
  if (rc != MPI_SUCCESS) why = "sending a record to rank 0: " + mpi_error(rc);
  return rc == MPI_SUCCESS;
}

bool receive_text(int from, std::string& text, std::string& why) {
  std::uint64_t n = 0;
  int rc = MPI_Recv(&n, 1, uint64_type(), from, kTagLength, world(), status_ignore());
  if (rc == MPI_SUCCESS) text.assign(static_cast<std::size_t>(n), '\0');
  for (std::size_t off = 0; rc == MPI_SUCCESS && off < text.size(); off += kChunkBytes) {
    const std::size_t len = std::min(kChunkBytes, text.size() - off);
    rc = MPI_Recv(&text[off], static_cast<int>(len), char_type(), from, kTagChunk, world(), status_ignore());
  }
  if (rc != MPI_SUCCESS) why = "receiving a record from rank " + std::to_string(from) + ": " + mpi_error(rc);
  return rc == MPI_SUCCESS;
}

}  // namespace

bool launched_by_mpi() {
  return std::getenv("OMPI_COMM_WORLD_SIZE") != nullptr || std::getenv("PMIX_RANK") != nullptr;
}

int launcher_rank() {
  for (const char* name : {"OMPI_COMM_WORLD_RANK", "PMIX_RANK"}) {
    const char* v = std::getenv(name);
    if (v && *v) return std::atoi(v);
  }
  return 0;
}

MpiSession::MpiSession() {
  if (g_session_created) throw std::logic_error("MpiSession: one per process (MPI_Init runs once)");
  g_session_created = true;
  if (!launched_by_mpi()) return;
  // FUNNELED: the solver's OpenMP threads never call MPI; only the main thread does.
  int provided = 0;
  const int rc = MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  if (rc != MPI_SUCCESS) throw std::runtime_error("MPI_Init failed: " + mpi_error(rc));
  active_ = true;
  MPI_Comm_set_errhandler(world(), errors_return());
  MPI_Comm_rank(world(), &rank_);
  MPI_Comm_size(world(), &size_);
}

MpiSession::~MpiSession() {
  if (active_ && size_ > 1 && std::uncaught_exceptions() > 0) {
    std::fprintf(stderr, "crushbench: rank %d of %d: error, aborting the MPI job\n", rank_, size_);
    MPI_Abort(world(), 1);
  }
  finalize();
}

void MpiSession::finalize() {
  if (!active_) return;
  active_ = false;
  MPI_Finalize();
}

void MpiSession::abort_job(const std::string& message) {
  if (active_ && size_ > 1) {
    std::fprintf(stderr, "crushbench: rank %d of %d: %s\n", rank_, size_, message.c_str());
    MPI_Abort(world(), 1);
  }
  throw std::runtime_error(message);
}

bool MpiSession::all_ok(bool local_ok) const {
  if (!active_) return local_ok;
  int mine = local_ok ? 1 : 0, all = 0;
  if (MPI_Allreduce(&mine, &all, 1, int_type(), land_op(), world()) != MPI_SUCCESS) return false;
  return all != 0;
}

std::vector<std::size_t> owned_realisations(std::size_t count, int rank, int ranks) {
  std::vector<std::size_t> out;
  if (ranks < 1 || rank < 0 || rank >= ranks) return out;
  for (std::size_t i = static_cast<std::size_t>(rank); i < count; i += static_cast<std::size_t>(ranks)) out.push_back(i);
  return out;
}

const char* to_string(EnsembleStatus s) {
  switch (s) {
    case EnsembleStatus::kOk: return "ok";
    case EnsembleStatus::kNotActive: return "not_active";
    case EnsembleStatus::kTransportFailed: return "transport_failed";
    case EnsembleStatus::kDecodeFailed: return "decode_failed";
  }
  return "unknown";
}

validation::RunRecord run_one_realisation(const Scene& scene, const validation::RecordOptions& options) {
  try {
    return validation::run_realisation(scene, options);
  } catch (const std::exception& e) {
    validation::RunRecord r;
    r.seed = scene.seed;
    r.status = "internal_error";
    r.ok = false;
    r.error = e.what();
    return r;
  }
}

std::uint64_t executable_fingerprint() {
  static const std::uint64_t value = [] {
    std::ifstream f("/proc/self/exe", std::ios::binary);
    if (!f) return std::uint64_t{0};
    std::uint64_t h = 1469598103934665603ull;
    char buf[1 << 16];
    while (f.read(buf, sizeof buf) || f.gcount() > 0) {
      for (std::streamsize i = 0; i < f.gcount(); ++i) {
        h ^= static_cast<unsigned char>(buf[i]);
        h *= 1099511628211ull;
      }
      if (!f) break;
    }
    return h;
  }();
  return value;
}

namespace {

std::string record_path(const std::string& dir, std::size_t index) {
  return dir + "/realisation_" + std::to_string(index) + ".json";
}

// The kept record of realisation `index` when it was made from the same scene by the same executable.
bool read_kept_record(const std::string& dir, std::size_t index, const std::string& scene_toml,
                      validation::RunRecord& out) {
  std::string text;
  if (read_whole_file(record_path(dir, index), text) != IoStatus::kOk) return false;
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object() || !j.contains("scene") || !j.contains("executable") || !j.contains("record")) return false;
  if (!j["scene"].is_string() || j["scene"].get<std::string>() != scene_toml) return false;
  if (!j["executable"].is_string() || j["executable"].get<std::string>() != std::to_string(executable_fingerprint()))
    return false;
  std::string why;
  return record_from_json(j["record"], out, why) == RecordJsonStatus::kOk;
}

}  // namespace

EnsembleStatus run_ensemble(const MpiSession& mpi, const std::vector<Scene>& scenes, const EnsembleOptions& options,
                            std::vector<validation::RunRecord>& out, std::string& why) {
  out.clear();
  const bool distributed = mpi.size() > 1;
  if (distributed && !mpi.active()) {
    why = "the MPI session was finalised before the ensemble ran";
    return EnsembleStatus::kNotActive;
  }
  const std::vector<std::size_t> mine = owned_realisations(scenes.size(), mpi.rank(), mpi.size());
  std::vector<validation::RunRecord> local;
  local.reserve(mine.size());
  for (std::size_t k = 0; k < mine.size(); ++k) {
    const std::size_t i = mine[k];
    if (options.record_dir.empty()) {
      local.push_back(run_one_realisation(scenes[i], options.record));
    } else {
      const std::string scene_toml = scene_to_toml(scenes[i]);
      validation::RunRecord kept;
      if (options.resume && read_kept_record(options.record_dir, i, scene_toml, kept)) {
        local.push_back(std::move(kept));
        if (options.on_resumed) options.on_resumed(i);
      } else {
        local.push_back(run_one_realisation(scenes[i], options.record));
        const nlohmann::json j = {{"index", i},
                                  {"scene", scene_toml},
                                  {"executable", std::to_string(executable_fingerprint())},
                                  {"record", record_to_json(local.back())}};
        // A record that cannot be kept costs only the resume; the run goes on.
        if (write_file_atomic(record_path(options.record_dir, i), j.dump(), Durability::kNoFsync) != IoStatus::kOk)
          std::fprintf(stderr, "crushbench: cannot keep %s\n", record_path(options.record_dir, i).c_str());
      }
    }
    if (options.on_done) options.on_done(i, k + 1, mine.size());
  }
  if (!distributed) {
    out = std::move(local);
    return EnsembleStatus::kOk;
  }

  const std::size_t ranks = static_cast<std::size_t>(mpi.size());
  if (!mpi.is_root()) {
    for (const auto& r : local)
      if (!send_text(record_to_json(r).dump(), why)) {
        why = "rank " + std::to_string(mpi.rank()) + ": " + why;
        return EnsembleStatus::kTransportFailed;
      }
    return EnsembleStatus::kOk;
  }
  // Rank 0: realisation i comes from rank i % P; messages from one rank arrive in the order it sent
  // them (MPI's non-overtaking rule), which is its realisations in ascending order.
  out.resize(scenes.size());
  std::string text;
  EnsembleStatus status = EnsembleStatus::kOk;
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    const int from = static_cast<int>(i % ranks);
    if (from == 0) {
      out[i] = std::move(local[i / ranks]);
      continue;
    }
    // Keep receiving after a decode failure: the senders must not be left blocked.
    std::string err;
    if (!receive_text(from, text, err)) {
      why = err;
      return EnsembleStatus::kTransportFailed;
    }
    if (status == EnsembleStatus::kOk) {
      const RecordJsonStatus rs = record_from_json_text(text, out[i], err);
      if (rs != RecordJsonStatus::kOk) {
        status = EnsembleStatus::kDecodeFailed;
        why = "realisation " + std::to_string(i) + " from rank " + std::to_string(from) + ": " + to_string(rs) +
              ": " + err;
      }
    }
  }
  if (status != EnsembleStatus::kOk) out.clear();
  return status;
}

}  // namespace crush::io
