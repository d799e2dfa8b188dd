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
#include "validation/stats/model_tests.h"

namespace crush::validation {
namespace {

// Smoke: one crush (data/scenes/single_grain_smoke.toml) to a few dozen fragments.
int realisation_count(Tier t) {
  if (t == Tier::kSmoke) return 1;
  return t == Tier::kCi ? 4 : (t == Tier::kNightly ? 20 : 90);
}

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
    std::string short_of_window;  // seeds whose plate never reached the window's end
    FigureData f5;
    f5.file = "fig5_fracture_area.png";
    f5.title = "Fig. 5: fracture surface against plate displacement";
    f5.xlabel = "u_z (cm)";
    f5.ylabel = "A (cm^2)";
    f5.logy = true;
    for (const RunRecord& r : records) {
      ++res.realisations;
      res.wall_time_s += r.wall_time_s;
      if (!realisation_failure(r).empty() || r.series.empty()) {  // a limit-stopped run is a failed one
        ++res.failed_realisations;
        continue;
      }
      FigureSeries s{"realisation " + std::to_string(r.seed), {}, {}, {}, "line"};
      for (const TimeRow& row : r.series) {
        s.x.push_back(row.u_z_m * 100.0);
        s.y.push_back(row.fracture_area_m2 * 1e4);
      }
      // The window must have been reached: a realisation that ended before u_z = 4 cm has no A there, and
      // carrying its last A across the rest of the window would fake a flat (perfectly fitted) curve.
      const double reached = s.x.empty() ? 0.0 : *std::max_element(s.x.begin(), s.x.end());
      if (reached + 1e-9 < grid.back())
        short_of_window += (short_of_window.empty() ? "" : ", ") + std::to_string(r.seed) + " (" +
                           std::to_string(reached).substr(0, 5) + " cm)";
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
      const auto own = stats::compare_exponential_linear(own_x, own_a);
      if (own.status == stats::Status::kOk) {
        ++fitted_alone;
        passing_alone += own.delta_aic > 2.0;
      }
      if (res.figures.empty() && f5.series.size() < 4) f5.series.push_back(s);
    }
    std::vector<double> gx, gy;
    for (std::size_t g = 0; g < grid.size(); ++g)
      if (used > 0) {
        gx.push_back(grid[g]);
        gy.push_back(mean_a[g] / used);
      }
    const auto ef = stats::compare_exponential_linear(gx, gy);
    {
      // Exponential against linear on the same response <A>(u_z): both least squares on A, two parameters
      // each; Delta AIC = AIC_lin - AIC_exp. Burnham & Anderson (2002): |Delta| <= 2 does not distinguish the
      // models, so reproduced above 2, not reproduced below -2, inconclusive between (the "interval" is
      // Delta -+ 2). The grid points of a step function are not independent, so Delta is optimistic in both
      // directions; the realisation count does not enter, hence no realisations-needed estimate.
      Statistic st;
      st.name = "single_grain_fracture_area.exp_vs_linear_aic";
      st.figure = "Fig. 5";
      st.statistic = "AIC(line) - AIC(exponential) of <A>(u_z) on [2.5, 4] cm, least squares on A";
      const bool ok = ef.status == stats::Status::kOk;
      st.measured = ok ? ef.delta_aic : stats::kNaN;
      st.published = 0.0;
      st.tolerance = stats::kNaN;
      st.ci95_lo = st.measured - 2.0;
      st.ci95_hi = st.measured + 2.0;
      st.band_lo = 0.0;
      st.band_hi = HUGE_VAL;
      st.band_lo_open = true;
      st.realisations = -1;
      if (used == 0) st.missing = "no realisation with a loading series";
      else if (!short_of_window.empty()) st.missing = "window [2.5, 4] cm not reached by seeds " + short_of_window;
      else if (!ok) st.missing = "fit failed (status " + stats::to_string(ef.status) + ")";
      st.note = "exponential rate c = " + std::to_string(ef.rate) + " 1/cm, RSS " + std::to_string(ef.rss_exponential) +
                " against the line's " + std::to_string(ef.rss_linear) + " (cm^4) over " + std::to_string(gx.size()) +
                " grid points of the mean of " + std::to_string(used) + " realisations; fitted one by one (as the "
                "paper's one realisation), " + std::to_string(passing_alone) + " of " + std::to_string(fitted_alone) +
                " prefer the exponential by Delta AIC > 2";
      judge(st);
      res.statistics.push_back(st);
    }
    FigureSeries mean{"mean over realisations", gx, gy, {}, "points"};
    FigureSeries fit{"exponential fit", {}, {}, {}, "published"};
    for (double u : gx) {
      fit.x.push_back(u);
      fit.y.push_back(ef.amplitude * std::exp(ef.rate * u));
    }
    f5.series.push_back(mean);
    if (ef.status == stats::Status::kOk) f5.series.push_back(fit);
    res.figures.push_back(f5);

    // --- Fragment size distributions at the snapshot heights. Every completed realisation must have every
    // snapshot height any of them has: one that was never taken makes the PSD statistics missing (the
    // pooled sample would otherwise silently lack that realisation).
    std::map<std::string, stats::CollapseSample> by_tag;
    std::vector<std::vector<std::string>> tags_of;
    std::vector<std::uint64_t> seeds;
    for (const RunRecord& r : records) {
      if (!realisation_failure(r).empty() || r.initial_diameter_m <= 0.0) continue;
      tags_of.emplace_back();
      seeds.push_back(r.seed);
      for (const Snapshot& snap : r.snapshots) {
        if (snap.tag == "final") continue;
        tags_of.back().push_back(snap.tag);
        auto& cs = by_tag[snap.tag];
        cs.h = snap.h_m * 100.0;
        for (const FragmentRecord& f : snap.fragments) {
          cs.x.push_back(f.diameter_m / r.initial_diameter_m);
          cs.w.push_back(f.volume_m3);
        }
      }
    }
    std::string psd_missing;
    for (std::size_t i = 0; i < tags_of.size(); ++i)
      for (const auto& [tag, cs] : by_tag)
        if (std::find(tags_of[i].begin(), tags_of[i].end(), tag) == tags_of[i].end())
          psd_missing += (psd_missing.empty() ? "snapshot never taken: " : ", ") + tag + " of seed " + std::to_string(seeds[i]);
    if (by_tag.empty()) psd_missing = "no snapshot in any completed realisation";
    std::vector<stats::CollapseSample> samples;
    for (auto& [tag, cs] : by_tag)
      if (cs.x.size() >= 2) samples.push_back(cs);
    std::sort(samples.begin(), samples.end(), [](const auto& a, const auto& b) { return a.h > b.h; });
    // The gamma's interval: a bootstrap of the fragments of every height (200 replicates, fixed seed), so
    // that the collapse is judged by its interval rather than by the value alone.
    stats::CollapseOptions copt;
    copt.bootstrap_replicates = 200;
    copt.bootstrap_seed = 14;
    const auto col = stats::fit_collapse_exponent(samples, copt);
    {
      Statistic st = compare("single_grain_psd.collapse_gamma", "Fig. 6",
                             "collapse exponent gamma of d/d_max rescaled by h^-gamma",
                             col.status == stats::Status::kOk ? col.gamma : stats::kNaN, col.ci_gamma.lo,
                             col.ci_gamma.hi, published_value(pub, "single_grain_psd.collapse_gamma"), 0.35,
                             "volume-weighted log-quantile spread minimised over " + std::to_string(samples.size()) +
                                 " heights (status " + stats::to_string(col.status) + ")");
      st.missing = psd_missing;
      judge(st);
      res.statistics.push_back(st);
    }
    const stats::CollapseSample none;
    const stats::CollapseSample& last = samples.empty() ? none : samples.back();
    {
      // Lilliefors: the KS distance against the log-normal fitted to the same sample, its p-value from a
      // parametric bootstrap (999 replicates, seed 14), not from Kolmogorov's distribution (too large).
      const auto lf = stats::lilliefors_lognormal_weighted(last.x, last.w, 999, 14);
      Statistic st;
      st.name = "single_grain_psd.lognormal_ks_p";
      st.figure = "Fig. 6";
      st.statistic = "Lilliefors (parametric bootstrap) p-value of the log-normal fit of d/d_max at the lowest height";
      st.measured = lf.status == stats::Status::kOk ? lf.p_value : stats::kNaN;
      st.published = 0.05;
      st.tolerance = stats::kNaN;
      st.ci95_lo = st.ci95_hi = stats::kNaN;  // a p-value has no interval
      st.band_lo = 0.05;
      st.band_hi = 1.0;
      st.band_lo_open = true;
      st.missing = psd_missing.empty() && lf.status != stats::Status::kOk
                       ? "log-normal fit or bootstrap failed (status " + stats::to_string(lf.status) + ")"
                       : psd_missing;
      st.note = "reproduced (log-normal not rejected, as the paper finds) when p > 0.05; n = " +
                std::to_string(last.x.size()) + " fragments at h = " + std::to_string(last.h) +
                " cm; volume-weighted KS distance " + std::to_string(lf.statistic) + " against the volume-weighted fit, "
                "null from " + std::to_string(lf.replicates) +
                " log-normal samples refitted (weights kept with their ranks), GSL mt19937 seed 14";
      judge(st);
      res.statistics.push_back(st);
    }
    {
      stats::VuongResult v;
      if (last.x.size() >= 2) {
        const double xmin = *std::min_element(last.x.begin(), last.x.end());
        const double xmax = *std::max_element(last.x.begin(), last.x.end());
        v = stats::compare_lognormal_power_law(last.x, xmin, xmax);
      }
      // z is asymptotically N(0, 1) under "both equally close": z -+ 1.96 is its 95% interval, so the
      // log-normal is preferred significantly (reproduced) when z > 1.96, the power law when z < -1.96.
      Statistic sv;
      sv.name = "single_grain_psd.vuong_z";
      sv.figure = "Fig. 6";
      sv.statistic = "Vuong z, log-normal against power law, at the lowest height";
      sv.measured = v.status == stats::Status::kOk ? v.normalized_ratio : stats::kNaN;
      sv.published = 0.0;
      sv.tolerance = stats::kNaN;
      const double zq = stats::normal_two_sided_quantile(0.95);
      sv.ci95_lo = sv.measured - zq;
      sv.ci95_hi = sv.measured + zq;
      sv.band_lo = 0.0;
      sv.band_hi = HUGE_VAL;
      sv.band_lo_open = true;
      sv.realisations = -1;
      sv.missing = psd_missing.empty() && v.status != stats::Status::kOk
                       ? "Vuong test failed (status " + stats::to_string(v.status) + ")"
                       : psd_missing;
      sv.note = "reproduced when z - 1.96 > 0 (log-normal significantly preferred); two-sided p-value " +
                std::to_string(v.p_value) + ", " + std::to_string(v.n) + " fragments";
      judge(sv);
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
    set_realisations(res);
    return res;
  }
};

}  // namespace

std::unique_ptr<ValidationCase> make_single_grain_case() { return std::make_unique<SingleGrain>(); }

}  // namespace crush::validation
