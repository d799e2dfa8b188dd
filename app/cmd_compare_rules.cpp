// crushbench compare-rules --rules paper,NAME[,...] --tier smoke|ci|nightly --out DIR (issue 15): runs the
// tier's validation realisations once per rule (breakage.rule set on every scene of the tier, all else the
// same: the same seeds, hence the same grains) through the validation runner, keeps each rule's full report
// in DIR/<rule>/, and writes DIR/comparison.json and DIR/comparison.md: every statistic per rule (value,
// interval, outcome), the paired difference of each rule against the first (validation/compare.h: a
// stratified paired bootstrap over the realisations, fixed seed) and the cost (wall time, steps, breaks,
// fragments). Serial only (one validation run after another in this process). Bad input: one line, exit 2,
// nothing written.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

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

int run_compare(const CompareOptions& o) {
  // All input checked before anything runs or is written.
  const std::vector<std::string> known = breakage_rule_names();
  std::string known_list;
  for (const std::string& n : known) known_list += (known_list.empty() ? "" : ", ") + n;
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
    vo.set = o.set;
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
      cmp["statistics"][stat][labels[k]] = {{"measured", cs[stat]["measured"]}, {"ci95", cs[stat]["ci95"]},
                                            {"outcome", cs[stat]["outcome"]}};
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

  std::ostringstream md;
  md << std::setprecision(4);
  md << "# crushbench compare-rules (tier " << o.tier << ")\n\nRules: ";
  for (std::size_t k = 0; k < labels.size(); ++k) md << (k ? ", " : "") << "`" << labels[k] << "`";
  md << " (reference: `" << labels.front() << "`). Each rule ran the same realisations; its full report is in "
     << "`<rule>/report.md`.\n\nMethod: " << cmp["method"].get<std::string>() << ".";
  for (const auto& [c, n] : stratum_singletons)
    if (n > 0)
      md << " " << c << ": " << n << " strata of one realisation add no resampling variance, so its intervals "
         << "understate the uncertainty.";
  md << "\n\n";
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
    md << "| " << l << " | " << c["wall_s"].get<double>() << " | " << c["realisations"] << " (" << c["failed_realisations"]
       << ") | " << c["steps"] << " | " << c["breaks"] << " | " << c["fragments"] << " |\n";
  }
  write_or_throw(o.out + "/comparison.json", cmp.dump(2));
  write_or_throw(o.out + "/comparison.md", md.str());
  std::cout << md.str();
  return app::kExitOk;
}

const bool registered = crush::app::register_command(
    {"compare-rules", "Run a tier's validation realisations under several breakage rules and compare the statistics",
     [](CLI::App& sub) {
       auto o = std::make_shared<CompareOptions>();
       sub.add_option("--rules", o->rules, "comma-separated rules, the first the reference (e.g. paper,stress_plane)")
           ->delimiter(',')
           ->required();
       sub.add_option("--tier", o->tier, "smoke, ci or nightly");
       sub.add_option("--out", o->out, "output folder: comparison.json, comparison.md, <rule>/report.*")->required();
       sub.add_option("--data", o->data_dir, "the data/ folder (scenes, published values)");
       sub.add_option("--set", o->set, "SCENE:key=value for every rule's run (as validate --set; e.g. rule parameters)")
           ->expected(1)
           ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
       sub.add_option("--bootstrap", o->bootstrap, "bootstrap replicates of the paired differences (default 200)");
       return [o]() { return run_compare(*o); };
     }});

}  // namespace
