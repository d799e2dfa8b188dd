// strength_scaling (Fig. 3): sphere-generated single grains of five sizes over a decade, ten
// realisations each, loaded until the first fracture. Statistics: the log-log slopes and prefactors of
// the critical plate force F_c(d) and of the critical vertical stress sigma_zz_c(d) (the grain's
// Eq. (2) stress at the breaking step), d the diameter of the generating sphere as in Fig. 3.
//
// What each number tests. sigma_zz_c is set by the failure criterion alone (Eq. (4) with m = 3,
// P_f = 0.6: sigma_C* = 20 MPa (5 cm / d) 0.971 = 97 MPa cm / d in compression, and the shear branch
// gives the same threshold here), so its slope and prefactor test the stress and the criterion. F_c =
// |sigma_zz| V / h also depends on the grain's volume per height, i.e. on the vertex count
// (docs/model.md, "Vertex count"): the slope is still -3/m + 2 = 1, the prefactor is not a sharp test.
#include <cmath>
#include <map>

#include "validation/cases/case.h"
#include "validation/stats/linear_fit.h"

namespace crush::validation {
namespace {

class StrengthScaling final : public ValidationCase {
 public:
  std::string name() const override { return "strength_scaling"; }
  std::vector<std::string> scenes() const override { return {"single_grain"}; }

  static std::vector<double> radii(Tier t) {
    // Five generating radii, geometric over a decade of diameter (1 to 10 cm); the smoke tier keeps the
    // ends and the middle (3 sizes over the same decade).
    if (t == Tier::kSmoke) return {0.005, 0.005 * std::pow(10.0, 0.5), 0.05};
    return {0.005, 0.005 * std::pow(10.0, 0.25), 0.005 * std::pow(10.0, 0.5), 0.005 * std::pow(10.0, 0.75), 0.05};
  }
  static int per_size(Tier t) {
    if (t == Tier::kSmoke) return kSmokePerSize;
    return t == Tier::kCi ? 10 : (t == Tier::kNightly ? 20 : 10);
  }
  // Smoke: grains per size, so that the tier answers in minutes (its intervals are wide by design).
  static constexpr int kSmokePerSize = 4;

  std::vector<Scene> realisations(Tier tier, const TierScenes& scenes) const override {
    std::vector<Scene> out;
    int k = 0;
    for (double r : radii(tier))
      for (int i = 0; i < per_size(tier); ++i) {
        Scene s = scene_named(scenes, "single_grain");
        s.name = "strength_r" + std::to_string(r);
        s.grain.half_axes = Vec3(1.0, 1.0, 1.0);  // sphere-generated (Fig. 3)
        s.grain.size_m = r;
        s.loading.h0_m = -1.0;                    // start a gap above the deposited grain
        s.loading.gap_m = 0.02 * r;
        s.stop.first_break = true;
        s.stop.h_m = -1.0;
        s.output.snapshot_h_m.clear();
        s.seed = 1000 + static_cast<std::uint64_t>(k++);
        out.push_back(s);
      }
    return out;
  }

  CaseResult evaluate(Tier tier, const std::vector<RunRecord>& records, const Published& pub) const override {
    CaseResult res;
    res.name = name();
    std::map<double, std::vector<std::pair<double, double>>> by_d;  // d_cm -> (F_kN, sigma_MPa)
    std::vector<double> all_d, all_f, all_s;
    const auto rs = radii(tier);
    const int n = per_size(tier);
    for (std::size_t i = 0; i < records.size(); ++i) {
      const RunRecord& r = records[i];
      ++res.realisations;
      res.wall_time_s += r.wall_time_s;
      if (!realisation_failure(r).empty() || !r.first_break) {  // limit-stopped runs are failed ones
        ++res.failed_realisations;
        continue;
      }
      const double d_cm = 2.0 * rs[i / static_cast<std::size_t>(n)] * 100.0;
      const double f = r.first_break->top_force_N / 1e3;
      const double s = std::abs(r.first_break->sigma_zz_Pa) / 1e6;
      by_d[d_cm].push_back({f, s});
      all_d.push_back(d_cm);
      all_f.push_back(f);
      all_s.push_back(s);
    }
    // Fit every realisation (not the means), so the CI reflects the scatter between grains.
    const auto ff = stats::fit_power_law_loglog(all_d, all_f);
    const auto fs = stats::fit_power_law_loglog(all_d, all_s);
    const char* fig = "Fig. 3";
    // Tolerances (ci tier, 10 grains per size): the shape scatter of F_c between random 30-vertex
    // grains is ~15%, which puts the slope's standard error near 0.03; +-0.1 is about 3 of them. The
    // stress prefactor rests on the criterion alone (with d the smallest enclosing sphere, which for
    // sphere-generated grains is the generating sphere): +-10% is for the off-axis parts of the stress.
    // Measured (reductions_strength_scaling_container.friction_plate, 30 vertices, branch lever): plate
    // friction tilts the principal axes (sigma_1 > 0), so the shear branch fails below sigma_C*: 93.5 MPa cm
    // at the particle friction 0.3 that the plates use (docs/model.md), 97.9 with frictionless plates (the
    // paper gives no plate friction). The force prefactor depends on
    // the vertex count (docs/model.md), so its tolerance is wide (+-50%) and it is reported, not trusted.
    const double slope_tol = (tier == Tier::kCi || tier == Tier::kSmoke) ? 0.1 : 0.05;
    res.statistics.push_back(compare("strength_scaling.force_exponent", fig, "slope of log F_c against log d",
                                     ff.exponent, ff.ci_exponent.lo, ff.ci_exponent.hi,
                                     published_value(pub, "strength_scaling.force_exponent"), slope_tol,
                                     "least squares over all realisations; tolerance ~3 standard errors"));
    res.statistics.push_back(compare("strength_scaling.force_prefactor_kN_per_cm", fig, "F_c / d at d = 1 cm (kN/cm)",
                                     ff.prefactor, ff.ci_prefactor.lo, ff.ci_prefactor.hi,
                                     published_value(pub, "strength_scaling.force_prefactor_kN_per_cm"),
                                     0.5 * published_value(pub, "strength_scaling.force_prefactor_kN_per_cm"),
                                     "depends on V/(h d^2), i.e. on the vertex count: a test of the grain model"));
    res.statistics.push_back(compare("strength_scaling.stress_exponent", fig, "slope of log sigma_zz_c against log d",
                                     fs.exponent, fs.ci_exponent.lo, fs.ci_exponent.hi,
                                     published_value(pub, "strength_scaling.stress_exponent"), slope_tol,
                                     "set by Eq. (4) with m = 3: -3/m"));
    res.statistics.push_back(compare("strength_scaling.stress_prefactor_MPa_cm", fig,
                                     "sigma_zz_c d at d = 1 cm (MPa cm)", fs.prefactor, fs.ci_prefactor.lo,
                                     fs.ci_prefactor.hi, published_value(pub, "strength_scaling.stress_prefactor_MPa_cm"),
                                     0.1 * published_value(pub, "strength_scaling.stress_prefactor_MPa_cm"),
                                     "criterion alone: 97 MPa cm expected from Eq. (4)"));
    // Figure 3: means and standard deviations per size, with the published lines.
    FigureData f3;
    f3.file = "fig3_strength.png";
    f3.title = "Fig. 3: critical force and stress against diameter";
    f3.xlabel = "d (cm)";
    f3.ylabel = "F_c (kN), sigma_zz_c (MPa)";
    f3.logx = f3.logy = true;
    FigureSeries mf{"F_c measured (kN)", {}, {}, {}, "points"};
    FigureSeries ms{"sigma_zz_c measured (MPa)", {}, {}, {}, "points"};
    for (const auto& [d, v] : by_d) {
      double sf = 0, ss = 0, qf = 0, qs = 0;
      for (const auto& [f, s] : v) {
        sf += f;
        ss += s;
        qf += f * f;
        qs += s * s;
      }
      const double m = static_cast<double>(v.size());
      mf.x.push_back(d);
      mf.y.push_back(sf / m);
      mf.yerr.push_back(std::sqrt(std::max(0.0, qf / m - (sf / m) * (sf / m))));
      ms.x.push_back(d);
      ms.y.push_back(ss / m);
      ms.yerr.push_back(std::sqrt(std::max(0.0, qs / m - (ss / m) * (ss / m))));
    }
    FigureSeries pf{"published F_c = 2.0 d", {}, {}, {}, "published"};
    FigureSeries ps{"published sigma_zz_c = 98.0 / d", {}, {}, {}, "published"};
    for (double d : {1.0, 10.0}) {
      pf.x.push_back(d);
      pf.y.push_back(published_value(pub, "strength_scaling.force_prefactor_kN_per_cm") * d);
      ps.x.push_back(d);
      ps.y.push_back(published_value(pub, "strength_scaling.stress_prefactor_MPa_cm") / d);
    }
    f3.series = {mf, ms, pf, ps};
    res.figures.push_back(f3);
    set_realisations(res);
    return res;
  }
};

}  // namespace

std::unique_ptr<ValidationCase> make_strength_scaling_case() { return std::make_unique<StrengthScaling>(); }

}  // namespace crush::validation
