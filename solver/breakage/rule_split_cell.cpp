// Rule "split_cell": the split-cell rule of Gladkyy & Kuna (Granular Matter 19, 41, 2017; the paper's
// Ref. [45]) as YADE implements it (class SplitPolyMohrCoulomb), i.e. the paper's rule without the beta
// mixing of the split plane. It is there so the testbed can show what the paper's convex combination (and
// the choice of the Weibull size) changes.
//
// What YADE does. Read in YADE's trunk (GitHub mirror cosurgi/trunk, commit 62fd55d),
// pkg/dem/Polyhedra_splitter.cpp, line numbers of that file:
//   Grain stress: getStressForEachBody (l. 28-43) sums F (x) (x_contact - x_body) over the grain's
//     contacts, F = normal + shear force on that grain (l. 40-41); SplitPolyMohrCoulomb::action (l. 224)
//     symmetrises it by averaging the off-diagonal pairs (Symmetrize, l. 58-65, called l. 250) and divides
//     the eigenvalues by the volume (l. 254): S1 = largest, S3 = smallest, tension positive. That is Eq. (2)
//     with the contact vector, as grain_stress.h computes it.
//   Failure test (l. 276-305): exactly one mode, chosen by the signs of S1 and S3:
//     S1 <= 0 and S3 <= 0: compression, sigma_eff = -S3, strength sigmaCD (l. 277-285);
//     S1 > 0 and S3 > 0:   tension, sigma_eff = S1, strength sigmaCZ (l. 286-294);
//     otherwise:           shear, sigma_eff = |S1 - (sigmaCZ / sigmaCD) S3|, strength sigmaCZ (l. 296-305).
//     With Weibull on (Wei_P > 0) each comparison is isPolyhedraBroken (l. 214-223): broken when
//     1 - exp(-(V / V0) (sigma_eff / sigma_0)^m) > P (l. 216), sigma_0 the mode's strength above, V the
//     grain's volume, V0 = Wei_V0 (a material constant, default 1e-9 m^3), m = Wei_m, P = Wei_P (one
//     fixed value per material, like the paper's P_f = 0.6). Inverted: sigma_eff > sigma_0 (-(V0/V)
//     ln(1 - P))^(1/m), i.e. Eq. (4) with (d0/d)^3 replaced by V0/V: a VOLUME-based Weibull size. (The
//     volume-based getStrength of l. 48-53, strength / r_eq with r_eq the volume-equivalent radius in mm,
//     is the size law of the older PolyhedraSplitter and of SplitPolyTauMax, not of SplitPolyMohrCoulomb;
//     Wei_S0 is only written to its log.)
//   Split plane: normal (n1 + n3) normalised, n1 and n3 the eigenvectors of S1 and S3 (l. 329), through
//     b->state->pos (l. 341), which for a YADE polyhedron is its centroid (Polyhedra_support.cpp,
//     NewPolyhedra and SplitPolyhedra set pos = GetCentroid()). No shape term. This is the same plane as
//     rule stress_plane's n_sigma = (n1 + n3)/|n1 + n3| (split_plane.h): a maximum-shear plane. Which of
//     the two conjugate planes (n1 + n3 or n1 - n3) YADE cuts along is set by the arbitrary signs of its
//     eigen solver's vectors; here principal_frame's deterministic signs choose, as in stress_plane. The
//     plane NORMAL to a principal direction appears only in SplitPolyTauMax (l. 139-209): when
//     (S1 - S3)/2 does not exceed its shear strength but max |S_i| exceeds its normal strength, it cuts
//     normal to the axis of that largest |S_i| (l. 188-192); otherwise it too cuts along n1 + n3 (l. 181).
//   Velocities (Polyhedra_support.cpp, SplitPolyhedra): each part gets v + omega x (x_part - x_parent)
//     and the parent's omega, i.e. breakage.rigid_velocity_inheritance = true here; the two parts are cut
//     SPLITTER_GAP apart (a thin gap between them), ours touch. Both are the simulation's, not the rule's.
//
// What this rule does, then. Since YADE's plane is stress_plane's, the difference from stress_plane lies in
// the strength: the failure criterion is the paper's (failure_criterion.h, the shared Table I strengths),
// evaluated at the volume-based Weibull size,
//   sigma_c = sigma_0 ( -(V0 / V) ln(1 - P_f) )^(1/m),   V0 = v0_sphere_fraction * pi d0^3 / 6,
// i.e. Eq. (4) at the diameter d_V = d0 (V / V0)^(1/3) instead of the circumscribed d; with the default
// v0_sphere_fraction = 1, d_V is the volume-equivalent diameter (6 V / pi)^(1/3): a grain is as strong as
// its volume-equivalent sphere (the r_eq of YADE's getStrength). YADE's V0 is a free constant; tying it to
// d0 keeps the shared parameters meaning the same thing in every rule, and setting v0_sphere_fraction to a
// grain family's V / (pi d^3 / 6) gives those grains the paper's strength (only their fragments then
// differ). For the scenes' grains (30-vertex hulls on the (1, 0.9, 0.85) ellipsoid; measured over 200
// seeds) V / (pi d^3 / 6) = 0.540 +- 0.033 (d circumscribed), d_V = 0.814 d on average: at m = 3 and the
// default V0 they are about 1.23x stronger than under paper (v0_sphere_fraction = 0.54 removes that).
// The split plane is n_sigma, as stress_plane (isotropic stress: n_long, as stress_plane).
// So: split_cell - stress_plane is the Weibull size (volume vs circumscribed diameter); stress_plane -
// paper is the beta mixing. The params' beta and diameter measure are ignored.
//
// Where YADE's failure test differs from the paper's and this rule keeps the paper's: ours tests
// compression when sigma1 < 0, tension when sigma3 > 0, shear always, and reports the mode furthest past
// its surface. With sigma_S = sigma_T (YADE has no separate shear strength: it uses sigmaCZ) and
// sigma_T >= sigma_C / 2 (Table I: sigma_T = sigma_C / 2) the two make the same break / no-break decision
// for every stress state (the shear surface outside YADE's mixed quadrant is never reached before a
// cutoff; tests/breakage/rule_split_cell_test.cpp checks it on a grid). For sigma_T < sigma_C / 2 ours
// also fails near-hydrostatic compression in shear (failure_criterion.h), YADE does not; for sigma_S !=
// sigma_T ours uses sigma_S. YADE's "P_f > P" is our strict sigma_eff > sigma_c.
#include <cmath>
#include <limits>
#include <map>
#include <string>

#include "solver/breakage/breakage_rule.h"
#include "solver/breakage/mohr_coulomb_decision.h"

namespace crush {
namespace {

constexpr double kPi = 3.14159265358979323846;

class SplitCellRule final : public BreakageRule {
 public:
  explicit SplitCellRule(const BreakageParams& p)
      : strength_(p.strength), v0_(rule_parameter(p, "v0_sphere_fraction") * kPi / 6.0 * std::pow(p.strength.d0, 3)) {}
  const char* name() const override { return "split_cell"; }

  BreakDecision decide(const GrainState& grain, const StressState& stress, Rng& /*rng*/) const override {
    // d_V = d0 (V / V0)^(1/3): Eq. (4) at d_V is sigma_0 (-(V0/V) ln(1 - P_f))^(1/m). V <= 0 or NaN gives
    // d_V <= 0 or NaN, which evaluate_failure refuses (kInvalidDiameter). beta = 0: n_p = n_sigma =
    // (n1 + n3)/|n1 + n3|, YADE's SplitVector; through the centre of mass (split_grain cuts there).
    const double volume = grain.measures.mass.volume;
    const double d_v = volume > 0.0 ? strength_.d0 * std::cbrt(volume / v0_) : 0.0;
    return decide_mohr_coulomb_at_diameter(grain, stress, strength_, /*beta=*/0.0, d_v);
  }

 private:
  StrengthParams strength_;
  double v0_;  // the Weibull reference volume V0 (the length unit of d0, cubed)
};

MadeRule make_split_cell_rule(const BreakageParams& p) {
  MadeRule out;
  out.status = validate(p.strength, /*check_pf=*/true);
  if (out.status == BreakageStatus::kOk) out.rule = std::make_unique<SplitCellRule>(p);
  return out;
}

}  // namespace

RuleRegistration register_split_cell_rule() {
  return {"split_cell",
          "Gladkyy & Kuna 2017 as YADE's SplitPolyMohrCoulomb: plane (n1+n3) as stress_plane, Weibull size by volume "
          "V/V0",
          &make_split_cell_rule,
          {{"v0_sphere_fraction", "-", 0.0, std::numeric_limits<double>::infinity(), true, false, 1.0,
            "Weibull reference volume V0 over pi d0^3/6 (1: a grain is as strong as its volume-equivalent sphere)"}}};
}

}  // namespace crush
