// crushbench contact-check: every narrow-phase method (reference/contact_method.h) on the same random and hard
// grain pairs (reference/contact_cases.h), timed and compared with the exact oracle.
//
// Per method and case:
//   ns_per_pair      median over pairs of each pair's median query time over kTimingRepeats passes of the whole
//                    set (std::chrono::steady_clock around query() alone; prepare() and make_cache() untimed).
//                    Queries are cold (cache = null) except in "warm", where each pass makes a fresh cache,
//                    queries the previous poses untimed, then times the new poses with that cache; a method
//                    without cache (make_cache() null) is timed cold there too.
//   normal_err_p*    angle atan2(|n x n_o|, n . n_o) in rad between the method's normal and the oracle's, over
//                    the pairs where the method returned kOk with a measured gap (finite) or contact points.
//   gap_err_p*       |gap - gap_o| / max(|gap_o|, kGapErrorFloor d) (d = circumscribed diameter of A); for
//                    "touching" (gap_o = 0) the absolute |gap - gap_o| / d. Only over pairs with a finite gap:
//                    a method reporting gap = +inf ("separated, distance not measured", libccd and Bullet
//                    clipping) has no gap measurement there, which is not an error.
//   percentiles      nearest rank: the value at rank ceil(q n) of the n sorted values; null when n = 0.
//   failures         one per pair, first matching: the status name when status != kOk; "missed_overlap" when the
//                    oracle overlaps (gap_o < -kOverlapFloor d) and the method says apart (gap > 0);
//                    "normal_off" when the normal error > kNormalOff; "gap_off" when the gap error > kGapOff.
//   points_mean      mean contact point count over the kOk pairs.
// --knobs adds the common plane with one option changed (reference/contact_cases.h, common_plane_knob_names()) as
// pseudo-methods, so that the speed-accuracy chart shows the common plane's own trade-offs.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <limits>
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
using crush::ref::ContactPairCase;
namespace tol = crush::ref::contact_case_tol;

// Passes over the whole set; the median per pair rejects a pass disturbed by the other core's load.
constexpr int kTimingRepeats = 3;

struct ContactCheckOptions {
  int pairs = 50;
  std::uint64_t seed = 1;
  int vertices = 30;
  std::vector<double> half_axes{1.0, 0.9, 0.85};
  std::string json_file;
  std::vector<std::string> methods;
  bool knobs = false;
};

struct CaseSummary {
  double ns_per_pair = 0.0;
  std::optional<double> normal_p50, normal_p99, gap_p50, gap_p99, points_mean;
  int failures = 0;
  std::map<std::string, int> failures_by_status;
};

CaseSummary run_case(const crush::ref::ContactMethod& method, const ContactCaseSet& set) {
  const crush::ref::MethodRun run = crush::ref::run_method(method, set, kTimingRepeats);
  CaseSummary s;
  std::vector<double> normal_err, gap_err, points;
  for (std::size_t i = 0; i < set.pairs.size(); ++i) {
    const crush::ref::PairComparison c =
        crush::ref::compare_with_oracle(set.pairs[i], set.absolute_gap_error, run.results[i]);
    if (c.status_ok) points.push_back(static_cast<double>(c.points));
    if (c.normal_err) normal_err.push_back(*c.normal_err);
    if (c.gap_err) gap_err.push_back(*c.gap_err);
    if (!c.failure.empty()) {
      ++s.failures;
      ++s.failures_by_status[c.failure];
    }
  }
  s.ns_per_pair = *crush::ref::percentile(run.ns, 0.5);
  s.normal_p50 = crush::ref::percentile(normal_err, 0.5);
  s.normal_p99 = crush::ref::percentile(normal_err, 0.99);
  s.gap_p50 = crush::ref::percentile(gap_err, 0.5);
  s.gap_p99 = crush::ref::percentile(gap_err, 0.99);
  if (!points.empty()) {
    double sum = 0.0;
    for (double x : points) sum += x;
    s.points_mean = sum / static_cast<double>(points.size());
  }
  return s;
}

nlohmann::ordered_json num(const std::optional<double>& x) {
  return x ? nlohmann::ordered_json(*x) : nlohmann::ordered_json(nullptr);
}

std::string cell(const std::optional<double>& x, int precision) {
  if (!x) return "-";
  std::ostringstream s;
  s << std::setprecision(precision) << *x;
  return s.str();
}

int run_contact_check(const ContactCheckOptions& o) {
  using namespace crush;
  if (o.half_axes.size() != 3) throw app::UsageError("--half-axes needs three values a,b,c");
  const Vec3 axes(o.half_axes[0], o.half_axes[1], o.half_axes[2]);
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(axes[k]) || !(axes[k] > 0.0)) {
      std::ostringstream msg;
      msg << "--half-axes value " << o.half_axes[static_cast<std::size_t>(k)] << " must be a positive finite number";
      throw app::UsageError(msg.str());
    }
  const std::vector<std::string> all = ref::contact_method_names();
  std::vector<std::string> names = o.methods.empty() ? all : o.methods;
  if (o.knobs)
    for (const std::string& k : ref::common_plane_knob_names())
      if (std::find(names.begin(), names.end(), k) == names.end()) names.push_back(k);
  std::vector<std::unique_ptr<ref::ContactMethod>> methods;
  for (const std::string& name : names) {
    auto m = ref::make_method(name);
    if (!m) {
      std::string valid;
      for (const auto& v : all) valid += (valid.empty() ? "" : ", ") + v;
      throw app::UsageError("unknown method '" + name + "' (methods: " + valid +
                            ", or common_plane[tol=X], common_plane[cold], common_plane[no_manifold])");
    }
    methods.push_back(std::move(m));
  }

  // Checked before the (long) run so that an unwritable path fails at once; written atomically at the end,
  // so a stopped run leaves no empty or half-written file.
  if (std::string why; !o.json_file.empty() && !io::can_write_later(o.json_file, why))
    throw app::UsageError("cannot write " + o.json_file + ": " + why);

  ref::ContactCaseOptions copt;
  copt.pairs = o.pairs;
  copt.seed = o.seed;
  copt.vertices = o.vertices;
  copt.half_axes = axes;
  std::vector<ContactCaseSet> cases;
  std::string why;
  if (ref::make_contact_cases(copt, cases, why) != ref::CaseStatus::kOk)
    throw app::UsageError("could not build the pairs: " + why);
  const std::uint64_t hash = ref::pair_geometry_hash(cases);

  nlohmann::ordered_json j;
  j["methods"] = nlohmann::ordered_json::object();
  std::ostringstream table;
  table << "contact-check: " << o.pairs << " pairs per case, seed " << o.seed << ", " << o.vertices
        << " vertices, half-axes " << axes.x() << "," << axes.y() << "," << axes.z() << ", pair hash " << std::hex << std::setw(16) << std::setfill('0') << hash << std::dec
        << std::setfill(' ') << "\n";
  table << "ns: median per pair; normal error in rad; gap error relative (touching: absolute / d); '-' = not applicable\n";
  std::map<std::string, std::map<std::string, CaseSummary>> by_case;
  for (const auto& m : methods) {
    nlohmann::ordered_json jm;
    for (const ContactCaseSet& set : cases) {
      const CaseSummary s = run_case(*m, set);
      by_case[set.name][m->name()] = s;
      nlohmann::ordered_json fs = nlohmann::ordered_json::object();
      for (const auto& [k, v] : s.failures_by_status) fs[k] = v;
      jm["cases"][set.name] = {{"ns_per_pair", s.ns_per_pair},
                               {"normal_err_p50", num(s.normal_p50)},
                               {"normal_err_p99", num(s.normal_p99)},
                               {"gap_err_p50", num(s.gap_p50)},
                               {"gap_err_p99", num(s.gap_p99)},
                               {"failures", s.failures},
                               {"failures_by_status", fs},
                               {"points_mean", num(s.points_mean)}};
    }
    j["methods"][m->name()] = jm;
  }
  j["pairs"] = o.pairs;
  j["seed"] = o.seed;
  j["vertices"] = o.vertices;
  j["half_axes"] = o.half_axes;
  // Per case: its oracle gaps and how many pairs were placed shallower than the case's target because the
  // grains cannot overlap that deeply (flat grains; reference/contact_cases.h, kReachableDepthFraction).
  for (const ContactCaseSet& set : cases) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const ContactPairCase& p : set.pairs) {
      lo = std::min(lo, p.oracle.gap / p.d);
      hi = std::max(hi, p.oracle.gap / p.d);
    }
    j["cases"][set.name] = {{"oracle_gap_over_d_min", lo},
                            {"oracle_gap_over_d_max", hi},
                            {"reduced_depth_pairs", set.reduced_depth_pairs}};
  }

  if (!o.json_file.empty()) {
    std::ostringstream text;
    text << std::setprecision(17) << j.dump(2) << "\n";
    const io::IoStatus st = io::write_file_atomic(o.json_file, text.str(), io::Durability::kNoFsync);
    if (st != io::IoStatus::kOk) throw app::UsageError("cannot write " + o.json_file + ": " + io::to_string(st));
    std::cout << "contact-check: wrote " << o.json_file << " (pair hash " << std::hex << std::setw(16)
              << std::setfill('0') << hash << std::dec << ")\n";
    return app::kExitOk;
  }
  for (const ContactCaseSet& set : cases) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const ContactPairCase& p : set.pairs) {
      lo = std::min(lo, p.oracle.gap / p.d);
      hi = std::max(hi, p.oracle.gap / p.d);
    }
    table << "\n[" << set.name << "]  oracle gap / d in [" << std::setprecision(6) << lo << ", " << hi << "]";
    if (set.reduced_depth_pairs > 0)
      table << "; " << set.reduced_depth_pairs << " of " << set.pairs.size()
            << " pairs shallower than the case's target (the grains cannot overlap that deeply)";
    table << "\n";
    table << std::left << std::setw(16) << "method" << std::right << std::setw(11) << "ns/pair" << std::setw(11)
          << "n_err_p50" << std::setw(11) << "n_err_p99" << std::setw(11) << "g_err_p50" << std::setw(11)
          << "g_err_p99" << std::setw(8) << "points" << "  failures\n";
    for (const auto& m : methods) {
      const CaseSummary& s = by_case[set.name][m->name()];
      std::string fails = std::to_string(s.failures);
      for (const auto& [k, v] : s.failures_by_status) fails += " " + k + "=" + std::to_string(v);
      table << std::left << std::setw(16) << m->name() << (m->name().size() >= 16 ? " " : "") << std::right << std::setw(11)
            << cell(s.ns_per_pair, 6) << std::setw(11) << cell(s.normal_p50, 3) << std::setw(11)
            << cell(s.normal_p99, 3) << std::setw(11) << cell(s.gap_p50, 3) << std::setw(11) << cell(s.gap_p99, 3)
            << std::setw(8) << cell(s.points_mean, 3) << "  " << fails << "\n";
    }
  }
  std::cout << table.str();
  return app::kExitOk;
}

const bool registered = crush::app::register_command(
    {"contact-check", "Time every narrow-phase method on random and hard grain pairs against the exact oracle",
     [](CLI::App& sub) {
       auto o = std::make_shared<ContactCheckOptions>();
       sub.add_option("--pairs", o->pairs, "pairs per case (>= 1)")->check(CLI::Range(1, 1000000));
       sub.add_option("--seed", o->seed, "random seed")->check(crush::app::seed_range());
       sub.add_option("--vertices", o->vertices, "vertices of each random grain (>= 4)")
           ->check(CLI::Range(4, 100000));
       sub.add_option("--half-axes", o->half_axes, "ellipsoid half-axes a,b,c")->delimiter(',')->expected(3);
       sub.add_option("--json", o->json_file, "write the results as JSON to this file");
       sub.add_option("--methods", o->methods,
                      "comma-separated method names (default: all references and common_plane); also the "
                      "common plane with one knob changed: common_plane[tol=X] (EPA and GJK stop tolerance X, "
                      "default 1e-13 / 1e-14), common_plane[cold], common_plane[no_manifold]")
           ->delimiter(',');
       sub.add_flag("--knobs", o->knobs,
                    "add the common plane's knob pseudo-methods (common_plane[tol=1e-1 .. 1e-8], [cold], "
                    "[no_manifold]) for the speed-accuracy chart");
       return [o]() { return run_contact_check(*o); };
     }});

}  // namespace
