// The breakage rule registry.
//
// Registration pattern: each rule lives in one file rule_<name>.cpp and exposes one function
// `RuleRegistration register_<name>_rule()` returning its name, description, factory and parameters. The
// list (rule_list.inc) calls each of them: adding a rule is that one new file plus one line there.
//
// Why an explicit list and not static self-registering objects in each rule file: solver_breakage is a
// static library, and the linker only pulls an object file out of a static library when something
// references one of its symbols. A rule file that only contains a static registrar object is referenced
// by nobody, so its registration is silently dropped from executables that do not happen to use another
// symbol of that file (and which ones are dropped depends on link order). Referencing every register_*
// function from this list makes every rule present in every program that can call make_breakage_rule.
#include "solver/breakage/breakage_rule.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>

namespace crush {

#define CRUSH_RULE(name) RuleRegistration register_##name##_rule();
#include "solver/breakage/rule_list.inc"
#undef CRUSH_RULE

namespace {

// THE list of rules (rule_list.inc, one line per rule). Order is the order of breakage_rule_names().
constexpr RuleRegistration (*kRuleList[])() = {
#define CRUSH_RULE(name) &register_##name##_rule,
#include "solver/breakage/rule_list.inc"
#undef CRUSH_RULE
};

const std::vector<RuleRegistration>& registry() {
  // Built once, on first use (thread-safe static initialisation); no static-initialisation-order issue.
  static const std::vector<RuleRegistration> rules = [] {
    std::vector<RuleRegistration> r;
    for (auto reg : kRuleList) r.push_back(reg());
    return r;
  }();
  return rules;
}

const RuleRegistration* find_rule(const std::string& name) {
  for (const RuleRegistration& r : registry())
    if (name == r.name) return &r;
  return nullptr;
}

}  // namespace

const char* to_string(DiameterMeasure m) {
  switch (m) {
    case DiameterMeasure::kCircumscribed: return "circumscribed";
    case DiameterMeasure::kCentroid: return "centroid";
  }
  return "unknown";
}

double grain_diameter(const GrainMeasures& g, DiameterMeasure m) {
  return m == DiameterMeasure::kCentroid ? g.centroid_diameter : g.circumscribed_diameter;
}

void BreakageRule::init_grain(GrainState& /*grain*/, Rng& /*rng*/) const {}

GrainState make_grain_state(const ConvexPolyhedron& shape, int generation, double density) {
  GrainState g;
  g.measures = measure_grain(shape, density);
  g.generation = generation;
  return g;
}

MadeRule make_breakage_rule(const std::string& name, const BreakageParams& params) {
  const RuleRegistration* r = find_rule(name);
  MadeRule out;
  if (r == nullptr) {
    out.status = BreakageStatus::kUnknownRule;
    return out;
  }
  BreakageParams full = params;
  for (const auto& [key, value] : params.own) {
    const auto it = std::find_if(r->parameters.begin(), r->parameters.end(),
                                 [&key](const RuleParameter& p) { return key == p.name; });
    if (it == r->parameters.end()) {
      out.status = BreakageStatus::kUnknownRuleParameter;
      return out;
    }
    if (!check_rule_parameter(*it, value).empty()) {
      out.status = BreakageStatus::kInvalidRuleParameter;
      return out;
    }
  }
  for (const RuleParameter& p : r->parameters) full.own.emplace(p.name, p.default_value);
  if (r->check_parameters != nullptr && !r->check_parameters(full.own).empty()) {
    out.status = BreakageStatus::kInvalidRuleParameter;
    return out;
  }
  return r->factory(full);
}

std::string check_rule_parameters_together(const std::string& name, const std::map<std::string, double>& own) {
  const RuleRegistration* r = find_rule(name);
  if (r == nullptr || r->check_parameters == nullptr) return std::string();
  std::map<std::string, double> full = own;
  for (const RuleParameter& p : r->parameters) full.emplace(p.name, p.default_value);
  return r->check_parameters(full);
}

const std::vector<RuleParameter>* breakage_rule_parameters(const std::string& name) {
  const RuleRegistration* r = find_rule(name);
  return r == nullptr ? nullptr : &r->parameters;
}

std::string rule_parameter_range(const RuleParameter& p) {
  const bool lo = std::isfinite(p.min), hi = std::isfinite(p.max);
  const auto num = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return std::string(buf);
  };
  if (lo && hi)
    return "in " + std::string(p.min_open ? "(" : "[") + num(p.min) + ", " + num(p.max) + (p.max_open ? ")" : "]");
  if (lo) return std::string(p.min_open ? "> " : ">= ") + num(p.min);
  if (hi) return std::string(p.max_open ? "< " : "<= ") + num(p.max);
  return "finite";
}

std::string check_rule_parameter(const RuleParameter& p, double value) {
  const bool ok = std::isfinite(value) && (p.min_open ? value > p.min : value >= p.min) &&
                  (p.max_open ? value < p.max : value <= p.max);
  return ok ? std::string() : "must be " + rule_parameter_range(p);
}

double rule_parameter(const BreakageParams& params, const char* name) {
  const auto it = params.own.find(name);
  return it == params.own.end() ? kUnset : it->second;
}

std::vector<std::string> breakage_rule_names() {
  std::vector<std::string> names;
  for (const RuleRegistration& r : registry()) names.emplace_back(r.name);
  return names;
}

bool breakage_rule_can_break(const std::string& name) {
  const RuleRegistration* r = find_rule(name);
  return r == nullptr || r->can_break;
}

const char* breakage_rule_description(const std::string& name) {
  const RuleRegistration* r = find_rule(name);
  return r == nullptr ? nullptr : r->description;
}

}  // namespace crush
