#include "validation/cases/case.h"

#include <cmath>
#include <stdexcept>

namespace crush::validation {

const Scene& scene_named(const TierScenes& scenes, const std::string& name) {
  const auto it = scenes.find(name);
  if (it == scenes.end()) throw std::out_of_range("validation: scene '" + name + "' was not loaded");
  return it->second;
}

const char* to_string(Tier t) {
  switch (t) {
    case Tier::kCi: return "ci";
    case Tier::kNightly: return "nightly";
    case Tier::kFull: return "full";
  }
  return "unknown";
}

bool parse_tier(const std::string& s, Tier& t) {
  if (s == "ci") t = Tier::kCi;
  else if (s == "nightly") t = Tier::kNightly;
  else if (s == "full") t = Tier::kFull;
  else return false;
  return true;
}

double published_value(const Published& p, const std::string& key) {
  const auto it = p.find(key);
  return it == p.end() ? std::nan("") : it->second;
}

Statistic compare(const std::string& name, const std::string& figure, const std::string& what, double measured,
                  double lo, double hi, double published, double tolerance, const std::string& note) {
  Statistic s;
  s.name = name;
  s.figure = figure;
  s.statistic = what;
  s.measured = measured;
  s.ci95_lo = lo;
  s.ci95_hi = hi;
  s.published = published;
  s.tolerance = tolerance;
  s.pass = std::isfinite(measured) && std::isfinite(published) && std::abs(measured - published) <= tolerance;
  s.note = note;
  return s;
}

}  // namespace crush::validation
