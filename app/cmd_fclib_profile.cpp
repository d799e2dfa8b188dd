// crushbench fclib-profile [FOLDER|FILE ...] --out DIR [--tolerances 1e-4,1e-6,1e-8] [--timeout-s S]
//                          [--memory-mb M] [--methods a,b,...] [--max-iter N] [--min-time-s T] [--no-plot]
//
// A peer's test suite as a benchmark (issue 13): every 3-D friction-contact problem of the given folders
// (FCLIB .hdf5 in local or global form, Siconos' text .dat) solved by each of our methods
// (friction_methods(), "crush_<method>") and by Siconos NSGS, NSN_AC and PROX at each tolerance, each
// solve in a forked child with bounded address space, CPU and wall time (reference/fclib_profile.h). Every
// answer is measured by our fc3d_error; a solver solves a problem when that error is <= the tolerance.
//
// Output: DIR/profile.json (per problem: name, contacts, per solver and tolerance: status, error,
// iterations, seconds, reason; then the Dolan-More ratios per tolerance; "complete": true last, and
// rewritten atomically after every problem with "complete": false while the run goes on), DIR/profile.md
// (a table per tolerance) and DIR/profile_<tol>.png drawn by scripts/plot_profile.py (Debian's python3
// with matplotlib). Exit 0 when the run finished (failures of solvers are results), 1 when the plot
// failed, 2 on bad input (nothing written).
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include <nlohmann/json.hpp>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "app/command.h"
#include "app/io/atomic_file.h"
#include "reference/fclib_profile.h"
#include "reference/perf_profile.h"
#include "reference/problem_file.h"

namespace crush::app {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

struct ProfileOptions {
  std::vector<std::string> inputs;
  std::string out;
  std::string tolerances = "1e-4,1e-6,1e-8";
  double timeout_s = 20.0;
  double memory_mb = 4096.0;
  std::vector<std::string> methods;
  int max_iterations = 100000;
  double min_time_s = 0.02;
  bool no_plot = false;
  std::string python = CRUSHBENCH_PYTHON_EXE;
  std::string script = std::string(CRUSHBENCH_DATA_DIR) + "/../scripts/plot_profile.py";
};

// The shortest "%.Ne" that reads back as the same double: 1e-04, 2.5e-07.
std::string tolerance_key(double t) {
  char buf[40];
  for (int digits = 0; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*e", digits, t);
    if (std::strtod(buf, nullptr) == t) break;
  }
  return buf;
}

std::vector<double> parse_tolerances(const std::string& text) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || end == item.c_str() || *end != '\0' || errno != 0 || !std::isfinite(v) || !(v > 0.0) ||
        !(v < 1.0)) {
      throw UsageError("--tolerances: '" + item + "' is not a tolerance in (0, 1)");
    }
    if (std::find(out.begin(), out.end(), v) == out.end()) out.push_back(v);
  }
  if (out.empty()) throw UsageError("--tolerances: no tolerance given in '" + text + "'");
  return out;
}

ordered_json number_or_null(double x) { return std::isfinite(x) ? ordered_json(x) : ordered_json(nullptr); }

struct ProblemEntry {
  std::string name;
  std::string path;
  std::string format;
  std::string title;
  int contacts = 0;
  bool skipped = false;
  std::string status;   // reader status
  std::string reason;   // why skipped
  // results[solver][tolerance index]
  std::vector<std::vector<ProfileRecord>> results;
};

ordered_json record_json(const ProfileRecord& r) {
  ordered_json j;
  j["status"] = to_string(r.outcome);
  j["error"] = r.error >= 0.0 ? number_or_null(r.error) : ordered_json(nullptr);
  j["iterations"] = r.iterations;
  j["seconds"] = r.seconds >= 0.0 ? number_or_null(r.seconds) : ordered_json(nullptr);
  j["repetitions"] = r.repetitions;
  j["solver_status"] = r.solver_status;
  j["reason"] = r.reason;
  return j;
}

// times[p][s] of the profiled (not skipped) problems at tolerance index k.
std::vector<std::vector<double>> solve_times(const std::vector<ProblemEntry>& problems, std::size_t solvers,
                                             std::size_t k) {
  std::vector<std::vector<double>> times;
  for (const ProblemEntry& p : problems) {
    if (p.skipped) continue;
    std::vector<double> row(solvers, -1.0);
    for (std::size_t s = 0; s < solvers; ++s) {
      const ProfileRecord& r = p.results[s][k];
      if (r.solved()) row[s] = r.seconds;
    }
    times.push_back(row);
  }
  return times;
}

ordered_json build_json(const ProfileOptions& o, const std::vector<double>& tols, const std::vector<std::string>& names,
                        const std::vector<ProblemEntry>& problems, bool complete) {
  ordered_json j;
  j["command"] = "fclib-profile";
  j["inputs"] = o.inputs;
  ordered_json tj = ordered_json::array();
  for (double t : tols) tj.push_back(t);
  j["tolerances"] = tj;
  j["solvers"] = names;
  j["limits"] = {{"timeout_s", o.timeout_s},   {"wall_limit_s", 2.0 * o.timeout_s + 1.0},
                 {"memory_mb", o.memory_mb},   {"max_iterations", o.max_iterations},
                 {"min_time_s", o.min_time_s}, {"threads", 1}};
  j["error_measure"] = "fc3d_error (Siconos 4.4 fc3d_compute_error, norm |q|), solved when <= tolerance";
  ordered_json pj = ordered_json::array();
  for (const ProblemEntry& p : problems) {
    ordered_json e;
    e["name"] = p.name;
    e["path"] = p.path;
    e["format"] = p.format;
    if (!p.title.empty()) e["title"] = p.title;
    if (p.skipped) {
      e["skipped"] = true;
      e["status"] = p.status;
      e["reason"] = p.reason;
    } else {
      e["contacts"] = p.contacts;
      ordered_json res;
      for (std::size_t s = 0; s < names.size() && s < p.results.size(); ++s) {
        ordered_json per;
        for (std::size_t k = 0; k < tols.size() && k < p.results[s].size(); ++k) {
          per[tolerance_key(tols[k])] = record_json(p.results[s][k]);
        }
        res[names[s]] = per;
      }
      e["results"] = res;
    }
    pj.push_back(e);
  }
  j["problems"] = pj;
  if (complete) {
    ordered_json profiles = ordered_json::array();
    for (std::size_t k = 0; k < tols.size(); ++k) {
      const PerformanceProfile prof = performance_profile(solve_times(problems, names.size(), k));
      ordered_json pr;
      pr["tolerance"] = tols[k];
      pr["key"] = tolerance_key(tols[k]);
      pr["problems"] = prof.problems;
      pr["unsolved_by_all"] = prof.unsolved_by_all;
      ordered_json sj = ordered_json::array();
      for (int s = 0; s < prof.solvers; ++s) {
        ordered_json one;
        one["name"] = names[static_cast<std::size_t>(s)];
        one["solved"] = prof.solved[static_cast<std::size_t>(s)];
        one["rho_1"] = prof.rho(s, 1.0);
        one["ratios"] = prof.sorted_ratios(s);
        sj.push_back(one);
      }
      pr["solvers"] = sj;
      profiles.push_back(pr);
    }
    j["profiles"] = profiles;
  }
  j["complete"] = complete;
  return j;
}

// Numbers in the table and the messages: "%.2f", "%.3g", "%.1e" or "%g".
std::string fmt(char style, double x) {
  char buf[64];
  switch (style) {
    case 'f': std::snprintf(buf, sizeof buf, "%.2f", x); break;
    case '3': std::snprintf(buf, sizeof buf, "%.3g", x); break;
    case 'e': std::snprintf(buf, sizeof buf, "%.1e", x); break;
    default: std::snprintf(buf, sizeof buf, "%g", x); break;
  }
  return buf;
}

std::string build_markdown(const ProfileOptions& o, const std::vector<double>& tols,
                           const std::vector<std::string>& names, const std::vector<ProblemEntry>& problems) {
  std::ostringstream md;
  md << "# Performance profile: friction-contact problems\n\n";
  md << "`crushbench fclib-profile";
  for (const auto& in : o.inputs) md << " " << in;
  md << " --tolerances " << o.tolerances << " --timeout-s " << o.timeout_s << " --memory-mb " << o.memory_mb
     << "`\n\n";
  md << "Every answer is measured by `fc3d_error` (Siconos 4.4's `fc3d_compute_error`); a solver solves a problem "
        "when it is <= the tolerance. Each solve runs in its own child process (CPU limit "
     << o.timeout_s << " s, wall " << 2.0 * o.timeout_s + 1.0 << " s, address space " << o.memory_mb
     << " MB), one thread; times are the solve alone, the median of repetitions up to " << o.min_time_s
     << " s in total.\n\n";
  int skipped = 0;
  for (const auto& p : problems) skipped += p.skipped ? 1 : 0;
  for (std::size_t k = 0; k < tols.size(); ++k) {
    const PerformanceProfile prof = performance_profile(solve_times(problems, names.size(), k));
    md << "## Tolerance " << tolerance_key(tols[k]) << "\n\n";
    md << prof.problems << " problems, " << prof.unsolved_by_all << " solved by no solver. rho(tau): fraction of "
       << "all problems solved within tau x the best time.\n\n";
    md << "| solver | solved | rho(1) | rho(2) | rho(10) | rho(100) |\n| --- | --- | --- | --- | --- | --- |\n";
    for (int s = 0; s < prof.solvers; ++s) {
      md << "| " << names[static_cast<std::size_t>(s)] << " | " << prof.solved[static_cast<std::size_t>(s)] << " / "
         << prof.problems << " | " << fmt('f', prof.rho(s, 1.0)) << " | " << fmt('f', prof.rho(s, 2.0))
         << " | " << fmt('f', prof.rho(s, 10.0)) << " | " << fmt('f', prof.rho(s, 100.0)) << " |\n";
    }
    md << "\nSeconds per solve (or the failure and the error reached):\n\n| problem | contacts |";
    for (const auto& n : names) md << " " << n << " |";
    md << "\n| --- | --- |";
    for (std::size_t s = 0; s < names.size(); ++s) md << " --- |";
    md << "\n";
    for (const ProblemEntry& p : problems) {
      if (p.skipped) continue;
      md << "| " << p.name << " | " << p.contacts << " |";
      for (std::size_t s = 0; s < names.size(); ++s) {
        const ProfileRecord& r = p.results[s][k];
        if (r.solved()) {
          md << " " << fmt('3', r.seconds) << " |";
        } else if (r.error >= 0.0) {
          md << " " << to_string(r.outcome) << " (" << fmt('e', r.error) << ") |";
        } else {
          md << " " << to_string(r.outcome) << " |";
        }
      }
      md << "\n";
    }
    md << "\n";
  }
  if (skipped > 0) {
    md << "## Skipped files\n\n| file | status | reason |\n| --- | --- | --- |\n";
    for (const auto& p : problems) {
      if (p.skipped) md << "| " << p.name << " | " << p.status << " | " << p.reason << " |\n";
    }
    md << "\n";
  }
  return md.str();
}

void write_or_throw(const std::string& path, const std::string& data) {
  const io::IoStatus st = io::write_file_atomic(path, data, io::Durability::kNoFsync);
  if (st != io::IoStatus::kOk) throw std::runtime_error("cannot write " + path + ": " + io::to_string(st));
}

int run_fclib_profile(ProfileOptions o) {
  // ---- every check before anything is written
  if (o.inputs.empty()) throw UsageError("no input: give FCLIB/Siconos problem folders or files");
  if (o.out.empty()) throw UsageError("--out is required");
  const std::vector<double> tols = parse_tolerances(o.tolerances);
  if (!std::isfinite(o.timeout_s) || !(o.timeout_s > 0.0)) {
    throw UsageError("--timeout-s must be a positive number of seconds, not " + fmt('g', o.timeout_s));
  }
  if (!std::isfinite(o.memory_mb) || !(o.memory_mb >= 64.0)) {
    throw UsageError("--memory-mb must be at least 64, not " + fmt('g', o.memory_mb));
  }
  if (o.max_iterations < 1) throw UsageError("--max-iter must be at least 1, not " + std::to_string(o.max_iterations));
  if (!std::isfinite(o.min_time_s) || o.min_time_s < 0.0) {
    throw UsageError("--min-time-s must be >= 0, not " + fmt('g', o.min_time_s));
  }
  ProfileSolverCaps caps;
  caps.max_iterations = o.max_iterations;
  std::vector<ProfileSolver> all = profile_solvers(caps);
  std::vector<ProfileSolver> solvers;
  if (o.methods.empty()) {
    solvers = all;
  } else {
    for (const std::string& m : o.methods) {
      auto it = std::find_if(all.begin(), all.end(), [&](const ProfileSolver& s) { return s.name == m; });
      if (it == all.end()) {
        std::string known;
        for (const auto& s : all) known += (known.empty() ? "" : ", ") + s.name;
        throw UsageError("--methods: unknown solver '" + m + "' (known: " + known + ")");
      }
      if (std::none_of(solvers.begin(), solvers.end(), [&](const ProfileSolver& s) { return s.name == m; })) {
        solvers.push_back(*it);
      }
    }
  }
  std::vector<std::string> files;
  for (const std::string& in : o.inputs) {
    std::error_code ec;
    if (fs::is_directory(in, ec)) {
      const std::vector<std::string> listed = list_problem_files(in);
      files.insert(files.end(), listed.begin(), listed.end());
    } else if (fs::is_regular_file(in, ec)) {
      files.push_back(in);
    } else {
      throw UsageError("input '" + in + "' is neither a folder nor a file");
    }
  }
  if (files.empty()) throw UsageError("no problem files (.hdf5, .h5, .dat) in the inputs");
  {
    std::error_code ec;
    if (fs::exists(o.out, ec) && !fs::is_directory(o.out, ec)) {
      throw UsageError("--out '" + o.out + "' exists and is not a folder");
    }
    const fs::path parent = fs::absolute(fs::path(o.out), ec).parent_path();
    if (!fs::is_directory(o.out, ec) && !fs::is_directory(parent, ec)) {
      throw UsageError("--out '" + o.out + "': folder '" + parent.string() + "' does not exist");
    }
    if (::access(fs::is_directory(o.out, ec) ? o.out.c_str() : parent.c_str(), W_OK | X_OK) != 0) {
      throw UsageError("--out '" + o.out + "' is not writable");
    }
  }
  if (!o.no_plot) {
    struct stat st {};
    if (::stat(o.python.c_str(), &st) != 0) throw UsageError("python '" + o.python + "' not found (or give --no-plot)");
    if (::stat(o.script.c_str(), &st) != 0) throw UsageError("plot script '" + o.script + "' not found");
  }

  // ---- the run
  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec) throw std::runtime_error("cannot create '" + o.out + "': " + ec.message());
#ifdef _OPENMP
  // fork() children inherit no OpenMP thread pool only if this process never starts one
  // (reference/child_process.h): the whole profile runs on one thread, as Siconos does.
  omp_set_num_threads(1);
#endif
  std::vector<std::string> names;
  for (const auto& s : solvers) names.push_back(s.name);
  ProfileRunOptions run;
  run.limits.cpu_seconds = o.timeout_s;
  run.limits.wall_seconds = 2.0 * o.timeout_s + 1.0;
  run.limits.memory_bytes = static_cast<std::size_t>(o.memory_mb * 1024.0 * 1024.0);
  run.min_seconds = o.min_time_s;
  ChildLimits read_limits = run.limits;
  read_limits.cpu_seconds = 60.0;
  read_limits.wall_seconds = 121.0;

  std::vector<ProblemEntry> problems;
  std::set<std::string> used_names;
  const std::string json_path = o.out + "/profile.json";
  for (std::size_t f = 0; f < files.size(); ++f) {
    ProblemEntry e;
    e.path = files[f];
    e.name = fs::path(files[f]).filename().string();
    if (!used_names.insert(e.name).second) e.name = files[f];
    ProblemFile pf = read_problem_file(files[f], read_limits);
    e.format = to_string(pf.format);
    e.title = pf.title;
    e.status = pf.status;
    if (!pf.ok) {
      e.skipped = true;
      e.reason = pf.detail;
      std::cerr << "fclib-profile: skipped " << files[f] << ": " << pf.status
                << (pf.detail.empty() ? "" : " (" + pf.detail + ")") << "\n";
      problems.push_back(e);
      continue;
    }
    e.contacts = pf.problem.contacts;
    std::ostringstream line;
    line << "[" << f + 1 << "/" << files.size() << "] " << e.name << " (" << e.contacts << " contacts):";
    e.results.assign(solvers.size(), std::vector<ProfileRecord>(tols.size()));
    for (std::size_t s = 0; s < solvers.size(); ++s) {
      int solved = 0;
      for (std::size_t k = 0; k < tols.size(); ++k) {
        e.results[s][k] = run_profile_solve(pf.problem, solvers[s], tols[k], run);
        solved += e.results[s][k].solved() ? 1 : 0;
      }
      line << " " << solvers[s].name << " " << solved << "/" << tols.size();
    }
    std::cout << line.str() << std::endl;
    problems.push_back(std::move(e));
    write_or_throw(json_path, build_json(o, tols, names, problems, false).dump(1) + "\n");
  }
  write_or_throw(o.out + "/profile.md", build_markdown(o, tols, names, problems));
  write_or_throw(json_path, build_json(o, tols, names, problems, true).dump(1) + "\n");
  std::cout << "wrote " << json_path << " and " << o.out << "/profile.md" << std::endl;
  if (o.no_plot) return kExitOk;
  const std::string cmd = "'" + o.python + "' '" + o.script + "' '" + json_path + "' '" + o.out + "'";
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    std::cerr << "crushbench fclib-profile: error: the plot failed (" << cmd << " exit " << rc << ")\n";
    return kExitFailure;
  }
  return kExitOk;
}

const bool registered = register_command(
    {"fclib-profile",
     "performance profile (Dolan-More) of our friction solvers and Siconos NSGS, NSN_AC, PROX over FCLIB/Siconos "
     "problem folders",
     [](CLI::App& sub) {
       auto o = std::make_shared<ProfileOptions>();
       sub.add_option("inputs", o->inputs, "folders (their .hdf5, .h5, .dat files) or problem files");
       sub.add_option("--out", o->out, "output folder (profile.json, profile.md, profile_<tol>.png)");
       sub.add_option("--tolerances", o->tolerances, "comma-separated tolerances on fc3d_error")->capture_default_str();
       sub.add_option("--timeout-s", o->timeout_s, "CPU-time limit per solve (wall limit 2 S + 1)")
           ->capture_default_str();
       sub.add_option("--memory-mb", o->memory_mb, "address-space limit per solve, MB")->capture_default_str();
       sub.add_option("--methods", o->methods,
                      "comma-separated solvers (default all: crush_<method> for every method, siconos_nsgs, "
                      "siconos_nsn_ac, siconos_prox)")
           ->delimiter(',');
       sub.add_option("--max-iter", o->max_iterations, "iteration cap of every solver")->capture_default_str();
       sub.add_option("--min-time-s", o->min_time_s, "repeat a solve until this much time in total (median reported)")
           ->capture_default_str();
       sub.add_flag("--no-plot", o->no_plot, "write JSON and MD only (no PNG)");
       return [o]() -> int { return run_fclib_profile(*o); };
     }});

}  // namespace
}  // namespace crush::app
