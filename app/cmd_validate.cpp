// crushbench validate --tier smoke|ci|nightly|full --out DIR: runs the validation cases' realisations, compares
// their statistics with the published numbers (data/published/iliev2019.toml) and writes DIR/report.json,
// DIR/report.md and the PNG figures (drawn by scripts/plot_report.py from DIR/figures.json). Exits 1 when
// a statistic fails, 0 when all pass, 2 on bad input.
//
// The realisations of every selected case run as one list through the ensemble runner
// (app/io/ensemble_runner.h): serially in a plain run, spread over the ranks under
// `mpirun -n P crushbench validate ...`, where only rank 0 evaluates, plots and writes (the other ranks
// write nothing and exit 0). Records merged from other ranks are bit-identical to serial ones, so the
// report's numbers do not depend on P (wall times aside).
//
// Every finished realisation is kept in DIR/records/realisation_<i>.json (written atomically by the rank
// that ran it, with its scene and the executable's fingerprint), so a stopped nightly or full run keeps
// what it had; `--resume` reads back those of the same scene and executable and runs only the rest.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <unistd.h>
#include <algorithm>
#include <iterator>
#include <system_error>

#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "app/command.h"
#include "app/io/atomic_file.h"
#include "app/io/ensemble_runner.h"
#include "app/io/reduction_summary.h"
#include "app/io/scene_file.h"
#include "app/io/record_json.h"
#include "app/validate_run.h"
#include "validation/cases/case.h"

namespace {

void write_or_throw(const std::string& path, const std::string& data) {
  const crush::io::IoStatus st = crush::io::write_file_atomic(path, data);
  if (st != crush::io::IoStatus::kOk) throw std::runtime_error("cannot write " + path + ": " + crush::io::to_string(st));
}

namespace fs = std::filesystem;
using nlohmann::json;
using namespace crush;
using namespace crush::validation;

using crush::app::ValidateOptions;
using crush::app::ValidateRun;

void flatten(const toml::table& t, const std::string& prefix, Published& out) {
  for (const auto& [k, v] : t) {
    const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const auto* sub = v.as_table()) flatten(*sub, key, out);
    else if (auto d = v.value<double>()) out[key] = *d;
  }
}

json statistic_json(const Statistic& s) {
  auto num = [](double x) { return std::isfinite(x) ? json(x) : json(nullptr); };
  auto edge = [](double x) { return std::isnan(x) ? json(nullptr) : (std::isinf(x) ? json(x > 0 ? "inf" : "-inf") : json(x)); };
  return {{"statistic", s.statistic},
          {"figure", s.figure},
          {"measured", num(s.measured)},
          {"published", num(s.published)},
          {"tolerance", num(s.tolerance)},
          {"tolerance_reason", s.tolerance_reason},
          {"band", {edge(s.band_lo), edge(s.band_hi)}},
          {"band_open", {s.band_lo_open, s.band_hi_open}},
          {"ci95", {num(s.ci95_lo), num(s.ci95_hi)}},
          {"outcome", to_string(s.outcome)},
          {"reason", s.reason},
          {"realisations", s.realisations},
          {"realisations_needed", s.realisations_needed},
          {"pass", s.pass},
          {"note", s.note}};
}

// data/published/tolerances.toml: per tier, per statistic, {tolerance = x, reason = "..."}. A statistic with a
// tolerance here is judged against published -+ tolerance (its band reset); one with only a reason keeps its
// case's band (one-sided bands of sign tests, thresholds) and carries the reason.
struct ToleranceEntry {
  double tolerance = std::nan("");
  std::string reason;
};
std::map<std::string, ToleranceEntry> read_tolerances(const std::string& path, const std::string& tier) {
  std::map<std::string, ToleranceEntry> out;
  const toml::table t = toml::parse_file(path);
  const toml::table* tt = t[tier].as_table();
  // The smoke tier has no table of its own: it is judged against the ci tier's bands (its intervals, from
  // fewer realisations, are wider, so most of its statistics come out inconclusive).
  const bool smoke_on_ci = !tt && tier == "smoke";
  if (smoke_on_ci) tt = t["ci"].as_table();
  if (!tt) throw std::runtime_error("no [" + tier + "] table");
  for (const auto& [k, v] : *tt) {
    const toml::table* e = v.as_table();
    if (!e) throw std::runtime_error(std::string(k.str()) + ": expected a table {tolerance, reason}");
    ToleranceEntry te;
    if (auto d = (*e)["tolerance"].value<double>()) te.tolerance = *d;
    if (auto r = (*e)["reason"].value<std::string>()) te.reason = *r;
    if (te.reason.empty()) throw std::runtime_error(std::string(k.str()) + ": a tolerance needs its reason");
    if (smoke_on_ci) te.reason = "smoke tier, judged on the ci tier's band: " + te.reason;
    out[std::string(k.str())] = te;
  }
  return out;
}

// Every setting of `run` that differs from `paper` (the same case's first realisation built from the full
// tier's scene, i.e. Table I and the text), with the factor for numbers. Seeds and names are not settings.
void flatten_json(const json& j, const std::string& prefix, std::map<std::string, json>& out) {
  if (j.is_object()) {
    for (const auto& [k, v] : j.items()) flatten_json(v, prefix.empty() ? k : prefix + "." + k, out);
  } else {
    out[prefix] = j;
  }
}
json scene_differences(const Scene& run, const Scene& paper) {
  std::map<std::string, json> a, b;
  flatten_json(io::scene_to_json(run), "", a);
  flatten_json(io::scene_to_json(paper), "", b);
  json out = json::array();
  for (const auto& [k, v] : a) {
    if (k == "seed" || k == "name") continue;
    const auto it = b.find(k);
    const json pv = it == b.end() ? json(nullptr) : it->second;
    if (v == pv) continue;
    json d = {{"key", k}, {"value", v}, {"paper", pv}};
    if (v.is_number() && pv.is_number() && pv.get<double>() != 0.0) d["factor"] = v.get<double>() / pv.get<double>();
    out.push_back(d);
  }
  // The stop load as a plate stress (what a narrower cylinder keeps or not).
  const auto stress = [](const Scene& s) {
    return s.stop.force_N > 0.0 && s.container.cylinder_radius_m > 0.0
               ? s.stop.force_N / (M_PI * s.container.cylinder_radius_m * s.container.cylinder_radius_m)
               : std::nan("");
  };
  const double sr = stress(run), sp = stress(paper);
  if (std::isfinite(sr) && std::isfinite(sp) && sr != sp)
    out.push_back({{"key", "stop load as plate stress (Pa, derived)"}, {"value", sr}, {"paper", sp}, {"factor", sr / sp}});
  return out;
}

// The file of base scene `name` for `tier`: <name>.toml (full), <name>_nightly.toml where it exists (nightly),
// <name>_ci.toml otherwise.
std::string tier_scene_file(const std::string& data_dir, const std::string& name, Tier tier) {
  const std::string base = data_dir + "/scenes/" + name;
  if (tier == Tier::kFull) return base + ".toml";
  if (tier == Tier::kSmoke && fs::exists(base + "_smoke.toml")) return base + "_smoke.toml";
  if (tier == Tier::kNightly && fs::exists(base + "_nightly.toml")) return base + "_nightly.toml";
  return base + "_ci.toml";
}

// --set SCENE:key=value (and the --set-single / --set-bed shorthands) sorted by scene: one list per scene
// the selected cases run, in command-line order within each. A scene no selected case runs, or a --set
// without SCENE:, is a usage error naming it.
std::map<std::string, std::vector<std::string>> scene_overrides(const ValidateOptions& o,
                                                                const std::vector<std::string>& names) {
  std::map<std::string, std::vector<std::string>> out;
  for (const std::string& n : names) out[n];
  std::string known;
  for (const std::string& n : names) known += (known.empty() ? "" : ", ") + n;
  const auto add = [&](const std::string& scene, const std::string& assignment, const std::string& flag) {
    const auto it = out.find(scene);
    if (it == out.end())
      throw app::UsageError(flag + ": scene '" + scene + "' is not run by the selected cases (scenes: " + known + ")");
    it->second.push_back(assignment);
  };
  for (const std::string& s : o.set) {
    const auto colon = s.find(':'), eq = s.find('=');
    if (colon == std::string::npos || colon == 0 || (eq != std::string::npos && eq < colon))
      throw app::UsageError("--set '" + s + "': expected SCENE:key=value (scenes: " + known + ")");
    add(s.substr(0, colon), s.substr(colon + 1), "--set '" + s + "'");
  }
  for (const std::string& s : o.set_single) add("single_grain", s, "--set-single '" + s + "'");
  for (const std::string& s : o.set_bed) add("packed_bed", s, "--set-bed '" + s + "'");
  return out;
}

int run_validate(const ValidateOptions& o, ValidateRun* keep) {
  Tier tier;
  if (!parse_tier(o.tier, tier)) throw app::UsageError("--tier '" + o.tier + "': must be smoke, ci, nightly or full");
  if (o.out.empty()) throw app::UsageError("--out DIR is required");
  const std::string pub_path = o.data_dir + "/published/iliev2019.toml";
  Published published;
  try {
    flatten(toml::parse_file(pub_path), "", published);
  } catch (const std::exception& e) {
    throw app::UsageError("published values '" + pub_path + "': " + e.what());
  }
  const std::string tol_path = o.data_dir + "/published/tolerances.toml";
  std::map<std::string, ToleranceEntry> tolerances;
  try {
    tolerances = read_tolerances(tol_path, o.tier);
  } catch (const std::exception& e) {
    throw app::UsageError("tolerances '" + tol_path + "': " + e.what());
  }
  // The selected cases and the base scenes they name, each read from its tier's file (tier_scene_file: the
  // paper's for full; the reduced *_ci.toml, or a *_nightly.toml where one exists, each listing what it
  // changes) with its --set NAME:key=value overrides.
  std::vector<std::unique_ptr<ValidationCase>> cases;
  std::vector<std::string> scene_names, every_scene;  // of the selected cases; of all cases
  const auto add_names = [](std::vector<std::string>& to, const ValidationCase& c) {
    for (const std::string& n : c.scenes())
      if (std::find(to.begin(), to.end(), n) == to.end()) to.push_back(n);
  };
  // Every --case names a case (a misspelt one would otherwise select nothing and pass with no cases).
  {
    std::vector<std::string> valid;
    for (const auto& c : make_cases()) valid.push_back(c->name());
    for (const std::string& n : o.only)
      if (std::find(valid.begin(), valid.end(), n) == valid.end()) {
        std::string list;
        for (const std::string& v : valid) list += (list.empty() ? "" : ", ") + v;
        throw app::UsageError("--case '" + n + "': no such case (cases: " + list + ")");
      }
  }
  for (auto& c : make_cases()) {
    add_names(every_scene, *c);
    if (!o.only.empty() && std::find(o.only.begin(), o.only.end(), c->name()) == o.only.end()) continue;
    add_names(scene_names, *c);
    cases.push_back(std::move(c));
  }
  const std::map<std::string, std::vector<std::string>> overrides = scene_overrides(o, scene_names);
  // The report lists the overrides of every base scene a case names (empty for those not run), so that its
  // form does not depend on --case.
  std::map<std::string, std::vector<std::string>> reported;
  for (const std::string& n : every_scene) reported[n] = overrides.count(n) ? overrides.at(n) : std::vector<std::string>{};
  TierScenes scenes, paper_scenes;  // the tier's, and the full tier's (Table I and the text) for the report
  try {
    for (const std::string& n : scene_names) {
      scenes[n] = io::resolve_scene(tier_scene_file(o.data_dir, n, tier), overrides.at(n), nullptr);
      paper_scenes[n] = io::resolve_scene(tier_scene_file(o.data_dir, n, Tier::kFull), {}, nullptr);
    }
  } catch (const std::exception& e) {
    throw app::UsageError(e.what());
  }
  // The kept reduction sweeps are read (and checked) before anything runs, so a broken file costs no
  // simulation time.
  // A --reductions folder given on the command line must exist (the default may be absent: no section).
  if (o.reductions_given) {
    std::error_code ec;
    if (!fs::is_directory(o.reductions, ec))
      throw app::UsageError("--reductions '" + o.reductions + "': no such folder");
  }
  try {
    (void)io::reduction_section(o.reductions, "");
  } catch (const std::exception& e) {
    throw app::UsageError(std::string("--reductions: ") + e.what());
  }
  // Only rank 0 touches DIR; every rank learns whether it could, so all stop together.
  std::optional<io::MpiSession> own_session;
  if (!o.session) own_session.emplace();
  io::MpiSession& mpi = o.session ? *o.session : *own_session;
  std::error_code dir_error;
  // DIR/records keeps every finished realisation (a stopped run keeps them; --resume reads them back).
  if (mpi.is_root()) fs::create_directories(o.out + "/records", dir_error);
  if (!mpi.all_ok(!dir_error)) {
    mpi.finalize();
    if (mpi.is_root()) throw app::UsageError("--out '" + o.out + "': cannot create: " + dir_error.message());
    return app::kExitUsage;
  }

  const auto t0 = std::chrono::steady_clock::now();
  // Every selected case's realisations in one list (case order, then each case's order), so that the
  // ranks share the whole tier and none idles at the end of a small case.
  std::vector<const ValidationCase*> selected;
  std::vector<std::size_t> first;  // index of each selected case's first realisation in `todo`
  std::vector<Scene> todo;
  for (const auto& c : cases) {
    selected.push_back(c.get());
    first.push_back(todo.size());
    for (Scene& s : c->realisations(tier, scenes)) todo.push_back(std::move(s));
  }
  first.push_back(todo.size());

  const bool show = mpi.is_root() && isatty(2);
  io::EnsembleOptions eo;
  eo.on_done = [&](std::size_t index, std::size_t done, std::size_t total) {
    if (!show) return;
    const std::size_t k = static_cast<std::size_t>(std::upper_bound(first.begin(), first.end(), index) - first.begin()) - 1;
    std::cerr << "\rvalidate " << selected[k]->name() << ": " << index - first[k] + 1 << "/" << first[k + 1] - first[k]
              << " realisations";
    if (mpi.size() > 1) std::cerr << " (rank 0 of " << mpi.size() << ": " << done << "/" << total << ")";
    if (index + 1 == first[k + 1] || done == total) std::cerr << "\n";
    std::cerr << std::flush;
  };
  eo.record_dir = o.out + "/records";
  eo.resume = o.resume;
  std::size_t resumed = 0;
  eo.on_resumed = [&](std::size_t) { ++resumed; };
  std::vector<RunRecord> all_records;
  std::string why;
  io::EnsembleStatus st = io::EnsembleStatus::kOk;
  if (!o.records_from.empty()) {
    // Re-judge kept records (DIR/records of an earlier run) without running: each must have been made from
    // the same scene (the executable may differ: the simulation is unchanged by a change of statistics).
    for (std::size_t i = 0; i < todo.size(); ++i) {
      const std::string path = o.records_from + "/realisation_" + std::to_string(i) + ".json";
      std::ifstream f(path);
      std::stringstream text;
      text << f.rdbuf();
      const json j = json::parse(text.str(), nullptr, false);
      RunRecord r;
      std::string bad;
      if (!f || !j.is_object() || !j.contains("scene") || !j.contains("record"))
        throw app::UsageError("--records-from: " + path + ": missing or not a kept record");
      if (j["scene"] != io::scene_to_toml(todo[i]))
        throw app::UsageError("--records-from: " + path + ": made from another scene");
      json rec = j["record"];
      // Records kept before the solve counters were added lack them; they enter no statistic, only the
      // report's solve summary, so they read as 0 there.
      for (const char* key : {"unconverged_steps", "capped_steps", "stalled_steps", "failed_steps", "mean_newton_iterations", "max_residual"})
        if (rec.is_object() && !rec.contains(key)) rec[key] = 0;
      if (io::record_from_json(rec, r, bad) != io::RecordJsonStatus::kOk)
        throw app::UsageError("--records-from: " + path + ": " + bad);
      all_records.push_back(std::move(r));
    }
  } else {
    st = io::run_ensemble(mpi, todo, eo, all_records, why);
  }
  if (o.resume)
    std::cerr << "validate: read back " << resumed << " of "
              << io::owned_realisations(todo.size(), mpi.rank(), mpi.size()).size() << " realisations from " << eo.record_dir
              << (mpi.size() > 1 ? " (rank " + std::to_string(mpi.rank()) + ")" : std::string()) << "\n";
  if (st != io::EnsembleStatus::kOk) mpi.abort_job(std::string(io::to_string(st)) + ": " + why);
  const int ranks = mpi.size();
  mpi.finalize();
  if (!mpi.is_root()) return app::kExitOk;
  std::vector<RunRecord> all_records_copy;
  if (keep) all_records_copy = all_records;

  json report;
  report["tier"] = o.tier;
  report["version"] = CRUSHBENCH_VERSION;
  report["overrides"] = reported;
  report["cases"] = json::object();
  if (ranks > 1) report["mpi_ranks"] = ranks;
  json figures = json::array();
  json runs = json::object();
  bool all_pass = true;
  std::vector<Statistic> table;
  std::vector<std::string> not_run;  // selected cases with no realisation at this tier (the bed at smoke)
  for (std::size_t k = 0; k < selected.size(); ++k) {
    const ValidationCase* c = selected[k];
    if (first[k] == first[k + 1]) {
      not_run.push_back(c->name());
      continue;
    }
    const std::vector<RunRecord> records(std::make_move_iterator(all_records.begin() + static_cast<std::ptrdiff_t>(first[k])),
                                         std::make_move_iterator(all_records.begin() + static_cast<std::ptrdiff_t>(first[k + 1])));
    CaseResult res = c->evaluate(tier, records, published);
    // The quasi-static check of the cases that load a bed or a grain through its whole crushing.
    if (c->name() == "packed_bed" || c->name() == "single_grain") {
      res.statistics.push_back(quasi_static_statistic(c->name(), records, scenes.at(c->name()), c->name() == "single_grain"));
    }
    // Tolerances with their reasons from data/published/tolerances.toml; every statistic judged again.
    for (Statistic& s : res.statistics) {
      if (s.realisations == 0) s.realisations = res.realisations - res.failed_realisations;
      const auto it = tolerances.find(s.name);
      bool reset = false;
      if (it != tolerances.end()) {
        s.tolerance_reason = it->second.reason;
        if (std::isfinite(it->second.tolerance)) {
          s.tolerance = it->second.tolerance;
          reset = true;
        }
      } else {
        s.tolerance_reason = "not in tolerances.toml: the case's own (see the note)";
      }
      judge(s, reset);
    }
    // Why realisations failed (a limit such as time.max_time, a non-finite state, a build error).
    json failures = json::object();
    for (const RunRecord& r : records) {
      const std::string f = realisation_failure(r);
      if (!f.empty()) failures[f] = failures.value(f, 0) + 1;
    }
    // The scenes against the paper's: this case's first realisation against the same case built from the
    // full tier's scenes.
    json differences = json::array();
    if (first[k] < first[k + 1]) {
      const std::vector<Scene> paper = c->realisations(Tier::kFull, paper_scenes);
      if (!paper.empty()) differences = scene_differences(todo[first[k]], paper.front());
    }
    // How converged the contact solve was over the case's steps (the statistics above rest on it).
    std::int64_t steps = 0, unconverged = 0, capped = 0, stalled = 0, failed = 0;
    double sweeps = 0.0, newton = 0.0, max_residual = 0.0;
    for (const RunRecord& r : records) {
      steps += r.steps;
      unconverged += r.unconverged_steps;
      capped += r.capped_steps;
      stalled += r.stalled_steps;
      failed += r.failed_steps;
      sweeps += r.mean_gs_iterations * static_cast<double>(r.steps);
      newton += r.mean_newton_iterations * static_cast<double>(r.steps);
      max_residual = std::max(max_residual, r.max_residual);
    }
    const double per_step = 1.0 / static_cast<double>(std::max<std::int64_t>(1, steps));
    runs[c->name()] = {{"realisations", res.realisations},
                       {"failed_realisations", res.failed_realisations},
                       {"failure_reasons", failures},
                       {"scene_differences", differences},
                       {"wall_time_s", res.wall_time_s},
                       {"solve", {{"steps", steps},
                                  {"unconverged_steps", unconverged},
                                  {"capped_steps", capped},
                                  {"stalled_steps", stalled},
                                  {"failed_steps", failed},
                                  {"mean_gs_iterations", sweeps * per_step},
                                  {"mean_newton_iterations", newton * per_step},
                                  {"max_residual", max_residual}}}};
    for (const Statistic& s : res.statistics) {
      report["cases"][s.name] = statistic_json(s);
      if (s.outcome != Outcome::kObservation) all_pass = all_pass && s.pass;
      table.push_back(s);
    }
    for (const FigureData& f : res.figures) {
      json jf = {{"file", f.file}, {"title", f.title}, {"xlabel", f.xlabel}, {"ylabel", f.ylabel},
                 {"logx", f.logx}, {"logy", f.logy}, {"series", json::array()}};
      for (const FigureSeries& s : f.series)
        jf["series"].push_back({{"label", s.label}, {"x", s.x}, {"y", s.y}, {"yerr", s.yerr}, {"style", s.style}});
      figures.push_back(jf);
    }
  }
  if (scenes.count("packed_bed") && runs.contains("packed_bed")) {
    for (Statistic s : cross_case_statistics(table, published, 2.0 * scenes.at("packed_bed").grain.size_m * 100.0)) {
      s.realisations = runs["packed_bed"]["realisations"].get<int>() - runs["packed_bed"]["failed_realisations"].get<int>();
      const auto it = tolerances.find(s.name);
      if (it != tolerances.end()) {
        s.tolerance_reason = it->second.reason;
        if (std::isfinite(it->second.tolerance)) s.tolerance = it->second.tolerance;
      }
      judge(s, true);
      report["cases"][s.name] = statistic_json(s);
      all_pass = all_pass && s.pass;
      table.push_back(s);
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  report["runs"] = runs;
  report["not_run"] = not_run;
  report["wall_time_s"] = wall;
  report["pass"] = all_pass;

  write_or_throw(o.out + "/figures.json", figures.dump(1));
  // Figures: the plotting script reads figures.json (Debian's python3-matplotlib).
  std::vector<std::string> pngs;
  if (!o.no_plots) {
    const std::string cmd = o.python + " " + o.data_dir + "/../scripts/plot_report.py " + o.out + "/figures.json " + o.out;
    if (std::system(cmd.c_str()) != 0) report["plot_error"] = "plot_report.py failed: " + cmd;
    for (const auto& f : figures) pngs.push_back(f["file"].get<std::string>());
  }

  std::ostringstream md;
  md << "# crushbench validation report (tier " << o.tier << ")\n\n";
  md << "Published values: Iliev, Wittel & Herrmann, Phys. Rev. E 99, 012904 (2019), from "
     << "`data/published/iliev2019.toml`. Measured values come from the simulations of this run.\n\n";
  std::map<Outcome, int> counts;
  for (const Statistic& s : table) ++counts[s.outcome];
  md << "Outcomes: " << counts[Outcome::kReproduced] << " reproduced, " << counts[Outcome::kNotReproduced]
     << " not reproduced, " << counts[Outcome::kInconclusive] << " inconclusive; " << counts[Outcome::kObservation]
     << " observations (shown, not counted). A statistic is reproduced when its value and its whole 95% interval "
        "lie in the band (published -+ tolerance, or the one-sided band stated), not reproduced when the interval "
        "lies outside it or its data are missing, inconclusive otherwise.\n\n";
  if (tier == Tier::kSmoke)
    md << "Smoke tier: a first answer in minutes (the strength scaling at 3 sizes, one single-grain crush to a few dozen "
          "fragments), judged on the ci tier's bands. Its intervals rest on few realisations (4 grains per size, "
          "one crush), so they are wide: a statistic near a band's edge comes out inconclusive, and the windows the "
          "short crush does not reach (Fig. 5's u_z up to 4 cm) are reported as missing. A first look, not a "
          "verdict on the model: run the ci tier for the answer.\n\n";
  if (!not_run.empty()) {
    md << "Not run at this tier:";
    for (const std::string& n : not_run) md << " " << n;
    md << " (no realisations; no statistics).\n\n";
  }
  md << "| case | figure | statistic | measured | 95% CI | published | band | outcome | realisations needed |\n";
  md << "| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  md << std::setprecision(4);
  for (const Statistic& s : table) {
    md << "| " << s.name << " | " << s.figure << " | " << s.statistic << " | " << s.measured << " | ";
    if (std::isnan(s.ci95_lo) && std::isnan(s.ci95_hi)) md << "-";  // no interval for this statistic
    else md << "[" << s.ci95_lo << ", " << s.ci95_hi << "]";
    md << " | ";
    if (std::isnan(s.published)) md << "-";  // no published number (a bound from the literature, e.g. quasi-static)
    else md << s.published;
    md << " | ";
    if (std::isnan(s.band_lo)) md << "-";
    else md << (s.band_lo_open ? "(" : "[") << s.band_lo << ", " << s.band_hi << (s.band_hi_open ? ")" : "]");
    md << " | " << (s.outcome == Outcome::kReproduced ? std::string("reproduced") : "**" + std::string(to_string(s.outcome)) + "**")
       << " | " << (s.outcome == Outcome::kInconclusive && s.realisations_needed > 0 ? std::to_string(s.realisations_needed) : "-")
       << " |\n";
  }
  md << "\nOutcomes, tolerances and notes:\n\n";
  for (const Statistic& s : table)
    md << "- `" << s.name << "`: **" << to_string(s.outcome) << "**: " << s.reason << ". Tolerance: " << s.tolerance_reason
       << ". " << s.note << "\n";
  md << "\nRealisations:\n\n";
  for (const auto& [name, r] : runs.items())
    md << "- " << name << ": " << r["realisations"] << " runs (" << r["failed_realisations"] << " failed), "
       << std::setprecision(3) << r["wall_time_s"].get<double>() << " s; contact solve: "
       << r["solve"]["unconverged_steps"] << " of " << r["solve"]["steps"] << " steps not converged ("
       << r["solve"]["capped_steps"] << " at the cap, " << r["solve"]["stalled_steps"] << " stalled, "
       << r["solve"]["failed_steps"] << " failed), mean " << r["solve"]["mean_gs_iterations"].get<double>()
       << " sweeps and " << r["solve"]["mean_newton_iterations"].get<double>()
       << " Newton iterations a step, largest error " << r["solve"]["max_residual"].get<double>()
       << (r["failure_reasons"].empty() ? std::string() : "; failed: " + r["failure_reasons"].dump()) << "\n";
  md << "\n## The scenes against the paper\n\nEvery setting of each case's first realisation that differs from the "
        "same case built from the full tier's scenes (data/scenes/<name>.toml: Table I and the text), generated "
        "from the scene files; factor = this run / paper.\n\n";
  for (const auto& [name, r] : runs.items()) {
    md << "- " << name << ":";
    if (r["scene_differences"].empty()) md << " none";
    for (const auto& d : r["scene_differences"]) {
      md << " `" << d["key"].get<std::string>() << "` " << d["value"].dump() << " (paper " << d["paper"].dump();
      if (d.contains("factor")) md << ", x" << d["factor"].get<double>();
      md << ");";
    }
    md << "\n";
  }
  md << "\nTotal wall time: " << wall << " s.\n\n";
  const io::ReductionSection reductions = io::reduction_section(o.reductions, o.out);
  md << reductions.markdown;
  report["reductions"] = reductions.sweeps;
  if (!pngs.empty()) md << "## Figures\n\n";
  for (const std::string& p : pngs) md << "![" << p << "](" << p << ")\n\n";
  write_or_throw(o.out + "/report.md", md.str());
  write_or_throw(o.out + "/report.json", report.dump(2));
  if (o.print_report) std::cout << md.str();
  if (keep) {
    keep->cases.clear();
    for (const ValidationCase* c : selected) keep->cases.push_back(c->name());
    keep->first = first;
    keep->todo = todo;
    keep->records = all_records_copy;
    keep->tier = tier;
    keep->published = published;
    keep->wall_s = wall;
  }
  return all_pass ? app::kExitOk : app::kExitFailure;
}

// Bad input is found before MPI starts, identically on every rank: only rank 0 reports it.
int run_validate_once(const ValidateOptions& o) {
  try {
    return run_validate(o, nullptr);
  } catch (const app::UsageError&) {
    if (io::launcher_rank() != 0) return app::kExitUsage;
    throw;
  }
}

const bool registered = crush::app::register_command(
    {"validate", "Run the validation cases of a tier and write a report against the published numbers",
     [](CLI::App& sub) {
       auto o = std::make_shared<ValidateOptions>();
       sub.add_option("--tier", o->tier, "smoke, ci, nightly or full");
       sub.add_option("--out", o->out, "output folder for report.json, report.md and figures")->required();
       sub.add_option("--data", o->data_dir, "the data/ folder (scenes, published values)");
       sub.add_option("--case", o->only, "run only these cases (repeatable)");
       sub.add_option("--set", o->set,
                      "override a key of one of the tier's scenes: SCENE:key=value (SCENE as the cases name it, e.g. "
                      "single_grain, packed_bed; value as run --set); for reduction sweeps")
           ->expected(1)
           ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
       sub.add_option("--set-single", o->set_single, "the same as --set single_grain:key=value")
           ->expected(1)
           ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
       sub.add_option("--set-bed", o->set_bed, "the same as --set packed_bed:key=value")
           ->expected(1)
           ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
       sub.add_flag("--no-plots", o->no_plots, "skip the PNG figures");
       sub.add_option("--records-from", o->records_from,
                      "judge the records kept in this folder (DIR/records of an earlier run of the same scenes, any "
                      "executable) instead of running the realisations");
       sub.add_flag("--resume", o->resume,
                    "read back the realisations kept in DIR/records by an earlier (stopped) run of the same scenes "
                    "and the same executable instead of running them again");
       CLI::Option* reductions = sub.add_option("--reductions", o->reductions,
                      "folder of kept reduction sweeps (reductions_*.json) summarised in the report; default "
                      "benchmarks/results/vm/reductions");
       return [o, reductions]() {
         o->reductions_given = reductions->count() > 0;
         return run_validate_once(*o);
       };
     }});

}  // namespace

int crush::app::run_validation(const ValidateOptions& o, ValidateRun* keep) { return run_validate(o, keep); }
