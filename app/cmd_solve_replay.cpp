// crushbench solve-replay: a paired comparison of contact-solve settings on a run's own problems.
//
// The scene runs as `crushbench run` would (its own solve settings decide the trajectory); before each solve
// of a loading step (World::set_solve_observer) every setting solves the same problem from the same warm start,
// on copies. So the settings meet the same problems in the same order, and their counts differ only by what
// the settings do. Separate runs are not paired: a solve that stops at a different answer changes every later
// step (measured in a scratch build: a setting that cut the capped share of three seeds' loading from 15.3% to
// 8.6% in separate runs left more solves unconverged, 170 against 159 of 532, on one seed's problems paired).
//
// Writes OUT/solve_replay.json (the scene; the first fracture's step and plate force; per setting and phase
// the solves, unconverged solves by status, Newton iterations, sweeps, CPU seconds, largest error) and
// OUT/solves.csv (one row per solve and setting), both atomically: at the end ("complete": true), and on the
// way, after any step that ends --flush-s seconds (wall) after the last write, and when SIGINT or SIGTERM stops
// the replay between two steps (exit 130 / 143), with "complete": false and "stop" "running" or "interrupted".
// So a replay that is stopped or killed keeps what it had counted up to its last write. Prints a table.
#include <time.h>

#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/command.h"
#include "app/io/atomic_file.h"
#include "app/io/run_checks.h"
#include "app/io/scene_file.h"
#include "app/io/signal_guard.h"
#include "solver/dynamics/friction_solver.h"
#include "solver/scene/scene_mapping.h"
#include "solver/scene/simulation.h"

namespace {

using crush::app::UsageError;

// The keys a setting may change: those World::solve_contacts turns into the solve's options
// (friction_solver_options). Others change the problem itself, not how it is solved.
const std::set<std::string> kSettingKeys = {
    "solver.method",           "solver.gs_tolerance",       "solver.gs_max_iterations",
    "solver.gs_order",         "solver.newton_warmup_tolerance", "solver.newton_warmup_sweeps",
    "solver.newton_max_iterations", "solver.newton_inner", "solver.newton_anderson_memory"};

struct Setting {
  std::string label;
  std::vector<std::string> assignments;
  crush::FrictionSolverOptions options;
};

struct Tally {
  long solves = 0, unconverged = 0, newton = 0, sweeps = 0;
  double cpu_s = 0.0, max_error = 0.0;
  std::map<std::string, long> by_status;
  void add(const crush::FrictionSolverResult& r, double cpu) {
    ++solves;
    if (r.status != crush::FrictionSolveStatus::kConverged) {
      ++unconverged;
      ++by_status[crush::to_string(r.status)];
    }
    newton += r.newton_iterations;
    sweeps += r.sweeps;
    cpu_s += cpu;
    max_error = std::max(max_error, r.error);
  }
  nlohmann::json json() const {
    return {{"solves", solves},       {"unconverged", unconverged}, {"unconverged_by_status", by_status},
            {"newton_iterations", newton}, {"sweeps", sweeps},      {"cpu_s", cpu_s},
            {"max_error", max_error}};
  }
};

double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

struct ReplayCliOptions {
  std::string scene_path, out_dir;
  std::vector<std::string> overrides, settings;
  std::int64_t seed = -1;
  double flush_s = 60.0;
};

// "LABEL:key=value,key=value" -> a setting; the keys are checked by the scene file's own parser (a wrong key
// or value is named), and a key that is not a solve setting is refused.
Setting parse_setting(const std::string& text, const crush::Scene& base) {
  const auto colon = text.find(':');
  Setting s;
  s.label = text.substr(0, colon);
  if (s.label.empty() || s.label.find_first_of(" ,=\t") != std::string::npos)
    throw UsageError("--setting '" + text + "': expected LABEL:key=value,... with a label of no spaces, commas or '='");
  crush::Scene scene = base;
  if (colon != std::string::npos) {
    std::stringstream rest(text.substr(colon + 1));
    std::string a;
    while (std::getline(rest, a, ',')) {
      if (a.empty()) continue;
      const std::string key = a.substr(0, a.find('='));
      if (!kSettingKeys.count(key))
        throw UsageError("--setting " + s.label + ": '" + key +
                         "' is not a solve setting (one of solver.method, solver.gs_*, solver.newton_*)");
      try {
        crush::io::apply_override(scene, a);
        crush::io::validate_scene(scene, "--setting " + s.label);
      } catch (const crush::io::SceneError& e) {
        throw UsageError("--setting " + s.label + ": " + e.what());
      }
      s.assignments.push_back(a);
    }
  }
  s.options = crush::friction_solver_options(crush::world_params(scene, crush::Phase::kLoading));
  return s;
}

int run_replay(const ReplayCliOptions& o) {
  if (o.scene_path.empty()) throw UsageError("give a SCENE file");
  if (o.out_dir.empty()) throw UsageError("give --out DIR");
  if (o.settings.empty()) throw UsageError("give at least one --setting LABEL:key=value,...");
  if (!(o.flush_s >= 0.0) || !std::isfinite(o.flush_s))
    throw UsageError("--flush-s " + (std::ostringstream() << o.flush_s).str() + ": give a finite number of seconds >= 0");
  const std::uint64_t seed = static_cast<std::uint64_t>(o.seed);
  crush::Scene scene;
  try {
    scene = crush::io::resolve_scene(o.scene_path, o.overrides, o.seed >= 0 ? &seed : nullptr);
  } catch (const crush::io::SceneError& e) {
    throw UsageError(e.what());
  }
  std::vector<Setting> settings;
  std::set<std::string> labels;
  settings.push_back(parse_setting("scene", scene));   // the run's own settings, solved like the others
  labels.insert("scene");
  for (const std::string& t : o.settings) {
    settings.push_back(parse_setting(t, scene));
    if (!labels.insert(settings.back().label).second)
      throw UsageError("--setting: the label '" + settings.back().label + "' is given twice (or is 'scene')");
  }
  crush::BuildResult built = crush::Simulation::build(scene);
  if (!built.ok()) throw UsageError("scene " + o.scene_path + ": " + built.message);
  crush::Simulation& sim = *built.simulation;

  // Per setting: the solves before the first fracture and after it.
  std::vector<Tally> before(settings.size()), after(settings.size());
  std::ostringstream rows;
  rows << "step,solve,phase,setting,contacts,status,newton_iterations,sweeps,error,cpu_s\n";
  rows << std::setprecision(9);
  bool loading = false;
  int solve_in_step = 0;
  long solves = 0;
  sim.mutable_world().set_solve_observer(
      // The settings' options come from the same scene mapping as the world's (threads included), so the
      // world's own options (the third argument) are not needed: 'scene' reproduces them.
      [&](const crush::FrictionContactProblem& p, const Eigen::VectorXd& r0, const crush::FrictionSolverOptions&) {
        if (!loading) return;
        const bool broken = sim.first_break().has_value();
        const std::int64_t step = sim.world().step_count() + 1;   // the step being taken
        for (std::size_t k = 0; k < settings.size(); ++k) {
          const crush::FrictionSolverOptions& opt = settings[k].options;
          Eigen::VectorXd r = r0, u;
          const double t0 = thread_cpu_seconds();
          const crush::FrictionSolverResult res = crush::solve_friction_contact(p, opt, r, u);
          const double cpu = thread_cpu_seconds() - t0;
          (broken ? after : before)[k].add(res, cpu);
          rows << step << ',' << solve_in_step << ',' << (broken ? "broken" : "intact") << ',' << settings[k].label << ','
               << p.contacts << ',' << crush::to_string(res.status) << ',' << res.newton_iterations << ','
               << res.sweeps << ',' << res.error << ',' << cpu << '\n';
        }
        ++solve_in_step;
        ++solves;
      });
  // Both files, atomically (the folder is made at the first write, after every input check).
  const nlohmann::json scene_json = crush::io::scene_to_json(scene);
  auto write_outputs = [&](bool complete, const std::string& stop) {
    nlohmann::json j;
    j["complete"] = complete;
    j["scene"] = scene_json;
    j["stop"] = stop;
    j["steps"] = sim.world().step_count();
    j["loading_steps"] = sim.loading_steps();
    j["first_break_step"] = sim.first_break() ? nlohmann::json(sim.first_break()->step) : nlohmann::json(nullptr);
    // The grains' force on the top plate in the step of the first fracture (N).
    j["first_break_top_force_N"] =
        sim.first_break() ? nlohmann::json(sim.first_break()->top_force_N) : nlohmann::json(nullptr);
    j["solves_per_setting"] = solves;
    for (std::size_t k = 0; k < settings.size(); ++k) {
      nlohmann::json s;
      s["assignments"] = settings[k].assignments;
      s["before_first_break"] = before[k].json();
      s["after_first_break"] = after[k].json();
      j["settings"][settings[k].label] = s;
    }
    std::error_code ec;
    std::filesystem::create_directories(o.out_dir, ec);
    for (const auto& [name, text] : {std::pair<std::string, std::string>{"solves.csv", rows.str()},
                                     {"solve_replay.json", j.dump(2) + "\n"}}) {
      const std::string path = o.out_dir + "/" + name;
      if (crush::io::write_file_atomic(path, text) != crush::io::IoStatus::kOk) {
        std::cerr << "crushbench solve-replay: error: cannot write " << path << "\n";
        return false;
      }
    }
    return true;
  };

  crush::io::SignalGuard guard;
  using clock = std::chrono::steady_clock;
  auto last_write = clock::now();
  while (!crush::is_stopped(sim.status())) {
    if (const int sig = crush::io::pending_signal()) {
      if (!write_outputs(false, "interrupted")) return crush::app::kExitFailure;
      std::cerr << "crushbench solve-replay: interrupted by " << crush::io::signal_name(sig)
                << " at step " << sim.world().step_count() << "; " << o.out_dir
                << " holds the counts up to it (\"complete\": false)\n";
      return crush::io::interrupted_exit_code(sig);
    }
    loading = sim.run_phase() == crush::Phase::kLoading;
    solve_in_step = 0;
    sim.step();
    if (std::chrono::duration<double>(clock::now() - last_write).count() >= o.flush_s) {
      if (!write_outputs(false, "running")) return crush::app::kExitFailure;
      last_write = clock::now();
    }
  }
  if (crush::is_failure(sim.status()))
    std::cerr << "crushbench solve-replay: note: the run stopped with " << crush::to_string(sim.status())
              << "; the counts cover the solves up to it\n";
  if (!write_outputs(true, crush::to_string(sim.status()))) return crush::app::kExitFailure;
  std::cout << "solves per setting: " << solves << " (first break at step "
            << (sim.first_break() ? std::to_string(sim.first_break()->step) : std::string("none")) << ")\n";
  std::cout << std::left << std::setw(24) << "setting" << std::right << std::setw(22) << "unconverged/solves"
            << std::setw(12) << "Newton" << std::setw(10) << "CPU s" << "   (before first break | after)\n";
  for (std::size_t k = 0; k < settings.size(); ++k) {
    const Tally& b = before[k];
    const Tally& a = after[k];
    std::ostringstream uc;
    uc << b.unconverged << "/" << b.solves << " | " << a.unconverged << "/" << a.solves;
    std::cout << std::left << std::setw(24) << settings[k].label << std::right << std::setw(22) << uc.str()
              << std::setw(12) << (b.newton + a.newton) << std::setw(10) << std::fixed << std::setprecision(2)
              << (b.cpu_s + a.cpu_s) << std::defaultfloat << "\n";
  }
  return crush::app::kExitOk;
}

const bool registered = crush::app::register_command(
    {"solve-replay",
     "Run a scene and solve each loading step's contact problem also with other solve settings, from the same "
     "warm start (a paired comparison)",
     [](CLI::App& sub) {
       auto o = std::make_shared<ReplayCliOptions>();
       sub.add_option("scene", o->scene_path, "scene file (TOML)");
       sub.add_option("--out", o->out_dir, "output folder: solve_replay.json, solves.csv");
       sub.add_option("--set", o->overrides, "override a scene key of the run: key=value")
           ->expected(1)
           ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
       sub.add_option("--setting", o->settings,
                      "a solve setting to compare: LABEL:key=value,... (solver.method, solver.gs_*, solver.newton_*); "
                      "the run's own is always there as 'scene'")
           ->expected(1)
           ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
       sub.add_option("--seed", o->seed, "random seed (overrides the scene's seed)")->check(crush::app::seed_range());
       sub.add_option("--flush-s", o->flush_s,
                      "write the files (\"complete\": false) after a step that ends this long (wall seconds) after "
                      "the last write; 0: after every step (default 60)");
       return [o]() { return run_replay(*o); };
     }});

}  // namespace
