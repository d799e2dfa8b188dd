// crushbench contact-stability: the stability map. For every narrow-phase method, the failure rate over sweeps
// of overlap depth, face-face angle, sliver thickness, size ratio and distance from the origin (the pairs of
// reference/contact_cases.h, make_stability_sweeps), against the exact oracle.
//
// A pair fails (stability_tol in reference/contact_cases.h) when
//   - its status is not kOk, or the method says apart where the oracle overlaps (status failure), or
//   - its normal is more than kNormalErr = 1e-6 rad from the oracle's (normal failure), or
//   - its relative gap error |gap - gap_o| / max(|gap_o|, 1e-3 d) exceeds kGapErr = 1e-6 (gap failure).
// failure_rate counts a pair once whatever the reasons; the three parts are reported separately too.
// Every cell of every sweep overlaps, so a method that measures no distance (gap = +inf) there has missed it.
// Known failures of the reference codes are results, not removed cases.
//
// Per method and cell: failure_rate, status_failure_rate, normal_failure_rate, gap_failure_rate, status_failures
// (counts by name: the status, or "missed_overlap"), normal_err_p99
// and gap_err_p99 (nearest rank over the pairs with a measurement, null when none) and ns_per_pair (median of
// one pass, cold or with --warm warm: a rough figure; contact-check is the timing tool).
// --warm: every pair is queried with a cache filled one step of motion earlier (reference/contact_cases.h,
// add_previous_steps): the map of the warm path.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "app/command.h"
#include "app/io/atomic_file.h"
#include "reference/contact_cases.h"
#include "reference/contact_method.h"

namespace {

using crush::ref::ContactCaseSet;
namespace stol = crush::ref::stability_tol;

// One pass: the map is about correctness; contact-check times with repeats.
constexpr int kTimingRepeats = 1;

struct StabilityOptions {
  int pairs = 40;
  std::uint64_t seed = 1;
  int vertices = 30;
  std::string json_file;
  std::string png_file;
  std::vector<std::string> methods;
  bool warm = false;
  std::string python = CRUSHBENCH_PYTHON_EXE;
  std::string script = CRUSHBENCH_DATA_DIR "/../scripts/plot_stability.py";
};

struct CellSummary {
  double failure_rate = 0.0, status_rate = 0.0, normal_rate = 0.0, gap_rate = 0.0, ns = 0.0;
  std::optional<double> normal_p99, gap_p99;
  std::map<std::string, int> status_counts;   // status failures by name (the status, or "missed_overlap")
};

CellSummary run_cell(const crush::ref::ContactMethod& method, const ContactCaseSet& cell) {
  const crush::ref::MethodRun run = crush::ref::run_method(method, cell, kTimingRepeats);
  int failed = 0, status_failed = 0, normal_failed = 0, gap_failed = 0;
  std::vector<double> normal_err, gap_err;
  std::map<std::string, int> counts;
  for (std::size_t i = 0; i < cell.pairs.size(); ++i) {
    const crush::ref::PairComparison c =
        crush::ref::compare_with_oracle(cell.pairs[i], cell.absolute_gap_error, run.results[i]);
    if (c.normal_err) normal_err.push_back(*c.normal_err);
    if (c.gap_err) gap_err.push_back(*c.gap_err);
    const bool status_fail = !c.status_ok || c.missed_overlap;
    // A kOk answer without a normal or a gap measurement on an overlapping pair has no accuracy: it fails.
    const bool normal_fail = !status_fail && (!c.normal_err || *c.normal_err > stol::kNormalErr);
    const bool gap_fail = !status_fail && (!c.gap_err || *c.gap_err > stol::kGapErr);
    if (status_fail) ++counts[c.failure];
    status_failed += status_fail;
    normal_failed += normal_fail;
    gap_failed += gap_fail;
    failed += status_fail || normal_fail || gap_fail;
  }
  const double n = static_cast<double>(cell.pairs.size());
  CellSummary s;
  s.failure_rate = failed / n;
  s.status_rate = status_failed / n;
  s.normal_rate = normal_failed / n;
  s.gap_rate = gap_failed / n;
  s.ns = *crush::ref::percentile(run.ns, 0.5);
  s.normal_p99 = crush::ref::percentile(normal_err, 0.99);
  s.gap_p99 = crush::ref::percentile(gap_err, 0.99);
  s.status_counts = std::move(counts);
  return s;
}

nlohmann::ordered_json num(const std::optional<double>& x) {
  return x ? nlohmann::ordered_json(*x) : nlohmann::ordered_json(nullptr);
}

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

int run_contact_stability(const StabilityOptions& o) {
  using namespace crush;
  std::vector<std::string> all = ref::contact_method_names();
  all.erase(std::remove(all.begin(), all.end(), "oracle"), all.end());   // the reference itself
  const std::vector<std::string> names = o.methods.empty() ? all : o.methods;
  std::vector<std::unique_ptr<ref::ContactMethod>> methods;
  for (const std::string& name : names) {
    auto m = ref::make_method(name);
    if (!m) {
      std::string valid;
      for (const auto& v : ref::contact_method_names()) valid += (valid.empty() ? "" : ", ") + v;
      throw app::UsageError("unknown method '" + name + "' (methods: " + valid + ", or common_plane[...])");
    }
    methods.push_back(std::move(m));
  }
  // Checked before the run so that an unwritable path fails at once; nothing is created until the end,
  // and then atomically, so a stopped or failed run leaves no empty or half-written file.
  for (const std::string* f : {&o.json_file, &o.png_file}) {
    std::string why;
    if (!f->empty() && !io::can_write_later(*f, why)) throw app::UsageError("cannot write " + *f + ": " + why);
  }

  ref::ContactCaseOptions copt;
  copt.pairs = o.pairs;
  copt.seed = o.seed;
  copt.vertices = o.vertices;
  std::vector<ref::StabilitySweep> sweeps;
  std::string why;
  if (ref::make_stability_sweeps(copt, sweeps, why) != ref::CaseStatus::kOk)
    throw app::UsageError("could not build the pairs: " + why);
  if (o.warm) ref::add_previous_steps(sweeps, o.seed);

  nlohmann::ordered_json j;
  {
    j["tolerance"] = {
        {"normal_err_rad", stol::kNormalErr},
        {"gap_err_rel", stol::kGapErr},
        {"gap_err_floor", ref::contact_case_tol::kGapErrorFloor},
        {"rule", "a pair fails when its status is not ok, it misses an overlap, its normal is more than "
                 "normal_err_rad from the oracle's, or |gap - gap_oracle| / max(|gap_oracle|, gap_err_floor d) "
                 "> gap_err_rel"},
        {"target_overlap", stol::kTargetOverlap},
    };
  }
  j["pairs"] = o.pairs;
  j["seed"] = o.seed;
  j["vertices"] = o.vertices;
  j["warm"] = o.warm;
  j["sweeps"] = nlohmann::ordered_json::object();
  std::ostringstream table;
  table << "contact-stability: " << o.pairs << " pairs per cell, seed " << o.seed << ", " << o.vertices
        << " vertices" << (o.warm ? ", warm (each cache filled one step of motion earlier)" : "")
        << "; failure = status not ok, missed overlap, normal error > " << stol::kNormalErr
        << " rad or relative gap error > " << stol::kGapErr << "\n";
  table << "failure rate per cell ('*' = cell under the issue's accuracy target, overlap >= "
        << stol::kTargetOverlap << " d)\n";
  std::size_t name_width = 18;
  for (const auto& m : methods) name_width = std::max(name_width, m->name().size() + 2);
  for (const ref::StabilitySweep& sw : sweeps) {
    nlohmann::ordered_json js;
    js["unit"] = sw.unit;
    js["setup"] = sw.setup;
    js["values"] = sw.values;
    js["overlap"] = sw.overlap;
    js["target"] = sw.target;
    js["methods"] = nlohmann::ordered_json::object();
    table << "\n[" << sw.name << "]  " << sw.unit << "\n" << std::left << std::setw(static_cast<int>(name_width))
          << "method" << std::right;
    for (std::size_t c = 0; c < sw.values.size(); ++c) {
      std::ostringstream head;
      head << std::setprecision(3) << sw.values[c] << (sw.target[c] ? "*" : "");
      table << " " << std::setw(9) << head.str();
    }
    table << "\n";
    for (const auto& m : methods) {
      nlohmann::ordered_json jm;
      for (const char* k : {"failure_rate", "status_failure_rate", "normal_failure_rate", "gap_failure_rate",
                            "status_failures", "normal_err_p99", "gap_err_p99", "ns_per_pair"})
        jm[k] = nlohmann::ordered_json::array();
      table << std::left << std::setw(static_cast<int>(name_width)) << m->name() << std::right;
      for (const ContactCaseSet& cell : sw.cells) {
        const CellSummary s = run_cell(*m, cell);
        jm["failure_rate"].push_back(s.failure_rate);
        jm["status_failure_rate"].push_back(s.status_rate);
        jm["normal_failure_rate"].push_back(s.normal_rate);
        jm["gap_failure_rate"].push_back(s.gap_rate);
        nlohmann::ordered_json counts = nlohmann::ordered_json::object();
        for (const auto& [k, v] : s.status_counts) counts[k] = v;
        jm["status_failures"].push_back(counts);
        jm["normal_err_p99"].push_back(num(s.normal_p99));
        jm["gap_err_p99"].push_back(num(s.gap_p99));
        jm["ns_per_pair"].push_back(s.ns);
        std::ostringstream rate;
        rate << std::fixed << std::setprecision(2) << s.failure_rate;
        table << " " << std::setw(9) << rate.str();
      }
      table << "\n";
      js["methods"][m->name()] = jm;
    }
    j["sweeps"][sw.name] = js;
  }

  std::string json_path = o.json_file;
  std::string temp_json;
  const std::string text = [&] {
    std::ostringstream t;
    t << std::setprecision(17) << j.dump(2) << "\n";
    return t.str();
  }();
  if (!o.json_file.empty()) {
    const io::IoStatus st = io::write_file_atomic(o.json_file, text, io::Durability::kNoFsync);
    if (st != io::IoStatus::kOk) throw app::UsageError("cannot write " + o.json_file + ": " + io::to_string(st));
  } else if (!o.png_file.empty()) {
    // The plot script reads JSON: a temporary file when no --json was asked for.
    char name[] = "/tmp/crushbench_stability_XXXXXX";
    const int fd = ::mkstemp(name);
    if (fd < 0) throw app::UsageError("cannot create a temporary JSON file for the plot");
    ::close(fd);
    temp_json = name;
    if (io::write_file_atomic(temp_json, text, io::Durability::kNoFsync) != io::IoStatus::kOk) {
      std::remove(temp_json.c_str());
      throw app::UsageError("cannot write " + temp_json);
    }
    json_path = temp_json;
  }
  int rc = app::kExitOk;
  if (!o.png_file.empty()) {
    // The script draws into a temporary PNG beside the target, renamed over it only when it succeeded.
    const std::size_t slash = o.png_file.find_last_of('/');
    const std::string dir = slash == std::string::npos ? "" : o.png_file.substr(0, slash + 1);
    const std::string temp_png = dir + ".crushbench_stability_" + std::to_string(::getpid()) + ".png";
    const std::string cmd = shell_quote(o.python) + " " + shell_quote(o.script) + " " + shell_quote(json_path) +
                            " " + shell_quote(temp_png);
    if (std::system(cmd.c_str()) != 0 || std::rename(temp_png.c_str(), o.png_file.c_str()) != 0) {
      std::remove(temp_png.c_str());
      std::cerr << "crushbench contact-stability: plot failed: " << cmd << "\n";
      rc = app::kExitFailure;
    }
  }
  if (!temp_json.empty()) std::remove(temp_json.c_str());
  if (o.json_file.empty()) {
    std::cout << table.str();
  } else {
    std::cout << "contact-stability: wrote " << o.json_file << "\n";
  }
  if (!o.png_file.empty() && rc == app::kExitOk) std::cout << "contact-stability: wrote " << o.png_file << "\n";
  return rc;
}

const bool registered = crush::app::register_command(
    {"contact-stability",
     "Stability map: failure rate of every narrow-phase method over sweeps of overlap depth, face angle, sliver "
     "thickness, size ratio and distance from the origin (failure: status not ok, missed overlap, normal error "
     "> 1e-6 rad or relative gap error > 1e-6 against the exact oracle)",
     [](CLI::App& sub) {
       auto o = std::make_shared<StabilityOptions>();
       sub.add_option("--pairs", o->pairs, "pairs per cell (>= 1; default 40: about 10 s on 2 cores)")
           ->check(CLI::Range(1, 100000));
       sub.add_option("--seed", o->seed, "random seed")->capture_default_str()->check(crush::app::seed_range());
       sub.add_option("--vertices", o->vertices, "vertices of each random grain (>= 4)")
           ->check(CLI::Range(4, 100000))
           ->capture_default_str();
       sub.add_option("--json", o->json_file, "write the map as JSON to this file (no table on stdout)");
       sub.add_option("--png", o->png_file, "draw the heat map to this PNG (scripts/plot_stability.py)");
       sub.add_flag("--warm", o->warm,
                    "query warm: every pair's cache (for methods that keep one) is filled one step of motion earlier "
                    "(0.5 degrees, 0.1% of d); the pairs and the oracle are the same");
       sub.add_option("--methods", o->methods,
                      "comma-separated method names (default: common_plane and every reference adapter, not the "
                      "oracle)")
           ->delimiter(',');
       return [o]() { return run_contact_stability(*o); };
     }});

}  // namespace
