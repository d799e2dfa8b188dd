// checkpoint.bin: everything a resumed run needs to continue bit for bit where the checkpoint was
// taken: the resolved scene (TOML, so the resume rebuilds the same Simulation), Simulation::State,
// World::State, every body (id, body-frame shape with its exact face planes, mass properties, pose,
// velocities, generation, P_f sample), the break events, and the run loop's state (last row, snapshots
// taken, solver statistics so far) with the runner's (timeseries rows written, ParaView frames).
//
// Format (version 3), little-endian host layout (the header carries an endianness marker and the reader
// refuses a foreign one): "CRUSHCKP" | u32 version | u32 0x01020304 | payload | u64 FNV-1a of payload.
// Doubles are their raw IEEE-754 bits, so write -> read gives the same bits.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "app/io/atomic_file.h"
#include "solver/dynamics/body.h"
#include "solver/dynamics/world.h"
#include "solver/scene/run_loop.h"
#include "solver/scene/simulation.h"

namespace crush::io {

// 2: the warm-start memory; 3: the run loop's state (solver/scene/run_loop.h) replaces the runner's own
// phase, row and snapshot bookkeeping (Simulation::State::phase is the run phase, never kDone).
inline constexpr std::uint32_t kCheckpointVersion = 4;

struct PvdEntry {
  std::int64_t frame = 0;  // the <n> of vtk/grains_<n>.vtp and vtk/forces_<n>.vtp
  double time_s = 0.0;
};

// What `crushbench run` keeps beyond the simulation: the run loop's state (last row, snapshots taken,
// solver statistics so far) and the files' own bookkeeping.
struct RunnerState {
  RunLoopState loop;
  std::int64_t timeseries_rows = 0;   // data rows of timeseries.csv to keep on resume
  std::vector<PvdEntry> vtk_frames;
  double wall_time_s = 0.0;           // of the processes before this one
};

// A body's face planes as stored (the rebuilt shape's planes may differ in the last bits, see below).
struct StoredPlanes {
  std::vector<Vec3> normals;
  std::vector<double> offsets;
};

struct Checkpoint {
  std::string scene_toml;
  Simulation::State sim;
  World::State world;
  std::vector<Body> bodies;
  std::vector<BreakEvent> events;
  World::WarmStartState warm;   // impulses and common-plane caches of the last step (empty: warm start off)
  RunnerState runner;
  // Filled by decode: the planes stored for each body, and whether the rebuilt shape has them bit for
  // bit. A body-frame shape made by make_body() carries planes rotated from the world shape, which
  // from_faces does not recompute exactly; decode then adopts the stored planes
  // (ConvexPolyhedron::adopt_face_planes, within tol::kStoredPlaneMatch). A shape whose stored planes are
  // refused stays inexact: the caller may substitute an identical shape it has and reports the rest.
  std::vector<StoredPlanes> stored_planes;
  std::vector<std::uint8_t> planes_exact;
};

enum class CheckpointStatus : std::uint8_t {
  kOk = 0,
  kNotFound,       // no file
  kBadMagic,       // not a crushbench checkpoint
  kBadVersion,     // another format version
  kForeignEndian,  // written on a machine of the other byte order
  kTruncated,      // shorter than its contents say
  kChecksum,       // contents do not match the stored checksum
  kCorrupt,        // a value out of its range (enum, count, shape that does not rebuild)
  kWriteFailed,    // see the IoStatus of write_file_atomic
};
const char* to_string(CheckpointStatus s);

std::string encode_checkpoint(const Checkpoint& c);
// `why` names the field that failed (for kCorrupt, kTruncated).
CheckpointStatus decode_checkpoint(const std::string& bytes, Checkpoint& out, std::string& why);

CheckpointStatus write_checkpoint(const std::string& path, const Checkpoint& c);
CheckpointStatus read_checkpoint(const std::string& path, Checkpoint& out, std::string& why);

}  // namespace crush::io
