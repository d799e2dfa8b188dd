// The breakage rule interface: given a grain and its stress, does it break, in which mode, and along
// which plane. Rules are chosen by name (the scene file's breakage rule) through make_breakage_rule.
//
// Rules (each in its own file rule_<name>.cpp):
//   paper         Mohr-Coulomb + Weibull at a fixed P_f, split plane with beta from the params (default).
//   stress_plane  as paper but beta = 0: the plane from the stress alone (the cascading case the paper's
//                 shape term is meant to prevent).
//   random_pf     as paper but P_f drawn once per grain, uniform in (0, 1), by init_grain: each grain's
//                 critical stress then follows the Weibull distribution Eq. (3) exactly.
//   never         no breakage.
//
//   multi_fragment as paper, but one event makes k wedge fragments (BreakDecision::cells).
//   split_cell    Gladkyy & Kuna (2017) as YADE's SplitPolyMohrCoulomb: the plane of stress_plane and the
//                 Weibull size by volume, V/V0 (rule_split_cell.cpp says what YADE does, with lines).
//
// Adding a rule: write solver/breakage/rule_<name>.cpp defining `RuleRegistration register_<name>_rule()`
// (its name, a one-line description, a factory and the parameters it declares) and add the line
// CRUSH_RULE(<name>) to solver/breakage/rule_list.inc (README, "Writing a breakage rule"; the template is
// docs/rule_template.cpp). See breakage_rule.cpp for why the list is explicit. Every registered rule is
// then checked by the rule contract (tests/breakage/rule_contract_test.cpp) without a test of its own.
//
// A rule's own parameters: the strengths, Weibull parameters, beta and the diameter measure are shared by
// the rules (BreakageParams, scene keys breakage.sigma_C ...). Anything else a rule needs it declares in its
// RuleRegistration (name, unit, accepted range, default, meaning; and, where its parameters must agree,
// one check_parameters across them); the scene sets it in the table [breakage.params], the scene reader
// refuses a name the scene's rule does not declare, a value outside its range or parameters that fail the
// rule's check (one line naming the key and the value), `crushbench keys` lists the declarations, and
// make_breakage_rule hands the rule every declared parameter (the scene's value or the default) in
// BreakageParams::own. A new parameter is one entry in the rule's own file.
//
// Lifecycle: call rule.init_grain(grain, rng) once when a grain comes into being (every initial grain and
// every child of a split), then rule.decide(grain, stress, rng) each time its stress is evaluated.
// Rules are immutable after construction (decide and init_grain are const), so one rule object can serve
// all grains and threads; all randomness comes from the caller's Rng.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "solver/breakage/breakage_status.h"
#include "solver/breakage/diameter_measure.h"
#include "solver/breakage/failure_criterion.h"
#include "solver/breakage/grain_stress.h"
#include "solver/breakage/split_plane.h"
#include "solver/common/rng.h"
#include "solver/common/types.h"
#include "solver/geometry/mass_properties.h"
#include "solver/geometry/polyhedron.h"

namespace crush {

// The grain's d in the measure the rule uses.
double grain_diameter(const GrainMeasures& g, DiameterMeasure m);

// A rule's parameters. No physical defaults here (kUnset, see solver/common/types.h): the scene holds the
// shared ones and breakage_params(scene) (solver/scene/scene_mapping.h) fills this struct.
struct BreakageParams {
  StrengthParams strength;  // sigma_C, sigma_T, sigma_S, d0, weibull_m, P_f
  double beta = kUnset;     // split-plane exponent (paper: 1); >= 0
  DiameterMeasure diameter = DiameterMeasure::kCircumscribed;
  // The rule's own declared parameters by name (the scene's [breakage.params]); make_breakage_rule adds
  // the defaults of those not given before the factory sees them.
  std::map<std::string, double> own;
};

// One parameter a rule declares for itself.
struct RuleParameter {
  const char* name;       // the key in [breakage.params]
  const char* unit;       // SI unit, "-" for a pure number
  double min, max;        // the accepted range (finite bounds; +-inf for none)
  bool min_open, max_open;  // whether the bound itself is refused
  double default_value;
  const char* meaning;    // one line
};
// "" when `value` is in the declared range, else the reason ("must be in (0, 1]").
std::string check_rule_parameter(const RuleParameter& p, double value);
// The accepted range in words ("in (0, 1]", ">= 0", "finite").
std::string rule_parameter_range(const RuleParameter& p);
// The value of a declared parameter in params.own (make_breakage_rule has put every declared one there).
double rule_parameter(const BreakageParams& params, const char* name);

// What a rule needs to know about one grain. The measures are in the frame of the grain's polyhedron
// (world or body); the stress passed to decide() must be in that same frame.
struct GrainState {
  GrainMeasures measures;           // d from measures (BreakageParams::diameter); lambda from measures.extents
  int generation = 0;               // splits since the original grain
  std::optional<double> pf_sample;  // per-grain failure probability, drawn once by init_grain (random_pf)
};

// measure_grain(shape, density) plus the generation; pf_sample left empty.
GrainState make_grain_state(const ConvexPolyhedron& shape, int generation, double density = 1.0);

// One bound of a fragment cell: the points x with normal . (x - c) <= offset, c the parent's centre of mass,
// `normal` (need not be unit; offset is measured along the unit normal) in the frame of the decision.
struct CellBound {
  Vec3 normal = Vec3::UnitZ();
  double offset = 0.0;
};
// A fragment of a multi-fragment event: the parent clipped by each bound (a convex cell).
using FragmentCell = std::vector<CellBound>;

struct BreakDecision {
  BreakageStatus status = BreakageStatus::kOk;  // not kOk: breaks is false and the status says why
  bool breaks = false;
  FailureMode mode = FailureMode::kNone;
  FailureMode governing = FailureMode::kShear;  // mode closest to (or past) failure
  Vec3 plane_normal = Vec3::UnitZ();            // unit n_p, valid when breaks
  PlaneSource plane_source = PlaneSource::kBlended;
  double sigma_eff = 0.0;
  double sigma_critical = 0.0;
  double ratio = 0.0;                           // sigma_eff / sigma_critical
  double lambda = 0.0;                          // a / c of the grain (when a plane was computed)
  // Empty (every rule but multi-fragment ones): the event splits the grain in two along plane_normal
  // (split_grain). Otherwise the event makes one fragment per cell; the cells must tile space (every
  // point of the grain in exactly one cell), which fragment_grain checks by volume (fragmentation.h).
  std::vector<FragmentCell> cells;
};

class BreakageRule {
 public:
  virtual ~BreakageRule() = default;
  virtual const char* name() const = 0;
  // Once per grain, when it is created. Default: nothing. random_pf draws the grain's P_f here, so that
  // a grain's strength is one sample kept for its life, not a fresh draw at every step (which would
  // turn the Weibull strength into a per-step survival lottery).
  virtual void init_grain(GrainState& grain, Rng& rng) const;
  virtual BreakDecision decide(const GrainState& grain, const StressState& stress, Rng& rng) const = 0;
};

struct MadeRule {
  BreakageStatus status = BreakageStatus::kOk;  // kUnknownRule, or the parameter status of the rule
  std::unique_ptr<BreakageRule> rule;           // null unless status == kOk
};

// The rule of that name with those parameters; kUnknownRule for a name not in breakage_rule_names(),
// kUnknownRuleParameter / kInvalidRuleParameter for an own parameter the rule does not declare, outside
// its range or failing the rule's check_parameters, or the rule's first invalid parameter (validate(StrengthParams), kInvalidBeta). The shared
// parameters have no defaults: BreakageParams{} is refused (kInvalidStrength) by every rule that reads them.
MadeRule make_breakage_rule(const std::string& name, const BreakageParams& params);

// All registered names, in list order.
std::vector<std::string> breakage_rule_names();

// The one-line description of a rule, or nullptr for an unknown name.
const char* breakage_rule_description(const std::string& name);

// --- For rule files -------------------------------------------------------------------------------
using BreakageRuleFactory = MadeRule (*)(const BreakageParams& params);
// A condition across a rule's own parameters (every declared one present, each in its range): "" when
// they hold together, else the reason ("pf_min must be below pf_max").
using RuleParameterCheck = std::string (*)(const std::map<std::string, double>& own);

struct RuleRegistration {
  const char* name;
  const char* description;
  BreakageRuleFactory factory;
  std::vector<RuleParameter> parameters = {};  // the rule's own, in the order documented
  RuleParameterCheck check_parameters = nullptr;  // none: each parameter's range is all there is
  bool can_break = true;  // false only for a rule that never breaks (never): the contract then checks that
};

// False for a rule registered as never breaking (RuleRegistration::can_break); true otherwise.
bool breakage_rule_can_break(const std::string& name);

// The parameters a rule declares, or nullptr for an unknown name.
const std::vector<RuleParameter>* breakage_rule_parameters(const std::string& name);

// The rule's condition across its own parameters, on `own` with the declared defaults added: "" when it
// holds (or the rule has none, or the name is unknown), else the reason. Each parameter is assumed
// declared and in its range (check_rule_parameter).
std::string check_rule_parameters_together(const std::string& name, const std::map<std::string, double>& own);

}  // namespace crush
