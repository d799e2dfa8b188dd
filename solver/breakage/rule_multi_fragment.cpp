// Rule "multi_fragment": the paper's criterion and split plane n_p (beta from the params), but one breaking
// event makes k fragments instead of two: k wedges of angle 2 pi / k around an axis a through the centre of
// mass, a in the plane of n_p (the intermediate principal stress axis n2 made orthogonal to n_p; any
// perpendicular when n2 is parallel to n_p). The first wedge boundary is the half-plane spanned by a and
// n_p x a, so the wedges of k = 2 would be the paper's two halves; k >= 3 is the disintegration from a single
// event the paper's outlook asks about (its Ref. [13]: power-law single-grain PSDs). Each wedge is convex (the
// intersection of two half-spaces, angle <= 2 pi / 3). A wedge thinner than the sliver limit or a part below
// min_volume refuses the event by name (fragmentation.h).
#include <cmath>
#include <map>
#include <string>

#include "solver/breakage/breakage_rule.h"
#include "solver/breakage/mohr_coulomb_decision.h"

namespace crush {
namespace {

constexpr double kPi = 3.14159265358979323846;

class MultiFragmentRule final : public BreakageRule {
 public:
  explicit MultiFragmentRule(const BreakageParams& p)
      : params_(p), k_(static_cast<int>(rule_parameter(p, "k"))) {}
  const char* name() const override { return "multi_fragment"; }
  BreakDecision decide(const GrainState& grain, const StressState& stress, Rng& /*rng*/) const override {
    BreakDecision d = decide_mohr_coulomb(grain, stress, params_.strength, params_.beta, params_.diameter);
    if (!d.breaks) return d;
    const Vec3 np = d.plane_normal.normalized();
    Vec3 a = stress.axes.col(1) - stress.axes.col(1).dot(np) * np;
    if (!(a.norm() > 1e-6)) {  // n2 along n_p: take the coordinate axis least aligned with n_p
      int i = 0;
      np.cwiseAbs().minCoeff(&i);
      a = Vec3::Unit(i) - np(i) * np;
    }
    a.normalize();
    const Vec3 e1 = np.cross(a), e2 = np;  // e1 x e2 = a
    // m_j = a x u_j, u_j = cos t_j e1 + sin t_j e2: the normal of boundary half-plane j (towards wedge j).
    std::vector<Vec3> m(static_cast<std::size_t>(k_));
    for (int j = 0; j < k_; ++j) {
      const double t = 2.0 * kPi * j / k_;
      m[static_cast<std::size_t>(j)] = std::cos(t) * e2 - std::sin(t) * e1;
    }
    d.cells.resize(static_cast<std::size_t>(k_));
    for (int j = 0; j < k_; ++j) {
      // Wedge j, between boundaries j and j + 1: m_j . x >= 0 and m_{j+1} . x <= 0 (x from the centroid).
      d.cells[static_cast<std::size_t>(j)] = {{-m[static_cast<std::size_t>(j)], 0.0},
                                               {m[static_cast<std::size_t>((j + 1) % k_)], 0.0}};
    }
    return d;
  }

 private:
  BreakageParams params_;
  int k_;
};

MadeRule make_multi_fragment_rule(const BreakageParams& p) {
  MadeRule out;
  out.status = validate(p.strength, /*check_pf=*/true);
  if (out.status == BreakageStatus::kOk && !(std::isfinite(p.beta) && p.beta >= 0.0))
    out.status = BreakageStatus::kInvalidBeta;
  if (out.status == BreakageStatus::kOk) out.rule = std::make_unique<MultiFragmentRule>(p);
  return out;
}

std::string check_multi_fragment_parameters(const std::map<std::string, double>& own) {
  const double k = own.at("k");
  return k == std::floor(k) ? std::string() : "k must be a whole number";
}

}  // namespace

RuleRegistration register_multi_fragment_rule() {
  return {"multi_fragment",
          "as paper, but one event makes k wedge fragments around an axis in the split plane (disintegration)",
          &make_multi_fragment_rule,
          {{"k", "-", 3.0, 12.0, false, false, 3.0, "fragments per breaking event (whole number): k wedges of 2 pi / k"}},
          &check_multi_fragment_parameters};
}

}  // namespace crush
