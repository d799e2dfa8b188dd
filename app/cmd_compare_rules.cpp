// crushbench compare-rules --rules paper,NAME[,...] --tier smoke|ci|nightly --out DIR (issue 15): runs the
// tier's validation realisations once per rule (breakage.rule set on every scene of the tier, all else the
// same: the same seeds, hence the same grains) through the validation runner, keeps each rule's full report
// in DIR/<rule>/, and writes DIR/comparison.json and DIR/comparison.md: every statistic per rule (value,
// interval, outcome), the paired difference of each rule against the first (validation/compare.h: a
// stratified paired bootstrap over the realisations, fixed seed) and the cost (wall time, steps, breaks,
// fragments). Serial only (one validation run after another in this process). Bad input: one line, exit 2,
// nothing written.
//
// Figures: scripts/plot_compare.py (Debian's python3-matplotlib) draws DIR/statistics.png (each statistic per
// rule with its interval, the published value and band, and the paired differences) and the paper's figures
// overlaid per rule from DIR/<rule>/figures.json; comparison.md links what it drew and states what it could
// not. --no-plots skips it; a script that fails leaves comparison.json/md complete without figures, with one
// line on stderr and "plot_error" in comparison.json (as validate's "plot_error"). --replot draws the figures
// of an existing DIR again from its comparison.json (and DIR/<rule>/ where kept) and rewrites comparison.md,
// running nothing.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include <sys/wait.h>

#include <nlohmann/json.hpp>

#include "app/command.h"
#include "app/io/atomic_file.h"
#include "app/io/ensemble_runner.h"
#include "app/io/scene_file.h"
#include "app/validate_run.h"
#include "solver/breakage/breakage_rule.h"
#include "validation/cases/case.h"
#include "validation/compare.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace crush;
using namespace crush::validation;

struct CompareOptions {
  std::vector<std::string> rules;
  std::string tier = "smoke";
  std::string out;
  std::string data_dir = CRUSHBENCH_DATA_DIR;
  std::vector<std::string> set;  // --set SCENE:key=value, passed to every rule's run
  int bootstrap = 200;
  std::uint64_t bootstrap_seed = 15;
  bool no_plots = false;
  bool replot = false;                         // draw the figures of an existing --out again, run nothing
  std::string python = CRUSHBENCH_PYTHON_EXE;  // the Python that runs scripts/plot_compare.py
};

void write_or_throw(const std::string& path, const std::string& data) {
  const io::IoStatus st = io::write_file_atomic(path, data);
  if (st != io::IoStatus::kOk) throw std::runtime_error("cannot write " + path + ": " + io::to_string(st));
}

json num(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

// Labels of the rules (keys of the report and folder names): the rule's name, "<name>_<k>" for its k-th
// repetition (paper,paper compares a rule with itself).
std::vector<std::string> rule_labels(const std::vector<std::string>& rules) {
  std::vector<std::string> out;
  std::map<std::string, int> seen;
  for (const std::string& r : rules) {
    const int k = ++seen[r];
    out.push_back(k == 1 ? r : r + "_" + std::to_string(k));
  }
  return out;
}

// The rule parameter an override "SCENE:breakage.params.NAME=value" sets ("" for any other key).
std::string rule_parameter_of(const std::string& set) {
  const std::string prefix = "breakage.params.";
  const std::size_t colon = set.find(':'), eq = set.find('=');
  if (colon == std::string::npos || eq == std::string::npos || eq < colon) return "";
  const std::string key = set.substr(colon + 1, eq - colon - 1);
  return key.compare(0, prefix.size(), prefix) == 0 ? key.substr(prefix.size()) : "";
}

bool rule_declares(const std::string& rule, const std::string& param) {
  const std::vector<RuleParameter>* ps = breakage_rule_parameters(rule);
  if (ps == nullptr) return false;
  for (const RuleParameter& p : *ps)
    if (param == p.name) return true;
  return false;
}

// A statistic's row of comparison.json from a rule's report.json entry: value, interval, outcome, and the
// published value with its band (for the figures; "inf"/"-inf" for a one-sided band's open end).
json statistic_entry(const json& c) {
  json e = {{"measured", c["measured"]}, {"ci95", c["ci95"]}, {"outcome", c["outcome"]}};
  for (const char* k : {"published", "band", "band_open"})
    if (c.contains(k)) e[k] = c[k];
  return e;
}

// Shell quoting for one argument.
std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// scripts/plot_compare.py on DIR (reading DIR/comparison.json): sets cmp["figures"] (file, title) and
// cmp["figure_notes"] from its answer, or cmp["plot_error"] and one line on stderr when it fails. Never throws
// for a failed plot: the comparison stands without its figures.
void draw_figures(const CompareOptions& o, json& cmp) {
  cmp["figures"] = json::array();
  cmp.erase("figure_notes");
  cmp.erase("plot_error");
  if (o.no_plots) return;
  const std::string cmd =
      quoted(o.python) + " " + quoted(o.data_dir + "/../scripts/plot_compare.py") + " " + quoted(o.out);
  std::string answer;
  int status = -1;
  if (FILE* p = ::popen(cmd.c_str(), "r")) {
    char buf[4096];
    std::size_t n = 0;
    while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) answer.append(buf, n);
    status = ::pclose(p);
  }
  std::string error;
  if (status != 0) {
    error = "plot_compare.py failed (" +
            (status == -1 ? std::string("could not start it")
                          : "exit status " + std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : status)) +
            "): " + cmd;
  } else {
    const json a = json::parse(answer, nullptr, /*allow_exceptions=*/false);
    if (a.is_discarded() || !a.is_object() || !a.contains("figures") || !a["figures"].is_array())
      error = "plot_compare.py gave no figure list: " + cmd;
    else {
      cmp["figures"] = a["figures"];
      cmp["figure_notes"] = a.value("notes", json::array());
    }
  }
  if (!error.empty()) {
    cmp["plot_error"] = error;
    std::cerr << "compare-rules: the figures were not drawn: " << error
              << " (comparison.json and comparison.md are written without them)\n";
  }
}

// comparison.md from comparison.json: a table per statistic, the cost, the figures.
std::string comparison_markdown(const json& cmp) {
  const std::vector<std::string> labels = cmp["rules"].get<std::vector<std::string>>();
  std::ostringstream md;
  md << std::setprecision(4);
  md << "# crushbench compare-rules (tier " << cmp["tier"].get<std::string>() << ")\n\nRules: ";
  for (std::size_t k = 0; k < labels.size(); ++k) md << (k ? ", " : "") << "`" << labels[k] << "`";
  md << " (reference: `" << labels.front() << "`). Each rule ran the same realisations; its full report is in "
     << "`<rule>/report.md`.\n\nMethod: " << cmp["method"].get<std::string>() << ".";
  if (cmp.contains("strata_of_one_realisation"))
    for (const auto& [c, n] : cmp["strata_of_one_realisation"].items())
      if (n.get<int>() > 0)
        md << " " << c << ": " << n.get<int>() << " strata of one realisation add no resampling variance, so its "
           << "intervals understate the uncertainty.";
  md << "\n\n";
  const json figures = cmp.value("figures", json::array());
  if (!figures.empty()) {
    md << "Figures (at the end):";
    for (const json& f : figures)
      md << " [" << f["file"].get<std::string>() << "](" << f["file"].get<std::string>() << ")";
    md << ".\n\n";
  } else if (cmp.contains("plot_error")) {
    md << "Figures: not drawn (" << cmp["plot_error"].get<std::string>() << ").\n\n";
  }
  const auto interval = [](const json& ci) {
    if (!ci.is_array() || ci.size() != 2 || ci[0].is_null() || ci[1].is_null()) return std::string("-");
    std::ostringstream s;
    s << std::setprecision(4) << "[" << ci[0].get<double>() << ", " << ci[1].get<double>() << "]";
    return s.str();
  };
  const auto value = [](const json& v) {
    if (!v.is_number()) return std::string("-");
    std::ostringstream s;
    s << std::setprecision(4) << v.get<double>();
    return s.str();
  };
  for (const auto& [stat, per] : cmp["statistics"].items()) {
    md << "## " << stat << "\n\n| rule | measured | 95% CI | outcome | difference vs " << labels.front()
       << " | 95% CI of the difference |\n| --- | --- | --- | --- | --- | --- |\n";
    for (const std::string& l : labels) {
      if (!per.contains(l)) continue;
      md << "| " << l << " | " << value(per[l]["measured"]) << " | " << interval(per[l]["ci95"]) << " | "
         << per[l]["outcome"].get<std::string>() << " | ";
      if (l == labels.front()) md << "- | - |\n";
      else {
        const json& d = cmp["differences"][stat][l];
        md << value(d["value"]) << " | " << interval(d["ci95"]) << " |\n";
      }
    }
    md << "\n";
  }
  md << "## Cost\n\n| rule | wall time (s) | realisations (failed) | steps | breaks | fragments at the end |\n"
     << "| --- | --- | --- | --- | --- | --- |\n";
  for (const std::string& l : labels) {
    const json& c = cmp["cost"][l];
    md << "| " << l << " | " << c["wall_s"].get<double>() << " | " << c["realisations"] << " ("
       << c["failed_realisations"] << ") | " << c["steps"] << " | " << c["breaks"] << " | " << c["fragments"] << " |\n";
  }
  if (!figures.empty() || !cmp.value("figure_notes", json::array()).empty()) {
    md << "\n## Figures\n\n";
    for (const json& n : cmp.value("figure_notes", json::array())) md << "- " << n.get<std::string>() << "\n";
    if (cmp.contains("figure_notes") && !cmp["figure_notes"].empty()) md << "\n";
    for (const json& f : figures)
      md << "![" << f["title"].get<std::string>() << "](" << f["file"].get<std::string>() << ")\n\n";
  }
  return md.str();
}

// The figures, then comparison.json (with their list) and comparison.md; the report on stdout.
void finish(const CompareOptions& o, json& cmp) {
  draw_figures(o, cmp);
  const std::string md = comparison_markdown(cmp);
  write_or_throw(o.out + "/comparison.json", cmp.dump(2));
  write_or_throw(o.out + "/comparison.md", md);
  std::cout << md;
}

// --replot: the figures and comparison.md of an existing comparison again, from DIR/comparison.json (a
// published value or band it lacks, from an older compare-rules, is taken from DIR/<rule>/report.json
// where that is kept). Runs no realisation.
int replot(const CompareOptions& o) {
  if (!o.rules.empty()) throw app::UsageError("--replot redraws an existing --out folder: no --rules");
  if (o.out.empty()) throw app::UsageError("--out DIR is required");
  const std::string path = o.out + "/comparison.json";
  std::ifstream f(path);
  if (!f) throw app::UsageError("--replot: cannot read " + path);
  std::stringstream text;
  text << f.rdbuf();
  json cmp = json::parse(text.str(), nullptr, /*allow_exceptions=*/false);
  if (cmp.is_discarded() || !cmp.is_object() || !cmp.contains("rules") || !cmp["rules"].is_array() ||
      cmp["rules"].empty() || !cmp.contains("statistics") || !cmp.contains("method") || !cmp.contains("tier"))
    throw app::UsageError("--replot: " + path + " is not a compare-rules comparison.json");
  for (const json& l : cmp["rules"]) {
    std::ifstream rf(o.out + "/" + l.get<std::string>() + "/report.json");
    if (!rf) continue;
    std::stringstream rt;
    rt << rf.rdbuf();
    const json rep = json::parse(rt.str(), nullptr, false);
    if (rep.is_discarded() || !rep.contains("cases")) continue;
    for (auto& [stat, per] : cmp["statistics"].items())
      if (per.contains(l.get<std::string>()) && rep["cases"].contains(stat) &&
          !per[l.get<std::string>()].contains("band"))
        per[l.get<std::string>()] = statistic_entry(rep["cases"][stat]);
  }
  finish(o, cmp);
  return app::kExitOk;
}

int run_compare(const CompareOptions& o) {
  if (o.replot) return replot(o);
  // All input checked before anything runs or is written.
  const std::vector<std::string> known = breakage_rule_names();
  std::string known_list;
  for (const std::string& n : known) known_list += (known_list.empty() ? "" : ", ") + n;
  if (o.rules.empty())
    throw app::UsageError("--rules is required (e.g. paper,stress_plane), or --replot to redraw --out");
  if (o.rules.size() < 2)
    throw app::UsageError("--rules '" + (o.rules.empty() ? std::string() : o.rules.front()) +
                          "': at least two rules, the first the reference (e.g. paper,stress_plane)");
  for (const std::string& r : o.rules)
    if (std::find(known.begin(), known.end(), r) == known.end())
      throw app::UsageError("--rules: unknown rule '" + r + "' (rules: " + known_list + ")");
  Tier tier;
  if (!parse_tier(o.tier, tier) || tier == Tier::kFull)
    throw app::UsageError("--tier '" + o.tier + "': must be smoke, ci or nightly");
  if (o.out.empty()) throw app::UsageError("--out DIR is required");
  if (o.bootstrap < 10) throw app::UsageError("--bootstrap " + std::to_string(o.bootstrap) + ": at least 10 replicates");
  if (io::launched_by_mpi()) throw app::UsageError("compare-rules runs serially: start it without an MPI launcher");
  // A rule's own parameter (--set SCENE:breakage.params.NAME=...) goes to the runs of the rules that declare
  // it, not to the others (the reader refuses an undeclared one); one that no rule declares is refused.
  for (const std::string& s : o.set) {
    const std::string param = rule_parameter_of(s);
    if (param.empty()) continue;
    bool declared = false;
    for (const std::string& r : o.rules) declared = declared || rule_declares(r, param);
    if (!declared)
      throw app::UsageError("--set '" + s + "': no rule of --rules declares the parameter '" + param + "'");
  }
  const std::vector<std::string> labels = rule_labels(o.rules);

  // The scenes of every case, each given the rule.
  std::vector<std::string> scene_names;
  for (const auto& c : make_cases())
    for (const std::string& n : c->scenes())
      if (std::find(scene_names.begin(), scene_names.end(), n) == scene_names.end()) scene_names.push_back(n);

  io::MpiSession session;  // serial (checked above): no MPI call; shared by the runs (one per process)
  std::vector<app::ValidateRun> runs(o.rules.size());
  std::vector<json> reports(o.rules.size());
  for (std::size_t k = 0; k < o.rules.size(); ++k) {
    app::ValidateOptions vo;
    vo.tier = o.tier;
    vo.out = o.out + "/" + labels[k];
    vo.data_dir = o.data_dir;
    vo.no_plots = true;
    vo.print_report = false;
    vo.session = &session;
    for (const std::string& s : o.set)
      if (rule_parameter_of(s).empty() || rule_declares(o.rules[k], rule_parameter_of(s))) vo.set.push_back(s);
    for (const std::string& n : scene_names) vo.set.push_back(n + ":breakage.rule=\"" + o.rules[k] + "\"");
    std::cerr << "compare-rules: " << labels[k] << " (" << k + 1 << "/" << o.rules.size() << ")\n";
    (void)app::run_validation(vo, &runs[k]);  // its exit code says whether every statistic passed
    std::ifstream f(vo.out + "/report.json");
    std::stringstream text;
    text << f.rdbuf();
    reports[k] = json::parse(text.str());
  }

  // Strata: realisations whose scenes differ only by seed (and name), from the first rule's scenes.
  const app::ValidateRun& ref = runs.front();
  std::vector<int> strata(ref.todo.size());
  {
    std::map<std::string, int> ids;
    for (std::size_t i = 0; i < ref.todo.size(); ++i) {
      Scene s = ref.todo[i];
      s.seed = 0;
      s.name.clear();
      const std::string key = io::scene_to_toml(s);
      const auto it = ids.emplace(key, static_cast<int>(ids.size())).first;
      strata[i] = it->second;
    }
  }
  const auto cases = make_cases();
  std::map<std::string, std::map<std::string, PairedDifference>> diffs;  // stat -> label -> difference
  std::map<std::string, int> stratum_singletons;                          // case -> strata of one realisation
  for (std::size_t c = 0; c + 1 < ref.first.size(); ++c) {
    const std::size_t b = ref.first[c], e = ref.first[c + 1];
    if (b == e) continue;
    const ValidationCase* vc = nullptr;
    for (const auto& x : cases)
      if (x->name() == ref.cases[c]) vc = x.get();
    const std::vector<int> st(strata.begin() + static_cast<std::ptrdiff_t>(b), strata.begin() + static_cast<std::ptrdiff_t>(e));
    std::map<int, int> size;
    for (int s : st) ++size[s];
    for (const auto& [id, n] : size) stratum_singletons[ref.cases[c]] += n == 1;
    const std::vector<RunRecord> a(ref.records.begin() + static_cast<std::ptrdiff_t>(b), ref.records.begin() + static_cast<std::ptrdiff_t>(e));
    for (std::size_t k = 1; k < runs.size(); ++k) {
      const std::vector<RunRecord> r(runs[k].records.begin() + static_cast<std::ptrdiff_t>(b),
                                     runs[k].records.begin() + static_cast<std::ptrdiff_t>(e));
      for (const auto& [name, d] : paired_differences(*vc, tier, st, a, r, ref.published, o.bootstrap, o.bootstrap_seed))
        diffs[name][labels[k]] = d;
    }
  }

  json cmp;
  cmp["rules"] = labels;
  cmp["rule_names"] = o.rules;
  cmp["tier"] = o.tier;
  cmp["version"] = CRUSHBENCH_VERSION;
  cmp["overrides"] = o.set;
  cmp["method"] = "difference = rule - " + labels.front() + " on the same realisations (same seeds, same grains); 95% "
                  "interval: stratified paired percentile bootstrap over the realisations (strata: scenes differing only "
                  "by seed), " + std::to_string(o.bootstrap) + " replicates, generator seed " +
                  std::to_string(o.bootstrap_seed) + "; statistics not computed by a case's evaluate (the quasi-static "
                  "check, cross-case ratios) get the difference of the values without an interval";
  cmp["statistics"] = json::object();
  cmp["differences"] = json::object();
  cmp["cost"] = json::object();
  cmp["strata_of_one_realisation"] = stratum_singletons;
  const json& ref_cases = reports.front()["cases"];
  for (const auto& [stat, row] : ref_cases.items()) {
    for (std::size_t k = 0; k < labels.size(); ++k) {
      const json& cs = reports[k]["cases"];
      if (!cs.contains(stat)) continue;
      cmp["statistics"][stat][labels[k]] = statistic_entry(cs[stat]);
      if (k == 0) continue;
      json d = {{"value", nullptr}, {"ci95", {nullptr, nullptr}}};
      const auto it = diffs.find(stat);
      if (it != diffs.end() && it->second.count(labels[k])) {
        const PairedDifference& pd = it->second.at(labels[k]);
        d = {{"value", num(pd.value)}, {"ci95", {num(pd.ci95_lo), num(pd.ci95_hi)}}, {"replicates", pd.replicates}};
      } else if (cs[stat]["measured"].is_number() && row["measured"].is_number()) {
        d["value"] = cs[stat]["measured"].get<double>() - row["measured"].get<double>();
      }
      cmp["differences"][stat][labels[k]] = d;
    }
  }
  for (std::size_t k = 0; k < labels.size(); ++k) {
    std::int64_t steps = 0, breaks = 0, fragments = 0, failed = 0;
    for (const RunRecord& r : runs[k].records) {
      steps += r.steps;
      breaks += r.breaks;
      fragments += r.final_grains;
      failed += !realisation_failure(r).empty();
    }
    cmp["cost"][labels[k]] = {{"wall_s", runs[k].wall_s},  {"steps", steps},
                              {"breaks", breaks},          {"fragments", fragments},
                              {"realisations", runs[k].records.size()}, {"failed_realisations", failed}};
  }

  cmp["figures"] = json::array();
  write_or_throw(o.out + "/comparison.json", cmp.dump(2));  // the plot script reads it
  finish(o, cmp);
  return app::kExitOk;
}

const bool registered = crush::app::register_command(
    {"compare-rules", "Run a tier's validation realisations under several breakage rules and compare the statistics",
     [](CLI::App& sub) {
       auto o = std::make_shared<CompareOptions>();
       sub.add_option("--rules", o->rules, "comma-separated rules, the first the reference (e.g. paper,stress_plane)")
           ->delimiter(',');
       sub.add_option("--tier", o->tier, "smoke, ci or nightly");
       sub.add_option("--out", o->out, "output folder: comparison.json, comparison.md, <rule>/report.*")->required();
       sub.add_option("--data", o->data_dir, "the data/ folder (scenes, published values)");
       sub.add_option("--set", o->set,
                      "SCENE:key=value for every rule's run (as validate --set); a rule parameter "
                      "(SCENE:breakage.params.NAME=value) only for the rules that declare it")
           ->expected(1)
           ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
       sub.add_option("--bootstrap", o->bootstrap, "bootstrap replicates of the paired differences (default 200)");
       sub.add_flag("--no-plots", o->no_plots, "skip the PNG figures (scripts/plot_compare.py)");
       sub.add_flag("--replot", o->replot,
                    "draw the figures of an existing --out folder again from its comparison.json (and <rule>/ where "
                    "kept) and rewrite comparison.md; runs nothing");
       sub.add_option("--python", o->python, "the Python 3 with matplotlib that draws the figures (default: Debian's)");
       return [o]() { return run_compare(*o); };
     }});

}  // namespace
