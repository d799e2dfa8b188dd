// crushbench ensemble SCENE --realizations N --out DIR [--set key=value ...] [--seed S]: N realisations of
// one scene, realisation k with seed S + k (S: --seed, else the scene's seed), run serially or, under
// `mpirun -n P`, spread over P ranks (app/io/ensemble_runner.h); rank 0 writes DIR/ensemble.json
// atomically, the other ranks write nothing.
//
// ensemble.json: the header (scene, base seed, counts, ranks, wall time), then "realisations": one
// record per line in realisation order (app/io/record_json.h: seed, status, first_break, final counts,
// wall time, the time series and snapshots as columns; each with its "index"), then "complete": true as
// the last key. Doubles read back to the same bits, so a serial run and an MPI run with the same seeds
// give the same realisation records, wall times aside.
//
// Exit codes: 0 all realisations ended by a stop criterion; 1 some did not (NaN/inf state, a build error,
// an internal error: the file says which) or ensemble.json could not be written; 2 bad flags or scene
// (one line on stderr, nothing written).
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>
#include <system_error>

#include <nlohmann/json.hpp>

#include "app/command.h"
#include "app/io/atomic_file.h"
#include "app/io/ensemble_runner.h"
#include "app/io/record_json.h"
#include "app/io/run_checks.h"
#include "app/io/scene_file.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct EnsembleCliOptions {
  std::string scene_path;
  std::string out_dir;
  std::vector<std::string> overrides;
  std::int64_t seed = -1;
  int realizations = 0;
  int series_every = crush::validation::RecordOptions{}.series_every;
  bool quiet = false;
};

// The file, assembled by hand so that the realisations are one line each and "complete" is the last key.
std::string ensemble_json(const EnsembleCliOptions& o, const crush::Scene& base, int ranks, double wall_s,
                          const std::vector<crush::validation::RunRecord>& records) {
  int ok = 0;
  for (const auto& r : records) ok += r.ok;
  const json header = {
      {"format", "crushbench-ensemble/1"},
      {"version", CRUSHBENCH_VERSION},
      {"scene_file", o.scene_path},
      {"overrides", o.overrides},
      {"scene", crush::io::scene_to_json(base)},
      {"base_seed", base.seed},
      {"seed_rule", "realisation k has seed base_seed + k"},
      {"realizations", records.size()},
      {"series_every", o.series_every},
      {"ranks", ranks},
      {"split", "realisation k ran on rank k % ranks"},
      {"ok", ok},
      {"failed", static_cast<int>(records.size()) - ok},
      {"wall_time_s", wall_s},
  };
  std::ostringstream s;
  s << "{\n";
  for (const auto& [key, value] : header.items()) s << json(key).dump() << ": " << value.dump() << ",\n";
  s << "\"realisations\": [\n";
  for (std::size_t i = 0; i < records.size(); ++i) {
    json r = crush::io::record_to_json(records[i]);
    r["index"] = i;
    s << r.dump() << (i + 1 < records.size() ? ",\n" : "\n");
  }
  s << "],\n\"complete\": true\n}\n";
  return s.str();
}

int run_ensemble_command(const EnsembleCliOptions& o);

// Bad input is found before MPI starts, identically on every rank: only rank 0 reports it.
int run_ensemble_once(const EnsembleCliOptions& o) {
  try {
    return run_ensemble_command(o);
  } catch (const crush::app::UsageError&) {
    if (crush::io::launcher_rank() != 0) return crush::app::kExitUsage;
    throw;
  }
}

int run_ensemble_command(const EnsembleCliOptions& o) {
  using crush::app::UsageError;
  if (o.realizations < 1) throw UsageError("--realizations N is required (N >= 1)");
  if (o.out_dir.empty()) throw UsageError("--out DIR is required");
  crush::Scene base;
  try {
    const std::uint64_t seed = static_cast<std::uint64_t>(o.seed);
    base = crush::io::resolve_scene(o.scene_path, o.overrides, o.seed >= 0 ? &seed : nullptr);
    crush::io::check_scene_runnable(base, "scene " + o.scene_path);  // a stop that can trigger, dt, density
    std::string note;
    base.solver.threads = crush::io::usable_threads(base.solver.threads, note);
    if (!note.empty()) std::cerr << "crushbench ensemble: note: " << note << "\n";
  } catch (const crush::io::SceneError& e) {
    throw UsageError(e.what());
  }
  const auto n = static_cast<std::uint64_t>(o.realizations);
  // Every realisation seed S + k stays in the one seed range (so `run --seed` can take each of them).
  if (base.seed > crush::app::kMaxSeed - (n - 1))
    throw UsageError("seed " + std::to_string(base.seed) + " + " + std::to_string(n - 1) + " (the last realisation) is above " +
                     std::to_string(crush::app::kMaxSeed) + " (seeds are integers in [0, 2^63-1])");
  std::vector<crush::Scene> scenes(static_cast<std::size_t>(n), base);
  for (std::size_t k = 0; k < scenes.size(); ++k) scenes[k].seed = base.seed + k;

  crush::io::MpiSession mpi;
  // Only rank 0 touches DIR; every rank learns whether it could, so all stop together.
  std::error_code ec;
  if (mpi.is_root()) fs::create_directories(o.out_dir, ec);
  if (!mpi.all_ok(!ec)) {
    mpi.finalize();
    if (mpi.is_root()) throw UsageError("--out '" + o.out_dir + "': cannot create: " + ec.message());
    return crush::app::kExitUsage;
  }

  const bool show = mpi.is_root() && !o.quiet && isatty(2);
  crush::io::EnsembleOptions eo;
  eo.record.series_every = o.series_every;
  eo.on_done = [&](std::size_t, std::size_t done, std::size_t total) {
    if (!show) return;
    std::cerr << "\rensemble: " << done << "/" << total << " realisations";
    if (mpi.size() > 1) std::cerr << " on rank 0 of " << mpi.size();
    std::cerr << (done == total ? "\n" : "") << std::flush;
  };
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<crush::validation::RunRecord> records;
  std::string why;
  const crush::io::EnsembleStatus st = crush::io::run_ensemble(mpi, scenes, eo, records, why);
  if (st != crush::io::EnsembleStatus::kOk) mpi.abort_job(std::string(crush::io::to_string(st)) + ": " + why);
  const int ranks = mpi.size();
  mpi.finalize();
  if (!mpi.is_root()) return crush::app::kExitOk;

  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string path = (fs::path(o.out_dir) / "ensemble.json").string();
  const crush::io::IoStatus ws = crush::io::write_file_atomic(path, ensemble_json(o, base, ranks, wall, records));
  if (ws != crush::io::IoStatus::kOk) {
    std::cerr << "crushbench ensemble: error: cannot write " << path << ": " << crush::io::to_string(ws) << "\n";
    return crush::app::kExitFailure;
  }
  int ok = 0;
  for (const auto& r : records) ok += r.ok;
  std::cout << "ensemble: " << records.size() << " realisations (" << ok << " ok, " << records.size() - ok
            << " failed), seeds " << base.seed << ".." << base.seed + n - 1 << ", " << ranks << " rank"
            << (ranks > 1 ? "s" : "") << ", " << wall << " s -> " << path << "\n";
  return ok == static_cast<int>(records.size()) ? crush::app::kExitOk : crush::app::kExitFailure;
}

const bool registered = crush::app::register_command(
    {"ensemble", "Run N realisations of a scene (seeds S..S+N-1), serially or over MPI ranks, into ensemble.json",
     [](CLI::App& sub) {
       auto o = std::make_shared<EnsembleCliOptions>();
       sub.add_option("scene", o->scene_path, "scene file (TOML)")->required();
       sub.add_option("--realizations,--realisations", o->realizations, "number of realisations N")
           ->required()
           ->check(CLI::Range(1, 1000000));
       sub.add_option("--out", o->out_dir, "output folder for ensemble.json (rank 0 creates it)")->required();
       sub.add_option("--set", o->overrides, "override a scene key: key=value (value a TOML literal or a word)")
           ->expected(1)
           ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
       sub.add_option("--seed", o->seed, "seed S of realisation 0 (realisation k: S + k); default the scene's seed")
           ->check(crush::app::seed_range());
       sub.add_option("--series-every", o->series_every, "loading steps between time-series rows")
           ->check(CLI::Range(1, std::numeric_limits<int>::max()));
       sub.add_flag("--quiet", o->quiet, "no progress line");
       return [o]() { return run_ensemble_once(*o); };
     }});

}  // namespace
