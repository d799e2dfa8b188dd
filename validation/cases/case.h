// A validation case: the realisations it needs (scenes), and the statistics it computes from their
// records against the published values. Each statistic becomes one row of the report
// ({"cases": {NAME: {"statistic", "measured", "published", "tolerance", "ci95", "pass"}}}).
//
// Tolerances are per tier and stated with their reason next to each case: the CI tier runs few
// realisations at reduced scale, so its tolerances are wide; a published number that is not
// reproduced is reported with the measured value and the gap, never forced.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "solver/scene/scene.h"
#include "validation/ensemble.h"

namespace crush::validation {

enum class Tier { kCi = 0, kNightly, kFull };
const char* to_string(Tier t);
bool parse_tier(const std::string& s, Tier& t);

// Published values, flattened from data/published/iliev2019.toml ("strength_scaling.force_exponent").
using Published = std::map<std::string, double>;

struct Statistic {
  std::string name;            // report key, e.g. "strength_scaling.force_exponent"
  std::string figure;          // "Fig. 3"
  std::string statistic;       // what is measured, in words
  double measured = 0.0;
  double published = 0.0;
  double tolerance = 0.0;      // |measured - published| <= tolerance passes (unless `kind` says otherwise)
  double ci95_lo = 0.0, ci95_hi = 0.0;
  bool pass = false;
  std::string note;            // why it passed/failed, what the tolerance rests on
};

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

// Helper: a statistic with a symmetric tolerance around the published value.
Statistic compare(const std::string& name, const std::string& figure, const std::string& what, double measured,
                  double lo, double hi, double published, double tolerance, const std::string& note);

double published_value(const Published& p, const std::string& key);

}  // namespace crush::validation
