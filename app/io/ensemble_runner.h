// Running a list of realisations (one Scene each, seeds set) serially or spread over MPI ranks, with the
// records merged on rank 0 in realisation order. `crushbench ensemble` and `crushbench validate` both
// run through here, so `mpirun -n P crushbench validate --tier full ...` spreads a validation over a
// cluster.
//
// MPI is used only when the process was started by an MPI launcher: Open MPI's mpirun/orterun sets
// OMPI_COMM_WORLD_SIZE, a PMIx launcher (srun --mpi=pmix) sets PMIX_RANK. Otherwise MPI_Init is never
// called and a plain `crushbench ...` is rank 0 of 1. As root, Open MPI's mpirun refuses to start
// unless OMPI_ALLOW_RUN_AS_ROOT=1 and OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 are set.
//
// Split: rank r of P runs realisations i with i % P == r (round robin: deterministic, and realisations
// of one size that sit next to each other in a case's list land on different ranks). Each rank
// serialises its records with record_to_json (exact, app/io/record_json.h) and sends them to rank 0 by
// point-to-point messages (length, then the text in chunks below INT_MAX bytes, so no record or rank
// total is limited to 2 GB as MPI_Gatherv's int counts would be); rank 0 receives them in realisation
// order and parses them back. A realisation's record does not depend on the rank that ran it, so the
// merged vector equals the serial one (wall times aside).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "solver/scene/scene.h"
#include "validation/ensemble.h"

namespace crush::io {

// Whether an MPI launcher started this process (see the top of this file).
bool launched_by_mpi();
// This process's rank as the launcher announced it (OMPI_COMM_WORLD_RANK, else PMIX_RANK), known before
// MPI_Init: lets the commands print an input error once (rank 0) instead of once per rank. 0 without a launcher.
int launcher_rank();

// The MPI lifetime of one command. At most one per process (MPI cannot be initialised twice).
class MpiSession {
 public:
  // Calls MPI_Init only when launched_by_mpi(); otherwise rank 0 of 1 with no MPI call.
  MpiSession();
  // finalize(); while an exception unwinds with other ranks alive it calls MPI_Abort instead (they
  // may be blocked waiting for this rank), after one line on stderr.
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

  bool active() const { return active_; }   // MPI initialised and not yet finalised
  int rank() const { return rank_; }
  int size() const { return size_; }
  bool is_root() const { return rank_ == 0; }

  // True on every rank when `local_ok` is true on every rank (a collective; without MPI: local_ok).
  bool all_ok(bool local_ok) const;
  // Ends MPI (idempotent). Call once the records are merged, so the rest of a command (evaluation,
  // writing, plots on rank 0) runs and fails like a serial run.
  void finalize();
  // Ends the whole job after an error that leaves other ranks waiting (a failed transfer): one line
  // "crushbench: rank R of P: <message>" on stderr, then MPI_Abort (exit code 1). Without an active
  // multi-rank session it throws std::runtime_error(message) instead.
  [[noreturn]] void abort_job(const std::string& message);

 private:
  bool active_ = false;
  int rank_ = 0;
  int size_ = 1;
};

// The realisations rank `rank` of `ranks` runs, ascending: i in [0, count) with i % ranks == rank.
std::vector<std::size_t> owned_realisations(std::size_t count, int rank, int ranks);

enum class EnsembleStatus : std::uint8_t {
  kOk = 0,
  kNotActive,        // the session was finalised before the run
  kTransportFailed,  // an MPI call returned an error
  kDecodeFailed,     // rank 0 could not read a record sent by another rank
};
const char* to_string(EnsembleStatus s);

struct EnsembleOptions {
  validation::RecordOptions record;
  // Non-empty: every rank writes each finished record to record_dir/realisation_<i>.json (atomically, with
  // the scene as exact TOML and the fingerprint of this executable), so a run that is stopped keeps the
  // realisations it had finished. The folder must exist.
  std::string record_dir;
  // With record_dir: a realisation whose file holds the same scene and the same executable fingerprint
  // is read back instead of run (bit-identical records; wall time is that of the first run). Any other
  // file (another scene, another build, unreadable) is run again and overwritten.
  bool resume = false;
  // Called on each rank for every realisation read back from record_dir instead of run.
  std::function<void(std::size_t index)> on_resumed;
  // Called on each rank after each of its own realisations: (realisation index, done on this rank,
  // total on this rank).
  std::function<void(std::size_t index, std::size_t done, std::size_t total)> on_done;
};

// Runs the realisations. On rank 0 `out` holds every record in the order of `scenes`; on the other
// ranks `out` is empty. Every rank must call it with the same scenes. A realisation that throws gives
// a record with status "internal_error" (ok false, error = the message), so one bad realisation never
// leaves the other ranks waiting. On failure `why` says what and which rank.
EnsembleStatus run_ensemble(const MpiSession& mpi, const std::vector<Scene>& scenes, const EnsembleOptions& options,
                            std::vector<validation::RunRecord>& out, std::string& why);

// FNV-1a (64 bit) of this process's executable file (/proc/self/exe): the same number means the same
// code. 0 when the file cannot be read (resume then never matches).
std::uint64_t executable_fingerprint();

// One realisation as run_ensemble runs it (exceptions become an "internal_error" record).
validation::RunRecord run_one_realisation(const Scene& scene, const validation::RecordOptions& options);

}  // namespace crush::io
