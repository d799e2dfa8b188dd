// Single-grain crushing (Figs. 5 and 6): grains of the paper's ellipsoid crushed from the same h0 at a
// constant displacement rate. From the same realisations:
//  - single_grain_fracture_area (Fig. 5): the fracture surface A(u_z) grows exponentially on
//    u_z in [2.5, 4] cm. Statistic: R^2 of ln <A> linear in u_z on that range (1 = a perfect exponential),
//    <A> the mean over realisations on a common u_z grid.
//  - single_grain_psd (Fig. 6): fragment sizes d/d_max (d_max: the initial grain's circumscribed
//    diameter, fixed, so the distributions can shift with h) weighted by volume at each snapshot height.
//    Statistics: the collapse exponent gamma of x h^-gamma (published 0.7), the Kolmogorov-Smirnov
//    p-value of a log-normal fit at the last height (accepted above 0.05), and Vuong's z of log-normal
//    against a power law there (log-normal preferred when z > 0).
#include <algorithm>
#include <cmath>
#include <map>

#include "validation/cases/case.h"
#include "validation/stats/data_collapse.h"
#include "validation/stats/linear_fit.h"
#include "validation/stats/lognormal.h"
#include "validation/stats/goodness_of_fit.h"
#include "validation/stats/model_comparison.h"

namespace crush::validation {
namespace {

int realisation_count(Tier t) { return t == Tier::kCi ? 4 : (t == Tier::kNightly ? 20 : 90); }

class SingleGrain final : public ValidationCase {
 public:
  std::string name() const override { return "single_grain"; }
  std::vector<std::string> scenes() const override { return {"single_grain"}; }

  std::vector<Scene> realisations(Tier tier, const TierScenes& scenes) const override {
    std::vector<Scene> out;
    for (int i = 0; i < realisation_count(tier); ++i) {
      Scene s = scene_named(scenes, "single_grain");
      s.seed = 2000 + static_cast<std::uint64_t>(i);
      s.stop.first_break = false;
      out.push_back(s);
    }
    return out;
  }

  CaseResult evaluate(Tier, const std::vector<RunRecord>& records, const Published& pub) const override {
    CaseResult res;
    res.name = name();
    // --- Fracture area against displacement (cm, cm^2), mean over realisations on a grid.
    const double lo = published_value(pub, "single_grain_fracture_area.u_z_min_cm");
    const double hi = published_value(pub, "single_grain_fracture_area.u_z_max_cm");
    std::vector<double> grid;
    for (double u = lo; u <= hi + 1e-9; u += 0.05) grid.push_back(u);
    std::vector<double> mean_a(grid.size(), 0.0);
    int used = 0;
    int fitted_alone = 0, passing_alone = 0;
    FigureData f5;
    f5.file = "fig5_fracture_area.png";
    f5.title = "Fig. 5: fracture surface against plate displacement";
    f5.xlabel = "u_z (cm)";
    f5.ylabel = "A (cm^2)";
    f5.logy = true;
    for (const RunRecord& r : records) {
      ++res.realisations;
      res.wall_time_s += r.wall_time_s;
      if (!r.ok || r.series.empty()) {
        ++res.failed_realisations;
        continue;
      }
      FigureSeries s{"realisation " + std::to_string(r.seed), {}, {}, {}, "line"};
      for (const TimeRow& row : r.series) {
        s.x.push_back(row.u_z_m * 100.0);
        s.y.push_back(row.fracture_area_m2 * 1e4);
      }
      // A(u) is a step function: take the last row at or before each grid point.
      std::size_t k = 0;
      std::vector<double> own_x, own_a;
      for (std::size_t g = 0; g < grid.size(); ++g) {
        while (k + 1 < s.x.size() && s.x[k + 1] <= grid[g]) ++k;
        mean_a[g] += s.y[k];
        if (s.y[k] > 0.0) {
          own_x.push_back(grid[g]);
          own_a.push_back(s.y[k]);
        }
      }
      ++used;
      // The paper fits one realisation (Fig. 5 inset): how many of ours would pass on their own.
      const auto own_e = stats::fit_exponential(own_x, own_a);
      const auto own_l = stats::fit_line(own_x, own_a);
      if (std::isfinite(own_e.r_squared)) {
        ++fitted_alone;
        passing_alone += own_e.r_squared >= 0.8 && own_e.r_squared >= own_l.r_squared;
      }
      if (res.figures.empty() && f5.series.size() < 4) f5.series.push_back(s);
    }
    std::vector<double> gx, gy;
    for (std::size_t g = 0; g < grid.size(); ++g)
      if (used > 0 && mean_a[g] > 0.0) {
        gx.push_back(grid[g]);
        gy.push_back(mean_a[g] / used);
      }
    const auto ef = stats::fit_exponential(gx, gy);
    const auto lf = stats::fit_line(gx, gy);
    {
      Statistic st;
      st.name = "single_grain_fracture_area.exponential_r2";
      st.figure = "Fig. 5";
      st.statistic = "R^2 of ln <A> linear in u_z on [2.5, 4] cm (exponential growth)";
      st.measured = ef.r_squared;
      st.published = 1.0;
      st.tolerance = 0.2;  // ci: 4 realisations, A is a step function of few large jumps at these u_z
      st.ci95_lo = st.ci95_hi = stats::kNaN;  // R^2 has no interval here; the rate's is in the note
      st.pass = std::isfinite(ef.r_squared) && ef.r_squared >= 1.0 - st.tolerance && ef.r_squared >= lf.r_squared;
      st.note = "passes when R^2 >= 0.8 and the exponential fits at least as well as a straight line (linear R^2 = " +
                std::to_string(lf.r_squared) + "); growth rate c = " + std::to_string(ef.rate) +
                " 1/cm, 95% [" + std::to_string(ef.ci_rate.lo) + ", " + std::to_string(ef.ci_rate.hi) + "]; " +
                std::to_string(gx.size()) + " grid points with A > 0; fitted one by one (as the paper's one realisation), " +
                std::to_string(passing_alone) + " of " + std::to_string(fitted_alone) + " realisations pass";
      res.statistics.push_back(st);
    }
    FigureSeries mean{"mean over realisations", gx, gy, {}, "points"};
    FigureSeries fit{"exponential fit", {}, {}, {}, "published"};
    for (double u : gx) {
      fit.x.push_back(u);
      fit.y.push_back(ef.amplitude * std::exp(ef.rate * u));
    }
    f5.series.push_back(mean);
    if (std::isfinite(ef.rate)) f5.series.push_back(fit);
    res.figures.push_back(f5);

    // --- Fragment size distributions at the snapshot heights.
    std::map<std::string, stats::CollapseSample> by_tag;
    for (const RunRecord& r : records) {
      if (!r.ok || r.initial_diameter_m <= 0.0) continue;
      for (const Snapshot& snap : r.snapshots) {
        if (snap.tag == "final") continue;
        auto& cs = by_tag[snap.tag];
        cs.h = snap.h_m * 100.0;
        for (const FragmentRecord& f : snap.fragments) {
          cs.x.push_back(f.diameter_m / r.initial_diameter_m);
          cs.w.push_back(f.volume_m3);
        }
      }
    }
    std::vector<stats::CollapseSample> samples;
    for (auto& [tag, cs] : by_tag)
      if (cs.x.size() >= 2) samples.push_back(cs);
    std::sort(samples.begin(), samples.end(), [](const auto& a, const auto& b) { return a.h > b.h; });
    const auto col = stats::fit_collapse_exponent(samples);
    res.statistics.push_back(compare("single_grain_psd.collapse_gamma", "Fig. 6",
                                     "collapse exponent gamma of d/d_max rescaled by h^-gamma", col.gamma,
                                     col.ci_gamma.lo, col.ci_gamma.hi,
                                     published_value(pub, "single_grain_psd.collapse_gamma"), 0.35,
                                     "volume-weighted log-quantile spread minimised over " +
                                         std::to_string(samples.size()) +
                                         " heights; ci tier: few realisations and heights down to 1 cm only, "
                                         "so +-0.35 (half the value)"));
    if (!samples.empty()) {
      const stats::CollapseSample& last = samples.back();
      const auto ln = stats::fit_lognormal_weighted(last.x, last.w);
      // Volume-weighted ECDF against the volume-weighted log-normal fit (Kish's effective size for the p-value).
      const auto ks = stats::ks_test_weighted(last.x, last.w, [&](double x) { return stats::lognormal_cdf(x, ln.mu, ln.sigma); });
      Statistic st;
      st.name = "single_grain_psd.lognormal_ks_p";
      st.figure = "Fig. 6";
      st.statistic = "KS p-value of the log-normal fit of d/d_max at the lowest height";
      st.measured = ks.p_value;
      st.published = 0.05;
      st.tolerance = 0.0;
      st.ci95_lo = st.ci95_hi = stats::kNaN;  // a p-value has no interval
      st.pass = std::isfinite(ks.p_value) && ks.p_value > 0.05;
      st.note = "accepted (as the paper finds) when p > 0.05; n = " + std::to_string(last.x.size()) +
                " fragments at h = " + std::to_string(last.h) + " cm (effective n " + std::to_string(ks.effective_n) +
                "), volume-weighted KS against the volume-weighted fit";
      res.statistics.push_back(st);
      const double xmin = *std::min_element(last.x.begin(), last.x.end());
      const double xmax = *std::max_element(last.x.begin(), last.x.end());
      const auto v = stats::compare_lognormal_power_law(last.x, xmin, xmax);
      Statistic sv;
      sv.name = "single_grain_psd.vuong_z";
      sv.figure = "Fig. 6";
      sv.statistic = "Vuong z, log-normal against power law, at the lowest height";
      sv.measured = v.normalized_ratio;
      sv.published = 0.0;
      sv.tolerance = 0.0;
      sv.ci95_lo = sv.ci95_hi = stats::kNaN;  // z is one number per sample; its p-value is in the note
      sv.pass = std::isfinite(v.normalized_ratio) && v.normalized_ratio > 0.0;
      sv.note = "log-normal preferred when z > 0 (two-sided p-value " + std::to_string(v.p_value) + ")";
      res.statistics.push_back(sv);
    }
    FigureData f6;
    f6.file = "fig6_psd.png";
    f6.title = "Fig. 6: cumulative volume fraction of d/d_max at plate heights h";
    f6.xlabel = "d / d_max";
    f6.ylabel = "cumulative volume fraction";
    for (const auto& cs : samples) {
      std::vector<std::size_t> idx(cs.x.size());
      for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
      std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return cs.x[a] < cs.x[b]; });
      double total = 0.0;
      for (double w : cs.w) total += w;
      FigureSeries s{"h = " + std::to_string(cs.h).substr(0, 4) + " cm", {}, {}, {}, "line"};
      double acc = 0.0;
      for (std::size_t i : idx) {
        acc += cs.w[i];
        s.x.push_back(cs.x[i]);
        s.y.push_back(acc / total);
      }
      f6.series.push_back(s);
    }
    res.figures.push_back(f6);
    return res;
  }
};

}  // namespace

std::unique_ptr<ValidationCase> make_single_grain_case() { return std::make_unique<SingleGrain>(); }

}  // namespace crush::validation
