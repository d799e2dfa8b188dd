// The confined packed bed (Sec. III B, Figs. 8-12): grains deposited in the cylinder, then a force ramp on
// the top plate; fragment and contact snapshots at the loads of the paper's figures. One case,
// `packed_bed`, runs the realisations once and reports the statistics of five groups from them (running
// each group on its own realisations would cost five times as much for the same numbers):
//  - packed_bed_psd (Fig. 11): alpha of n(d) ~ d^-alpha for d > 0.2 d_max at the final load, by the
//    paper's least-squares slope on log bins (published 2.45) and by the truncated Clauset MLE; alpha
//    rising with the load; the approach to a steady distribution (KS distance between successive loads).
//  - packed_bed_coordination (Fig. 12): <z>(d/d_max) ~ a exp(c d/d_max) on [0.3, 1]; c at the final load
//    (2.1) and the slope of c against F (the published c(F) are on a line of 0.0229 / kN).
//  - packed_bed_anisotropy (Fig. 10): <f_n>*(phi) for all grain contacts (N1) and for grains of fewer
//    than 4 generations (N2). The paper gives shapes, not numbers, so the comparable content is the
//    second-order coefficient a_n of f_n = f0 [1 + a_n P2(cos phi)] and the paper's qualitative findings:
//    vertical (a_n > 0) at small loads, N1 less vertical at the end, N2 still vertical and more so than N1.
//  - packed_bed_force_chains (Fig. 9): the fraction of realisations whose strong network of grains of
//    fewer than 4 generations spans bottom to top plate, at each load of Fig. 9 (published: yes at 30, 54,
//    78 kN, no at 102 kN).
//  - packed_bed_mechanics (Fig. 8): load at the first fracture as a fraction of the final load (18 / 102),
//    strain at the first fracture (2.6 cm / 30.4 cm) and final strain (0.25).
//
// Loads. The reduced scenes end at another load (packed_bed_ci: 20 kN in a 7 cm cylinder). The case takes
// snapshots at the paper's loads scaled by stop.force_N / 102 kN and compares each with the paper's load
// of the same fraction of the final load; figures label that "paper-equivalent load". This is a choice:
// the CI scene scaled its final load with the cross-section, so equal fractions are roughly equal axial
// stresses, but a smaller bed also has fewer grains per column.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "validation/cases/case.h"
#include "validation/packed_bed_stats.h"
#include "validation/stats/descriptive.h"
#include "validation/stats/goodness_of_fit.h"

namespace crush::validation {
namespace {

namespace pb = packed_bed;

// Snapshot loads of the paper (kN): Figs. 9 and 10 at 30, 54, 78, 102; Fig. 12 at 54, 66, 78, 90, 102;
// Fig. 11 at "different plate loads" (all six used here).
constexpr int kSlots = 6;
constexpr double kPaperLoadsKN[kSlots] = {30.0, 54.0, 66.0, 78.0, 90.0, 102.0};
constexpr int kFinalSlot = kSlots - 1;
constexpr double kPaperFinalLoadKN = 102.0;  // also packed_bed_psd.final_load_kN (Fig. 7(b), Fig. 11)
// A snapshot belongs to a paper load when its load fraction is within this of the paper's fraction
// (snapshots are taken at the exact scaled loads, so only rounding in the ramp separates them). Ratio.
constexpr double kSlotTolerance = 0.02;
constexpr std::uint64_t kSeedBase = 3000;
// The force-chain statistics pass when the fraction of spanning realisations is within this of the
// published 1 (spans) or 0 (does not): the majority of realisations agrees with the paper. Probability.
constexpr double kMajority = 0.5;

// The smoke tier does not run the bed (reported as not run).
int realisation_count(Tier t) {
  if (t == Tier::kSmoke) return 0;
  return t == Tier::kCi ? 2 : (t == Tier::kNightly ? 5 : 10);
}

// Tolerances per tier and their reasons (stated again in each statistic's note).
struct Tolerances {
  double alpha;            // absolute, on alpha
  double c_final;          // absolute, on c at the final load
  double c_slope_rel;      // relative, on dc/dF
  double r2;               // the exponential's R^2 must be >= 1 - r2
  double ff_load_fraction; // absolute, on F_first / F_final
  double ff_strain;        // absolute, on u_z(first fracture) / h0
  double final_strain;     // absolute
  double ff_kN;            // absolute, on the first-fracture load in kN
  double per_grain_rel;    // relative, on fragments per initial grain
};
Tolerances tolerances(Tier t) {
  switch (t) {
    // CI: 2 realisations of 40 grains ending at 30 kN, a few hundred fragments in the tail: the checks
    // are that a power law of about the right exponent and an exponential <z> emerge at all.
    case Tier::kCi: return {0.75, 1.05, 1.0, 0.2, 0.10, 0.05, 0.12, 3.6, 0.2};
    case Tier::kNightly: return {0.4, 0.6, 0.5, 0.1, 0.07, 0.035, 0.08, 3.6, 0.2};
    // Full: the paper's scale and ensemble (10 realisations). alpha: the paper's 2.45 lies 0.05 from the
    // established 2.5 and the binning is not given; +-0.2 is 2-4 standard errors of the slope over 8 bins.
    case Tier::kFull: return {0.2, 0.3, 0.25, 0.05, 0.05, 0.025, 0.05, 3.6, 0.2};
    case Tier::kSmoke: break;  // the bed is not run at this tier
  }
  return {0.75, 1.05, 1.0, 0.2, 0.10, 0.05, 0.12, 3.6, 0.2};
}

std::string num(double v, int digits = 4) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

std::string load_key(double kn) { return std::to_string(static_cast<int>(std::lround(kn))) + "kN"; }

// A statistic judged against a band [lo, hi] (edges may be infinite, i.e. one-sided, and open) instead of
// published -+ tolerance; `observation` shows it outside the pass count.
struct Band {
  double lo, hi;
  bool lo_open = false, hi_open = false;
};
constexpr double kInf = HUGE_VAL;
Statistic banded(const std::string& name, const std::string& figure, const std::string& what, double measured,
                 stats::Interval ci, Band band, const std::string& note, double published = 0.0,
                 double tolerance = 0.0, bool observation = false) {
  Statistic s;
  s.name = name;
  s.figure = figure;
  s.statistic = what;
  s.measured = measured;
  s.published = published;
  s.tolerance = tolerance;
  s.ci95_lo = ci.lo;
  s.ci95_hi = ci.hi;
  s.band_lo = band.lo;
  s.band_hi = band.hi;
  s.band_lo_open = band.lo_open;
  s.band_hi_open = band.hi_open;
  s.observation = observation;
  s.note = note;
  judge(s);
  return s;
}

// Wilson score interval of a proportion k / n at 95% (z = 1.96).
stats::Interval wilson(int k, int n) {
  if (n <= 0) return {};
  const double z = stats::normal_two_sided_quantile(0.95);
  const double p = static_cast<double>(k) / n, m = static_cast<double>(n);
  const double centre = (p + z * z / (2.0 * m)) / (1.0 + z * z / m);
  const double half = z * std::sqrt(p * (1.0 - p) / m + z * z / (4.0 * m * m)) / (1.0 + z * z / m);
  return {centre - half, centre + half};
}

struct SlotSnap {
  std::size_t record;
  const Snapshot* snap;
};

class PackedBed final : public ValidationCase {
 public:
  std::string name() const override { return "packed_bed"; }
  std::vector<std::string> scenes() const override { return {"packed_bed"}; }

  std::vector<Scene> realisations(Tier tier, const TierScenes& scenes) const override {
    std::vector<Scene> out;
    for (int i = 0; i < realisation_count(tier); ++i) {
      const Scene& base = scene_named(scenes, "packed_bed");
      Scene s = base;
      s.seed = kSeedBase + static_cast<std::uint64_t>(i);
      s.name = base.name + "_" + std::to_string(i);
      const double f_end = s.stop.force_N > 0.0 ? s.stop.force_N : kPaperFinalLoadKN * 1e3;
      s.output.snapshot_force_N.clear();
      for (double kn : kPaperLoadsKN) s.output.snapshot_force_N.push_back(kn / kPaperFinalLoadKN * f_end);
      s.output.snapshot_h_m.clear();
      out.push_back(s);
    }
    return out;
  }

  CaseResult evaluate(Tier tier, const std::vector<RunRecord>& records, const Published& pub) const override {
    CaseResult res;
    res.name = name();
    const Tolerances tol = tolerances(tier);
    // Mechanics per record, and the reference (final) load: the largest final load of the records that
    // stopped at their stop force (the others ended early and say nothing about where the end is).
    std::vector<pb::Mechanics> mech(records.size());
    std::vector<bool> usable(records.size(), false);
    double f_ref = 0.0;
    bool from_stop = false;
    for (std::size_t i = 0; i < records.size(); ++i) {
      const RunRecord& r = records[i];
      ++res.realisations;
      res.wall_time_s += r.wall_time_s;
      if (!realisation_failure(r).empty()) {  // not ok, or stopped by a limit instead of the scene's stop
        ++res.failed_realisations;
        continue;
      }
      usable[i] = true;
      mech[i] = pb::mechanics(r);
      if (mech[i].status == stats::Status::kOk && r.status == "stop_force") {
        f_ref = std::max(f_ref, mech[i].final_load_N);
        from_stop = true;
      }
    }
    if (!from_stop)
      for (std::size_t i = 0; i < records.size(); ++i)
        if (usable[i] && mech[i].status == stats::Status::kOk) f_ref = std::max(f_ref, mech[i].final_load_N);
    std::vector<std::vector<SlotSnap>> slots(kSlots);
    if (f_ref > 0.0)
      for (std::size_t i = 0; i < records.size(); ++i) {
        if (!usable[i]) continue;
        for (const Snapshot& s : records[i].snapshots) {
          if (s.tag == "final") continue;
          const double frac = s.load_N / f_ref;
          for (int k = 0; k < kSlots; ++k)
            if (std::fabs(frac - kPaperLoadsKN[k] / kPaperFinalLoadKN) <= kSlotTolerance) {
              slots[static_cast<std::size_t>(k)].push_back({i, &s});
              break;
            }
        }
      }
    const std::string load_note = "loads compared at equal fractions of the final load (F_final = " + num(f_ref / 1e3) +
                 " kN here, 102 kN in the paper" + (from_stop ? "" : "; no record reached its stop force") + ")";
    psd(tol, slots, pub, load_note, res);
    coordination(tol, slots, pub, load_note, res);
    anisotropy(slots, res);
    force_chains(slots, pub, load_note, res);
    mechanics(tol, records, usable, mech, f_ref, pub, res);
    set_realisations(res);
    return res;
  }

 private:
  static std::vector<pb::NormalisedSizes> pooled_sizes(const std::vector<std::vector<SlotSnap>>& slots) {
    std::vector<pb::NormalisedSizes> out(kSlots);
    for (int k = 0; k < kSlots; ++k) {
      std::vector<pb::NormalisedSizes> parts;
      for (const SlotSnap& ss : slots[static_cast<std::size_t>(k)]) parts.push_back(pb::normalised_sizes(*ss.snap));
      out[static_cast<std::size_t>(k)] = pb::pool(parts);
    }
    return out;
  }

  void psd(const Tolerances& tol, const std::vector<std::vector<SlotSnap>>& slots, const Published& pub,
           const std::string& load_note, CaseResult& res) const {
    const char* fig = "Fig. 11";
    const std::vector<pb::NormalisedSizes> sizes = pooled_sizes(slots);
    pb::PsdOptions opt;
    const double cut = published_value(pub, "packed_bed_psd.d_over_dmax_min");
    if (std::isfinite(cut)) opt.x_min = cut;
    std::vector<pb::PsdExponent> fits(kSlots);
    for (int k = 0; k < kSlots; ++k)
      if (sizes[static_cast<std::size_t>(k)].status == stats::Status::kOk)
        fits[static_cast<std::size_t>(k)] = pb::psd_exponent(sizes[static_cast<std::size_t>(k)].x, opt);
    const pb::PsdExponent& fin = fits[kFinalSlot];
    const double alpha_pub = published_value(pub, "packed_bed_psd.alpha");
    const std::string base = std::to_string(slots[kFinalSlot].size()) + " realisations, " +
                             std::to_string(fin.n_tail) + " of " + std::to_string(fin.n_total) +
                             " fragments in [" + num(opt.x_min) + ", 1] d_max; " + load_note;
    res.statistics.push_back(compare(
        "packed_bed_psd.alpha", fig, "-slope of log n(d) on log d, log bins, d > 0.2 d_max, final load",
        fin.status == stats::Status::kOk ? fin.lsq.alpha : stats::kNaN, fin.lsq.ci_alpha.lo, fin.lsq.ci_alpha.hi,
        alpha_pub, tol.alpha,
        "the paper's method (" + std::to_string(opt.bins) + " log bins, " + std::to_string(fin.lsq.bins_used) +
            " non-empty, status " + stats::to_string(fin.status) + "); " + base +
            "; tolerance: ci +-0.75 (few hundred fragments, bed not in the steady state), nightly +-0.4, "
            "full +-0.2 (2-4 slope standard errors; the paper's binning is not given)"));
    res.statistics.push_back(compare(
        "packed_bed_psd.alpha_mle", fig, "Clauset MLE of alpha, power law truncated to [0.2, 1] d_max, final load",
        fin.mle.status == stats::Status::kOk ? fin.mle.alpha : stats::kNaN, fin.mle.ci_alpha.lo,
        fin.mle.ci_alpha.hi, alpha_pub, tol.alpha,
        "a second estimator of the same exponent (status " + stats::to_string(fin.mle.status) + ", KS distance " +
            num(fin.mle.ks_distance) + "); the paper used least squares; same tolerance as alpha"));
    // alpha rising with the load: "The slopes of the line fittings ... are increasing as the system evolves."
    int first = -1;
    for (int k = 0; k < kFinalSlot; ++k)
      if (fits[static_cast<std::size_t>(k)].status == stats::Status::kOk) {
        first = k;
        break;
      }
    {
      double d = stats::kNaN, se = stats::kNaN;
      if (first >= 0 && fin.status == stats::Status::kOk) {
        const auto& f0 = fits[static_cast<std::size_t>(first)].lsq;
        d = fin.lsq.alpha - f0.alpha;
        se = std::hypot(fin.lsq.se_alpha, f0.se_alpha);
      }
      const double z = stats::normal_two_sided_quantile(0.95);
      res.statistics.push_back(banded(
          "packed_bed_psd.alpha_increase", fig, "alpha at the final load minus alpha at the earliest fitted load", d,
          {d - z * se, d + z * se}, Band{0.0, kInf, true},
          "reproduced when the whole interval is above 0: alpha grows with the load, as the paper finds (no "
          "number given); earliest fitted load: " +
              (first >= 0 ? num(kPaperLoadsKN[first]) + " kN (paper-equivalent)" : std::string("none")) +
              "; ci95 treats the two fits as independent"));
    }
    // Steady state: the distribution changes less over the last load step than over an equal step earlier.
    // The paper's loads are 30, 54, 66, 78, 90, 102 kN: 30 -> 54 is twice as long as the others, so the
    // comparison is 54 -> 66 against 90 -> 102 (both 12 kN, paper-equivalent). Both loads of each pair must be
    // there; a missing one makes the statistic missing, not a comparison of other steps.
    {
      const int a0 = 1, a1 = 2, b0 = kFinalSlot - 1, b1 = kFinalSlot;  // 54 -> 66, 90 -> 102
      std::string missing;
      for (int k : {a0, a1, b0, b1})
        if (sizes[static_cast<std::size_t>(k)].status != stats::Status::kOk)
          missing += (missing.empty() ? "no fragment sizes at " : ", ") + num(kPaperLoadsKN[k]) + " kN eq.";
      double d_first = stats::kNaN, d_last = stats::kNaN, half = stats::kNaN;
      std::string seq;
      if (missing.empty()) {
        const auto& S = sizes;
        const stats::KsResult k1 = stats::ks_two_sample(S[a0].x, S[a0].volume_m3, S[a1].x, S[a1].volume_m3);
        const stats::KsResult k2 = stats::ks_two_sample(S[b0].x, S[b0].volume_m3, S[b1].x, S[b1].volume_m3);
        if (k1.status != stats::Status::kOk || k2.status != stats::Status::kOk) {
          missing = "KS distance failed (" + stats::to_string(k1.status) + ", " + stats::to_string(k2.status) + ")";
        } else {
          d_first = k1.statistic;
          d_last = k2.statistic;
          // Sampling scale of each distance: the 5% critical value 1.358 / sqrt(n_eff) of the two-sample KS
          // distance (n_eff = n1 n2 / (n1 + n2) with Kish sizes), combined as independent.
          const double c1 = 1.358 / std::sqrt(k1.effective_n), c2 = 1.358 / std::sqrt(k2.effective_n);
          half = std::hypot(c1, c2);
          seq = "D(54->66) = " + num(d_first, 3) + " (n_eff " + num(k1.effective_n, 3) + "), D(90->102) = " +
                num(d_last, 3) + " (n_eff " + num(k2.effective_n, 3) + ")";
        }
      }
      const double diff = d_last - d_first;
      Statistic st = banded(
          "packed_bed_psd.steady_state_ks", fig,
          "KS distance over the last 12 kN step minus that over the first 12 kN step (90->102 minus 54->66 kN eq.)",
          diff, {diff - half, diff + half}, Band{-kInf, 0.0, false, true},
          "a converging distribution (Fig. 11(a)) changes less over the last step: reproduced when the whole "
          "interval is below 0; interval: -+ the combined 5% critical values of the two KS distances; " + seq,
          0.0, stats::kNaN);
      st.missing = missing;
      judge(st);
      res.statistics.push_back(st);
    }
    // Figures: Fig. 11(b) densities, Fig. 11(a) cumulative volume fractions.
    FigureData fb;
    fb.file = "fig11_psd_density.png";
    fb.title = "Fig. 11(b): fragment size density at paper-equivalent loads";
    fb.xlabel = "d / d_max";
    fb.ylabel = "n(d / d_max)";
    fb.logx = fb.logy = true;
    FigureData fa;
    fa.file = "fig11_psd_cvf.png";
    fa.title = "Fig. 11(a): cumulative volume fraction at paper-equivalent loads";
    fa.xlabel = "d / d_max";
    fa.ylabel = "cumulative volume fraction";
    fa.logx = true;
    for (int k = 0; k < kSlots; ++k) {
      const pb::NormalisedSizes& s = sizes[static_cast<std::size_t>(k)];
      if (s.status != stats::Status::kOk || s.x.empty()) continue;
      const std::string label = "F = " + num(kPaperLoadsKN[k]) + " kN eq.";
      const double lo = *std::min_element(s.x.begin(), s.x.end());
      if (lo > 0.0 && lo < 1.0) {
        const stats::LogBinnedDensity dens = stats::log_binned_density(s.x, lo, 1.0, 20);
        if (dens.status == stats::Status::kOk) fb.series.push_back({label, dens.centre, dens.density, {}, "points"});
      }
      const stats::WeightedEcdf cvf = stats::weighted_ecdf(s.x, s.volume_m3);
      if (cvf.status == stats::Status::kOk) fa.series.push_back({label, cvf.x, cvf.cdf, {}, "line"});
    }
    if (fin.status == stats::Status::kOk) {
      FigureSeries fit{"least-squares fit, alpha = " + num(fin.lsq.alpha, 3), {}, {}, {}, "line"};
      FigureSeries pl{"published slope -" + num(alpha_pub, 3) + " (anchored to the fit at " + num(opt.x_min) + ")",
                      {}, {}, {}, "published"};
      const double y0 = std::exp(fin.lsq.line.intercept + fin.lsq.line.slope * std::log(opt.x_min));
      for (double x : {opt.x_min, 1.0}) {
        fit.x.push_back(x);
        fit.y.push_back(std::exp(fin.lsq.line.intercept + fin.lsq.line.slope * std::log(x)));
        pl.x.push_back(x);
        pl.y.push_back(y0 * std::pow(x / opt.x_min, -alpha_pub));
      }
      fb.series.push_back(fit);
      if (std::isfinite(alpha_pub)) fb.series.push_back(pl);
    }
    res.figures.push_back(fb);
    res.figures.push_back(fa);
  }

  void coordination(const Tolerances& tol, const std::vector<std::vector<SlotSnap>>& slots, const Published& pub,
                    const std::string& load_note, CaseResult& res) const {
    const char* fig = "Fig. 12";
    const std::vector<pb::NormalisedSizes> sizes = pooled_sizes(slots);
    std::vector<pb::CoordinationProfile> prof(kSlots);
    for (int k = 0; k < kSlots; ++k)
      if (sizes[static_cast<std::size_t>(k)].status == stats::Status::kOk)
        prof[static_cast<std::size_t>(k)] = pb::coordination_profile(sizes[static_cast<std::size_t>(k)]);
    // c against F over the loads with a published c.
    std::vector<double> f_meas, c_meas, c_se, f_pub, c_pub;
    for (int k = 0; k < kSlots; ++k) {
      const double cp = published_value(pub, "packed_bed_coordination.by_load.c_" + load_key(kPaperLoadsKN[k]));
      if (!std::isfinite(cp)) continue;
      f_pub.push_back(kPaperLoadsKN[k]);
      c_pub.push_back(cp);
      const auto& p = prof[static_cast<std::size_t>(k)];
      if (p.status == stats::Status::kOk) {
        f_meas.push_back(kPaperLoadsKN[k]);
        c_meas.push_back(p.fit.rate);
        c_se.push_back(p.fit.se_rate);
      }
    }
    const pb::CoordinationProfile& fin = prof[kFinalSlot];
    const double c_fin_pub = published_value(pub, "packed_bed_coordination.by_load.c_" + load_key(kPaperFinalLoadKN));
    std::string bins;
    for (std::size_t b = 0; b < fin.centre.size(); ++b)
      bins += (bins.empty() ? "" : ", ") + num(fin.centre[b], 2) + ":" + num(fin.mean_z[b], 3) + "(" +
              std::to_string(fin.count[b]) + ")";
    res.statistics.push_back(compare(
        "packed_bed_coordination.c_final", fig, "c of <z> = a exp(c d/d_max) on [0.3, 1] d_max, final load",
        fin.status == stats::Status::kOk ? fin.fit.rate : stats::kNaN, fin.fit.ci_rate.lo, fin.fit.ci_rate.hi,
        c_fin_pub, tol.c_final,
        "least squares on ln <z> of 0.1-wide bins (>= 3 fragments) centred in [0.3, 1]; <z> from the solver's "
        "coordination (walls counted); bins centre:<z>(n) = [" + bins + "]; status " + stats::to_string(fin.status) +
            "; " + load_note +
            "; tolerance ci +-1.05 (half the value: 2 small beds), nightly +-0.6, full +-0.3 (the paper's c are on a "
            "0.275 grid)"));
    const stats::LineFit lm = pb::coordination_rate_against_load(f_meas, c_meas);
    const stats::LineFit lp = pb::coordination_rate_against_load(f_pub, c_pub);
    res.statistics.push_back(compare(
        "packed_bed_coordination.c_slope_per_kN", fig, "slope of c against the (paper-equivalent) load F, 1/kN",
        lm.status == stats::Status::kOk ? lm.slope : stats::kNaN, lm.ci_slope.lo, lm.ci_slope.hi,
        lp.status == stats::Status::kOk ? lp.slope : stats::kNaN,
        lp.status == stats::Status::kOk ? tol.c_slope_rel * std::fabs(lp.slope) : stats::kNaN,
        "least squares over " + std::to_string(f_meas.size()) +
            " loads with a fitted c; published slope from the paper's five c(F) (line, R^2 = " + num(lp.r_squared) +
            "); tolerance relative: ci 100% (c must rise, at most at twice the rate), nightly 50%, full 25%"));
    {
      Statistic st = banded(
          "packed_bed_coordination.exponential_r2", fig, "R^2 of ln <z> linear in d/d_max on [0.3, 1], final load",
          fin.status == stats::Status::kOk ? fin.fit.r_squared : stats::kNaN, stats::Interval{},
          Band{1.0 - tol.r2, 1.0},
          "the paper: 'the graphs can be fitted by exponential functions'; reproduced when R^2 >= " +
              num(1.0 - tol.r2) + " (R^2 has no interval here)",
          1.0, tol.r2);
      if (fin.status != stats::Status::kOk) st.missing = "no exponential fit at the final load (status " + stats::to_string(fin.status) + ")";
      judge(st);
      res.statistics.push_back(st);
    }
    // The paper's "<z> up to 25" for the largest grains at 102 kN (Fig. 12(b), Sec. III B): the mean
    // coordination of the top size bin [0.9, 1] d_max at the final load, interval -+1.96 standard errors.
    {
      const double z_pub = published_value(pub, "packed_bed_coordination.max_mean_coordination");
      std::string missing;
      double zm = stats::kNaN, se = stats::kNaN;
      int cnt = 0;
      if (fin.centre.empty()) missing = "no coordination profile at the final load";
      else if (fin.centre.back() < 0.9) missing = "no fragment in the top size bin [0.9, 1] d_max at the final load";
      else {
        zm = fin.mean_z.back();
        se = fin.se_z.back();
        cnt = fin.count.back();
      }
      const double zq = stats::normal_two_sided_quantile(0.95);
      Statistic st = compare("packed_bed_coordination.top_bin_mean_z", fig,
                             "mean coordination <z> of the top size bin [0.9, 1] d_max, final load", zm,
                             zm - zq * se, zm + zq * se, z_pub, 5.0,
                             "the paper: '<z> up to 25' for the largest grains at 102 kN; " + std::to_string(cnt) +
                                 " fragments in the bin (interval -+1.96 standard errors; none for one fragment); " +
                                 load_note);
      st.missing = missing;
      judge(st);
      res.statistics.push_back(st);
    }
    FigureData f12;
    f12.file = "fig12_coordination.png";
    f12.title = "Fig. 12(b): mean coordination against d/d_max";
    f12.xlabel = "d / d_max";
    f12.ylabel = "<z>";
    f12.logy = true;
    for (int k = 0; k < kSlots; ++k) {
      const auto& p = prof[static_cast<std::size_t>(k)];
      if (p.centre.empty()) continue;
      std::vector<double> x, y, e;
      for (std::size_t b = 0; b < p.centre.size(); ++b)
        if (p.mean_z[b] > 0.0) {
          x.push_back(p.centre[b]);
          y.push_back(p.mean_z[b]);
          e.push_back(p.se_z[b]);
        }
      const std::string lab = "F = " + num(kPaperLoadsKN[k]) + " kN eq.";
      f12.series.push_back({lab, x, y, e, "points"});
      if (p.status != stats::Status::kOk) continue;
      FigureSeries fit{lab + " fit c = " + num(p.fit.rate, 3), {}, {}, {}, "line"};
      for (double v : {0.3, 1.0}) {
        fit.x.push_back(v);
        fit.y.push_back(p.fit.amplitude * std::exp(p.fit.rate * v));
      }
      f12.series.push_back(fit);
      const double cp = published_value(pub, "packed_bed_coordination.by_load.c_" + load_key(kPaperLoadsKN[k]));
      if (std::isfinite(cp)) {
        // The paper gives c, not a: the published line is anchored to the measured fit at 0.3 d_max.
        FigureSeries pl{"published c = " + num(cp) + " (anchored at 0.3)", {}, {}, {}, "published"};
        const double y0 = p.fit.amplitude * std::exp(p.fit.rate * 0.3);
        for (double v : {0.3, 1.0}) {
          pl.x.push_back(v);
          pl.y.push_back(y0 * std::exp(cp * (v - 0.3)));
        }
        f12.series.push_back(pl);
      }
    }
    res.figures.push_back(f12);
    FigureData fc;
    fc.file = "fig12_c_against_load.png";
    fc.title = "Fig. 12: exponent c of <z> ~ exp(c d/d_max) against the load";
    fc.xlabel = "F (paper-equivalent, kN)";
    fc.ylabel = "c";
    fc.series.push_back({"measured", f_meas, c_meas, c_se, "points"});
    fc.series.push_back({"published (Sec. III B)", f_pub, c_pub, {}, "published"});
    res.figures.push_back(fc);
  }

  void anisotropy(const std::vector<std::vector<SlotSnap>>& slots, CaseResult& res) const {
    const char* fig = "Fig. 10";
    const int fig10_slots[] = {0, 1, 3, 5};  // 30, 54, 78, 102 kN
    std::vector<pb::ForceAnisotropy> all(kSlots), big(kSlots);
    for (int k : fig10_slots) {
      std::vector<ContactPairRecord> pooled;
      for (const SlotSnap& ss : slots[static_cast<std::size_t>(k)])
        pooled.insert(pooled.end(), ss.snap->contacts.begin(), ss.snap->contacts.end());
      all[static_cast<std::size_t>(k)] = pb::force_anisotropy(pooled, pb::ContactSet::kAllGrains);
      big[static_cast<std::size_t>(k)] = pb::force_anisotropy(pooled, pb::ContactSet::kFewGenerations);
    }
    int first = -1;
    for (int k : fig10_slots)
      if (k != kFinalSlot && all[static_cast<std::size_t>(k)].status == stats::Status::kOk) {
        first = k;
        break;
      }
    const double z = stats::normal_two_sided_quantile(0.95);
    auto ok = [](const pb::ForceAnisotropy& a) { return a.status == stats::Status::kOk; };
    const pb::ForceAnisotropy none;
    const pb::ForceAnisotropy& a0 = first >= 0 ? all[static_cast<std::size_t>(first)] : none;
    const pb::ForceAnisotropy& af = all[kFinalSlot];
    const pb::ForceAnisotropy& bf = big[kFinalSlot];
    const std::string first_txt = first >= 0 ? num(kPaperLoadsKN[first]) + " kN eq." : std::string("none");
    const std::string model = "a_n of f_n = f0 [1 + a_n P2(cos phi)], least squares over grain-grain contacts; ";
    res.statistics.push_back(banded(
        "packed_bed_anisotropy.a_n_all_first", fig, "force anisotropy a_n of all contacts (N1), earliest load",
        ok(a0) ? a0.a_n : stats::kNaN, a0.ci_a_n, Band{0.0, kInf, true},
        model + "a_n > 0 (vertical peaks at 0 and 180 degrees, Fig. 10(a)); an observation, not a test: a "
        "vertically loaded bed carries its load vertically whatever the model; load " +
            first_txt + ", " + std::to_string(a0.contacts) + " contacts", 0.0, 0.0, true));
    {
      const double d = ok(a0) && ok(af) ? af.a_n - a0.a_n : stats::kNaN;
      const double se = std::hypot(af.se_a_n, a0.se_a_n);
      res.statistics.push_back(banded(
          "packed_bed_anisotropy.a_n_all_change", fig, "a_n of N1 at the final load minus a_n at the earliest load", d,
          {d - z * se, d + z * se}, Band{-kInf, 0.0, false, true},
          model + "reproduced when the whole interval is below 0: N1 becomes less vertical (Fig. 10(d): weight moves to 45-135 and 90 degrees); final " +
              std::to_string(af.contacts) + " contacts; ci95 treats the loads as independent"));
    }
    res.statistics.push_back(banded(
        "packed_bed_anisotropy.a_n_big_final", fig, "a_n of contacts between grains of < 4 generations (N2), final load",
        ok(bf) ? bf.a_n : stats::kNaN, bf.ci_a_n, Band{0.0, kInf, true},
        model + "N2 stays vertical at the final load (a_n > 0), as the paper finds; an observation, not a test "
        "(a vertical load keeps a_n > 0); " + std::to_string(bf.contacts) + " contacts", 0.0, 0.0, true));
    {
      const double d = ok(af) && ok(bf) ? bf.a_n - af.a_n : stats::kNaN;
      const double se = std::hypot(af.se_a_n, bf.se_a_n);
      res.statistics.push_back(banded(
          "packed_bed_anisotropy.a_n_big_minus_all_final", fig, "a_n of N2 minus a_n of N1, final load", d,
          {d - z * se, d + z * se}, Band{0.0, kInf, true},
          "reproduced when the whole interval is above 0: the big grains' network is more vertical than the whole (strong oblique contacts are "
          "with small fragments); N2 is a subset of N1, so the independent-sets ci95 is conservative"));
    }
    FigureData f10;
    f10.file = "fig10_anisotropy.png";
    f10.title = "Fig. 10: <f_n>*(phi), all contacts (N1) and < 4 generations (N2)";
    f10.xlabel = "zenith angle phi (degrees)";
    f10.ylabel = "<f_n>* (Eq. 6)";
    for (int k : fig10_slots)
      for (int set = 0; set < 2; ++set) {
        const pb::ForceAnisotropy& a = set == 0 ? all[static_cast<std::size_t>(k)] : big[static_cast<std::size_t>(k)];
        FigureSeries s{(set == 0 ? "N1, F = " : "N2, F = ") + num(kPaperLoadsKN[k]) + " kN eq.", {}, {}, {}, "line"};
        for (std::size_t b = 0; b < a.phi_deg.size(); ++b)
          if (std::isfinite(a.normalised[b])) {
            s.x.push_back(a.phi_deg[b]);
            s.y.push_back(a.normalised[b]);
          }
        f10.series.push_back(s);
      }
    res.figures.push_back(f10);
  }

  void force_chains(const std::vector<std::vector<SlotSnap>>& slots, const Published& pub, const std::string& load_note,
                    CaseResult& res) const {
    const char* fig = "Fig. 9";
    FigureSeries meas{"fraction of realisations spanning", {}, {}, {}, "points"};
    FigureSeries clus{"largest strong cluster / grains of < 4 generations", {}, {}, {}, "points"};
    FigureSeries pubs{"published (Fig. 9): 1 = spans", {}, {}, {}, "published"};
    for (int k = 0; k < kSlots; ++k) {
      const std::string key = "packed_bed_force_chains.by_load.spans_" + load_key(kPaperLoadsKN[k]);
      const double p = published_value(pub, key);
      int n = 0, spans = 0;
      double cl = 0.0;
      for (const SlotSnap& ss : slots[static_cast<std::size_t>(k)]) {
        const pb::ForceChains fc = pb::force_chains(*ss.snap);
        if (fc.status != stats::Status::kOk) continue;
        ++n;
        spans += fc.spans;
        cl += fc.largest_cluster_fraction;
      }
      const double frac = n > 0 ? static_cast<double>(spans) / n : stats::kNaN;
      if (n > 0) {
        meas.x.push_back(kPaperLoadsKN[k]);
        meas.y.push_back(frac);
        clus.x.push_back(kPaperLoadsKN[k]);
        clus.y.push_back(cl / n);
      }
      if (!std::isfinite(p)) continue;
      pubs.x.push_back(kPaperLoadsKN[k]);
      pubs.y.push_back(p);
      const stats::Interval ci = wilson(spans, n);
      // Strict majority: published 1 -> the band (0.5, 1], published 0 -> [0, 0.5); one of two is neither.
      const Band maj = p >= 0.5 ? Band{kMajority, 1.0, true, false} : Band{0.0, kMajority, false, true};
      Statistic st = banded(
          "packed_bed_force_chains.spans_" + load_key(kPaperLoadsKN[k]), fig,
          "fraction of realisations whose strong network (f_n > mean, grains of < 4 generations) spans "
          "bottom to top plate at " + num(kPaperLoadsKN[k]) + " kN (paper-equivalent)",
          frac, ci, maj,
          std::to_string(spans) + " of " + std::to_string(n) +
              " span; reproduced when the Wilson interval lies in the strict majority agreeing with the paper (published 1 = spans, 0 = not; the paper "
              "shows one realisation); strong: f_n above the mean of all grain-grain contacts (Radjai 1998), "
              "plates from the wall contact records; ci95: Wilson; " + load_note,
          p, kMajority);
      if (n == 0) st.missing = "no snapshot at " + num(kPaperLoadsKN[k]) + " kN eq. with a force-chain network";
      st.realisations = n;
      judge(st);
      if (st.outcome == Outcome::kInconclusive && n > 0) {
        // The Wilson interval does not shrink as 1/sqrt(n) near 0 or 1: the realisations needed are the
        // fewest m at which the same spanning fraction's interval lies in the band.
        st.realisations_needed = 0;
        for (int m = n + 1; m <= 10000; ++m) {
          const int km = static_cast<int>(std::lround(frac * m));
          const stats::Interval cm = wilson(km, m);
          // Decided: the interval inside the band, or entirely outside it.
          const bool decided = p >= 0.5 ? (cm.lo > kMajority || cm.hi <= kMajority)
                                        : (cm.hi < kMajority || cm.lo >= kMajority);
          if (decided) {
            st.realisations_needed = m;
            break;
          }
        }
        const std::size_t cut = st.reason.find("; ");
        st.reason = st.reason.substr(0, cut) +
                    (st.realisations_needed > 0
                         ? "; roughly " + std::to_string(st.realisations_needed) + " realisations (now " +
                               std::to_string(n) + ") would decide it at this fraction (Wilson)"
                         : "; at this fraction (0.5) more realisations alone do not decide it");
      }
      res.statistics.push_back(st);
    }
    FigureData f9;
    f9.file = "fig9_force_chains.png";
    f9.title = "Fig. 9: spanning strong networks of grains of < 4 generations";
    f9.xlabel = "F (paper-equivalent, kN)";
    f9.ylabel = "fraction";
    f9.series = {meas, clus, pubs};
    res.figures.push_back(f9);
  }

  void mechanics(const Tolerances& tol, const std::vector<RunRecord>& records, const std::vector<bool>& usable,
                 const std::vector<pb::Mechanics>& mech, double f_ref, const Published& pub, CaseResult& res) const {
    const char* fig = "Fig. 8";
    std::vector<double> load_frac, ff_strain, fin_strain;
    for (std::size_t i = 0; i < records.size(); ++i) {
      if (!usable[i] || mech[i].status != stats::Status::kOk) continue;
      fin_strain.push_back(mech[i].final_strain);
      if (mech[i].fractured && mech[i].final_load_N > 0.0) {
        load_frac.push_back(mech[i].first_fracture_load_N / mech[i].final_load_N);
        ff_strain.push_back(mech[i].first_fracture_strain);
      }
    }
    auto mean_ci = [](const std::vector<double>& v, double& m, stats::Interval& ci) {
      m = stats::kNaN;
      ci = {};
      if (v.empty()) return;
      double s = 0.0;
      for (double x : v) s += x;
      m = s / static_cast<double>(v.size());
      const stats::MeanStd ms = stats::mean_std(v);
      ci = ms.status == stats::Status::kOk ? ms.ci_mean : stats::Interval{m, m};
    };
    const double f_first = published_value(pub, "packed_bed_mechanics.first_fracture_force_kN");
    const double f_final = published_value(pub, "packed_bed_psd.final_load_kN");
    const double u_first = published_value(pub, "packed_bed_mechanics.first_fracture_u_z_cm");
    const double u_final = published_value(pub, "packed_bed_mechanics.final_u_z_cm");
    const double e_final = published_value(pub, "packed_bed_mechanics.final_strain");
    const double h0_cm = u_final / e_final;  // the paper's start height implied by 7.6 cm <-> 0.25
    double m = 0.0;
    stats::Interval ci;
    mean_ci(load_frac, m, ci);
    res.statistics.push_back(compare(
        "packed_bed_mechanics.first_fracture_load_fraction", fig, "applied load at the first fracture / final load",
        m, ci.lo, ci.hi, f_first / f_final, tol.ff_load_fraction,
        "mean over " + std::to_string(load_frac.size()) + " realisations with a fracture; published 18 kN / 102 kN "
        "(Sec. III B, 'first fractured particles at about F = 18 kN', one realisation); tolerance ci +-0.10, "
        "nightly +-0.07, full +-0.05: the first fracture is a weakest-link event of the bed"));
    mean_ci(ff_strain, m, ci);
    res.statistics.push_back(compare(
        "packed_bed_mechanics.first_fracture_strain", fig, "plate displacement at the first fracture / start height",
        m, ci.lo, ci.hi, u_first / h0_cm, tol.ff_strain,
        "published 2.6 cm over the start height " + num(h0_cm, 3) +
            " cm implied by 7.6 cm <-> strain 0.25; set by the compaction of the loose deposit; tolerance ci "
            "+-0.05, nightly +-0.035, full +-0.025"));
    mean_ci(fin_strain, m, ci);
    res.statistics.push_back(compare(
        "packed_bed_mechanics.final_strain", fig, "final plate displacement / start height", m, ci.lo, ci.hi, e_final,
        tol.final_strain,
        "mean over " + std::to_string(fin_strain.size()) +
            " realisations (the paper: one realisation, u_z ~ 7.6 cm, strain ~ 0.25); the strain depends on how "
            "far fragmentation fills the pores, so the reduced beds scatter; tolerance ci +-0.12, nightly +-0.08, "
            "full +-0.05"));
    // The paper's absolute numbers (Sec. III B): "first fractured particles at about F = 18 kN", and about
    // 30 000 fragments from 500 grains at 102 kN. Compared as they are: the reduced beds are smaller, so a
    // gap here is the bed's size as much as the model (the note says which bed).
    std::vector<double> ff_kN, per_grain;
    std::string missing_ff, missing_pg;
    for (std::size_t i = 0; i < records.size(); ++i) {
      if (!usable[i] || mech[i].status != stats::Status::kOk) continue;
      if (mech[i].fractured) ff_kN.push_back(mech[i].first_fracture_load_N / 1e3);
      else missing_ff += (missing_ff.empty() ? "no fracture in seed " : ", ") + std::to_string(records[i].seed);
      const RunRecord& r = records[i];
      const Snapshot* fin_snap = nullptr;
      for (const Snapshot& sn : r.snapshots)
        if (sn.tag == "final") fin_snap = &sn;
      const int g0 = r.series.empty() ? 0 : r.series.front().grains;
      if (fin_snap && g0 > 0) per_grain.push_back(static_cast<double>(fin_snap->fragments.size()) / g0);
      else missing_pg += (missing_pg.empty() ? "no final snapshot or initial grain count in seed " : ", ") + std::to_string(r.seed);
    }
    if (ff_kN.empty() && missing_ff.empty()) missing_ff = "no usable realisation";
    if (per_grain.empty() && missing_pg.empty()) missing_pg = "no usable realisation";
    mean_ci(ff_kN, m, ci);
    {
      Statistic st = compare("packed_bed_mechanics.first_fracture_kN", fig, "applied load at the first fracture (kN)", m,
                             ci.lo, ci.hi, f_first, tol.ff_kN,
                             "mean over " + std::to_string(ff_kN.size()) +
                                 " realisations; published 'about F = 18 kN' (Sec. III B, one realisation of 500 grains "
                                 "in r = 17.5 cm); the reduced beds are narrower, so this compares absolute loads");
      st.missing = missing_ff;
      judge(st);
      res.statistics.push_back(st);
    }
    mean_ci(per_grain, m, ci);
    {
      const double n0 = published_value(pub, "packed_bed_mechanics.initial_grains");
      const double nf = published_value(pub, "packed_bed_mechanics.final_fragments");
      Statistic st = compare("packed_bed_mechanics.fragments_per_grain", fig,
                             "fragments per initial grain at the final load", m, ci.lo, ci.hi, nf / n0,
                             tol.per_grain_rel * nf / n0,
                             "final snapshot's fragments / grains when loading began, mean over " +
                                 std::to_string(per_grain.size()) +
                                 " realisations; published about 30 000 fragments from 500 grains at 102 kN "
                                 "(Sec. III B)");
      st.missing = missing_pg;
      judge(st);
      res.statistics.push_back(st);
    }
    FigureData f8;
    f8.file = "fig8_load_displacement.png";
    f8.title = "Fig. 8: applied load against strain";
    f8.xlabel = "u_z / h0";
    f8.ylabel = "F x 102 kN / F_final (paper-equivalent, kN)";
    FigureData f8a;
    f8a.file = "fig8_fracture_area.png";
    f8a.title = "Fig. 8: fracture surface against strain";
    f8a.xlabel = "u_z / h0";
    f8a.ylabel = "A (cm^2)";
    for (std::size_t i = 0; i < records.size(); ++i) {
      if (!usable[i] || mech[i].status != stats::Status::kOk || !(f_ref > 0.0)) continue;
      FigureSeries s{"seed " + std::to_string(records[i].seed), {}, {}, {}, "line"};
      FigureSeries a{"seed " + std::to_string(records[i].seed), {}, {}, {}, "line"};
      for (const TimeRow& row : records[i].series) {
        s.x.push_back(row.u_z_m / mech[i].start_height_m);
        s.y.push_back(row.load_N / f_ref * kPaperFinalLoadKN);
        a.x.push_back(row.u_z_m / mech[i].start_height_m);
        a.y.push_back(row.fracture_area_m2 * 1e4);
      }
      f8.series.push_back(s);
      f8a.series.push_back(a);
    }
    f8.series.push_back({"published: first fracture (2.6 cm, 18 kN), end (7.6 cm, 102 kN)",
                         {u_first / h0_cm, u_final / h0_cm}, {f_first, f_final}, {}, "points"});
    res.figures.push_back(f8);
    res.figures.push_back(f8a);
  }
};

}  // namespace

std::unique_ptr<ValidationCase> make_packed_bed_case() { return std::make_unique<PackedBed>(); }

}  // namespace crush::validation
