// A validation case: the realisations it needs (scenes), and the statistics it computes from their
// records against the published values. Each statistic becomes one row of the report
// ({"cases": {NAME: {"statistic", "measured", "published", "tolerance", "ci95", "pass"}}}).
//
// Tolerances are per tier and stated with their reason next to each case: the CI tier runs few
// realisations at reduced scale, so its tolerances are wide; a published number that is not
// reproduced is reported with the measured value and the gap, never forced.
#pragma once

#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "solver/scene/scene.h"
#include "validation/ensemble.h"

namespace crush::validation {

// kSmoke (issue 15): a first answer in minutes (strength scaling at 3 sizes, one single-grain crush to a few
// dozen fragments, no packed bed); its statistics are mostly inconclusive by design.
enum class Tier { kCi = 0, kNightly, kFull, kSmoke };
const char* to_string(Tier t);
bool parse_tier(const std::string& s, Tier& t);

// Published values, flattened from data/published/iliev2019.toml ("strength_scaling.force_exponent").
using Published = std::map<std::string, double>;

// The three outcomes of a judged statistic (issue 14), plus observations shown without a verdict.
//  - reproduced: the measured value lies in the acceptance band and so does its whole 95% interval;
//  - not reproduced: the interval (or, without one, the value) lies outside the band, or the data are
//    missing (a window never reached, a snapshot never taken, a fit that failed);
//  - inconclusive: the interval overlaps the band's edge; `realisations_needed` says roughly how many
//    realisations would shrink the interval (as 1/sqrt(n)) to one side of the edge;
//  - observation: shown in the report, outside the pass count (a sign that cannot fail, a shape with no
//    published number).
enum class Outcome { kReproduced = 0, kNotReproduced, kInconclusive, kObservation };
const char* to_string(Outcome o);

struct Statistic {
  std::string name;            // report key, e.g. "strength_scaling.force_exponent"
  std::string figure;          // "Fig. 3"
  std::string statistic;       // what is measured, in words
  double measured = 0.0;
  double published = 0.0;
  double tolerance = 0.0;      // |measured - published| <= tolerance passes (unless `kind` says otherwise)
  double ci95_lo = 0.0, ci95_hi = 0.0;
  bool pass = false;            // outcome == kReproduced (kept for the reduction sweeps' readers)
  std::string note;            // why it passed/failed, what the tolerance rests on
  // Acceptance band; NaN edges are set by judge() to published -+ tolerance. An infinite edge makes a
  // one-sided band (e.g. (0, inf) for "a_n rises"); an open edge excludes its value.
  double band_lo = std::numeric_limits<double>::quiet_NaN();
  double band_hi = std::numeric_limits<double>::quiet_NaN();
  bool band_lo_open = false, band_hi_open = false;
  bool observation = false;    // shown, not judged (outside the pass count)
  std::string missing;         // non-empty: the data the statistic needs are missing, and why
  int realisations = 0;        // realisations the interval rests on (0: those of the case)
  std::string tolerance_reason;  // from data/published/tolerances.toml (or the case's note)
  Outcome outcome = Outcome::kNotReproduced;
  std::string reason;          // why this outcome (set by judge)
  long realisations_needed = 0;  // inconclusive: rough realisations for a decision (0: not estimable)
};

// Sets band (when not set), outcome, reason, realisations_needed and pass from the measured value, the
// interval and the band. Idempotent: judging again after a new tolerance resets the band from it when
// `reset_band`.
void judge(Statistic& s, bool reset_band = false);

// Data a case hands to the report for its figure (plotted by scripts/plot_report.py).
struct FigureSeries {
  std::string label;
  std::vector<double> x, y, yerr;
  std::string style;           // "points", "line", "published"
};
struct FigureData {
  std::string file;            // e.g. "fig3_strength.png"
  std::string title, xlabel, ylabel;
  bool logx = false, logy = false;
  std::vector<FigureSeries> series;
};

struct CaseResult {
  std::string name;
  std::vector<Statistic> statistics;
  std::vector<FigureData> figures;
  int realisations = 0;
  int failed_realisations = 0;
  double wall_time_s = 0.0;
};

// The base scenes of a tier, by name ("single_grain", "packed_bed", ...). The command line loads each scene a
// selected case names from data/scenes/: <name>_<tier>.toml (ci, nightly), the nightly tier falling back to
// <name>_ci.toml, and <name>.toml for the full tier; `validate --set NAME:key=value` overrides its keys.
// A new scene is its files plus the name in the cases that run it.
using TierScenes = std::map<std::string, Scene>;

// scenes.at(name), or a named one-line error (std::out_of_range) when the caller did not load it.
const Scene& scene_named(const TierScenes& scenes, const std::string& name);

class ValidationCase {
 public:
  virtual ~ValidationCase() = default;
  virtual std::string name() const = 0;
  // The base scenes it runs (names of TierScenes).
  virtual std::vector<std::string> scenes() const = 0;
  // The scenes to run, each one realisation (seeds set).
  virtual std::vector<Scene> realisations(Tier tier, const TierScenes& scenes) const = 0;
  // The statistics from the records (in the order of realisations()).
  virtual CaseResult evaluate(Tier tier, const std::vector<RunRecord>& records, const Published& published) const = 0;
};

std::vector<std::unique_ptr<ValidationCase>> make_cases();

// Whether a realisation ended by its scene's own stop (stop_height, stop_force, stop_first_break): a run
// stopped by a limit (time.max_time, time.max_steps), a non-finite state, no grains left or a build error
// is a failed realisation, counted in the report and not used by the statistics. Empty when it completed,
// else the reason (the record's status).
std::string realisation_failure(const RunRecord& r);

// The quasi-static check (the paper monitored the kinetic energy "to ensure that the system is in a
// quasistatic regime"): the inertial number I = (du_z/dt / h) d sqrt(rho / P) over the loading, P the plate
// force over the cylinder's cross-section (the grain's, d^2 pi / 4, when `over_grain`), d the grains'
// generating diameter 2 size_m, rho their density, on the rows with at least 10% of the record's largest
// plate force. Statistic `<prefix>.quasi_static_inertial_number`: the largest over the realisations of
// each one's 90th percentile; reproduced (quasi-static) below 1e-3 (GDR MiDi, Eur. Phys. J. E 14, 341,
// 2004). The note gives the kinetic energy over the plate's work at the end.
Statistic quasi_static_statistic(const std::string& prefix, const std::vector<RunRecord>& records, const Scene& scene,
                                 bool over_grain);

// Gives every statistic without a realisation count the case's completed realisations and judges it again
// (called at the end of each case's evaluate, so its needed-realisation estimates are set).
void set_realisations(CaseResult& res);

// Statistics that combine cases: the packed bed's first fracture in units of the single-grain critical
// force F_c(d) = prefactor d^exponent of the same grain model (strength_scaling's fit of this run), at the
// bed grains' generating diameter d_cm; published 18 kN / F_c(5 cm) from the paper's numbers. Empty when
// either input statistic is absent (its case not selected); missing (not reproduced) when one has no value.
std::vector<Statistic> cross_case_statistics(const std::vector<Statistic>& all, const Published& published,
                                             double bed_grain_d_cm);

// Helper: a statistic with a symmetric tolerance around the published value.
Statistic compare(const std::string& name, const std::string& figure, const std::string& what, double measured,
                  double lo, double hi, double published, double tolerance, const std::string& note);

double published_value(const Published& p, const std::string& key);

}  // namespace crush::validation
