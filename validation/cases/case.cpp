#include "validation/cases/case.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "validation/stats/status.h"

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
    case Tier::kSmoke: return "smoke";
  }
  return "unknown";
}

bool parse_tier(const std::string& s, Tier& t) {
  if (s == "ci") t = Tier::kCi;
  else if (s == "nightly") t = Tier::kNightly;
  else if (s == "full") t = Tier::kFull;
  else if (s == "smoke") t = Tier::kSmoke;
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
  s.note = note;
  judge(s);
  return s;
}

const char* to_string(Outcome o) {
  switch (o) {
    case Outcome::kReproduced: return "reproduced";
    case Outcome::kNotReproduced: return "not reproduced";
    case Outcome::kInconclusive: return "inconclusive";
    case Outcome::kObservation: return "observation";
  }
  return "unknown";
}

namespace {
std::string fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}
}  // namespace

void judge(Statistic& s, bool reset_band) {
  s.realisations_needed = 0;
  if (s.observation) {
    s.outcome = Outcome::kObservation;
    s.pass = false;
    s.reason = "observation: shown, not counted";
    return;
  }
  s.outcome = Outcome::kNotReproduced;
  s.pass = false;
  if (!s.missing.empty() || !std::isfinite(s.measured)) {
    s.reason = "missing data: " + (s.missing.empty() ? std::string("no measured value") : s.missing);
    return;
  }
  if (reset_band || std::isnan(s.band_lo) || std::isnan(s.band_hi)) {
    if (!std::isfinite(s.published) || !std::isfinite(s.tolerance)) {
      s.reason = "no published value or tolerance to compare with";
      return;
    }
    s.band_lo = s.published - s.tolerance;
    s.band_hi = s.published + s.tolerance;
  }
  const double lo = s.band_lo, hi = s.band_hi;
  const auto above_lo = [&](double v) { return s.band_lo_open ? v > lo : v >= lo; };
  const auto below_hi = [&](double v) { return s.band_hi_open ? v < hi : v <= hi; };
  const auto in_band = [&](double v) { return above_lo(v) && below_hi(v); };
  const std::string band = std::string(s.band_lo_open ? "(" : "[") + fmt(lo) + ", " + fmt(hi) + (s.band_hi_open ? ")" : "]");
  const bool has_ci = std::isfinite(s.ci95_lo) && std::isfinite(s.ci95_hi) && s.ci95_hi > s.ci95_lo;
  if (!has_ci) {
    if (in_band(s.measured)) {
      s.outcome = Outcome::kReproduced;
      s.reason = "value " + fmt(s.measured) + " in the band " + band + " (no interval: judged on the value)";
    } else {
      s.reason = "value " + fmt(s.measured) + " outside the band " + band + " (no interval: judged on the value)";
    }
    s.pass = s.outcome == Outcome::kReproduced;
    return;
  }
  const std::string ci = "[" + fmt(s.ci95_lo) + ", " + fmt(s.ci95_hi) + "]";
  if (in_band(s.measured) && in_band(s.ci95_lo) && in_band(s.ci95_hi)) {
    s.outcome = Outcome::kReproduced;
    s.pass = true;
    s.reason = "95% interval " + ci + " inside the band " + band;
    return;
  }
  if (!below_hi(s.ci95_lo) || !above_lo(s.ci95_hi)) {
    s.reason = "95% interval " + ci + " outside the band " + band + "; gap " +
               fmt(s.ci95_lo > hi ? s.measured - hi : lo - s.measured) + " from the value";
    return;
  }
  s.outcome = Outcome::kInconclusive;
  // The interval's half-width shrinks as 1/sqrt(n): n (h / d)^2 realisations put the interval on one side
  // of the band edge nearest the value (d: the value's distance to that edge).
  const double h = 0.5 * (s.ci95_hi - s.ci95_lo);
  // Only the edges the interval crosses count (a value at the band's natural end, e.g. a fraction of 1 in
  // (0.5, 1], is not undecided there).
  double d;
  if (in_band(s.measured)) {
    d = HUGE_VAL;
    if (!above_lo(s.ci95_lo)) d = std::min(d, s.measured - lo);
    if (!below_hi(s.ci95_hi)) d = std::min(d, hi - s.measured);
  } else {
    d = s.measured < lo ? lo - s.measured : s.measured - hi;
  }
  std::string need;
  if (s.realisations > 0 && d > 0.0 && std::isfinite(d)) {
    const double n = std::ceil(static_cast<double>(s.realisations) * (h / d) * (h / d));
    s.realisations_needed = std::max<long>(s.realisations + 1, n > 1e9 ? 1000000000L : static_cast<long>(n));
    need = "; roughly " + std::to_string(s.realisations_needed) + " realisations (now " +
           std::to_string(s.realisations) + ") would decide it at this value";
  } else if (s.realisations < 0) {
    need = "; its interval does not shrink with the realisation count in a known way: no estimate";
  } else {
    need = "; the value sits on the band's edge: more realisations alone do not decide it";
  }
  s.reason = "95% interval " + ci + " overlaps the edge of the band " + band + need;
}

void set_realisations(CaseResult& res) {
  for (Statistic& s : res.statistics)
    if (s.realisations == 0) {
      s.realisations = res.realisations - res.failed_realisations;
      judge(s);
    }
}

Statistic quasi_static_statistic(const std::string& prefix, const std::vector<RunRecord>& records, const Scene& scene,
                                 bool over_grain) {
  Statistic st;
  st.name = prefix + ".quasi_static_inertial_number";
  st.figure = "Sec. II (quasi-static loading)";
  st.statistic = "inertial number I = (du_z/dt / h) d sqrt(rho / P) over the loading: largest 90th percentile";
  st.published = stats::kNaN;
  st.tolerance = stats::kNaN;
  st.ci95_lo = st.ci95_hi = stats::kNaN;
  st.band_lo = 0.0;
  st.band_hi = 1e-3;
  st.band_hi_open = true;
  const double d = 2.0 * scene.grain.size_m, rho = scene.grain.density;
  double worst = stats::kNaN, ke_over_w = stats::kNaN;
  int used = 0;
  for (const RunRecord& r : records) {
    if (!realisation_failure(r).empty() || r.series.size() < 3) continue;
    const double area = over_grain ? M_PI * 0.25 * (r.initial_diameter_m > 0.0 ? r.initial_diameter_m * r.initial_diameter_m : d * d)
                                   : M_PI * scene.container.cylinder_radius_m * scene.container.cylinder_radius_m;
    double fmax = 0.0;
    for (const TimeRow& row : r.series) fmax = std::max(fmax, row.top_force_N);
    std::vector<double> inertial;
    double work = 0.0;
    for (std::size_t i = 1; i < r.series.size(); ++i) {
      const TimeRow &a0 = r.series[i - 1], &a1 = r.series[i];
      work += 0.5 * (a0.top_force_N + a1.top_force_N) * (a1.u_z_m - a0.u_z_m);
      const double dt = a1.t_s - a0.t_s;
      if (!(dt > 0.0) || !(a1.h_m > 0.0) || a1.top_force_N < 0.1 * fmax || !(a1.top_force_N > 0.0)) continue;
      const double rate = std::fabs(a1.u_z_m - a0.u_z_m) / dt / a1.h_m;
      inertial.push_back(rate * d * std::sqrt(rho / (a1.top_force_N / area)));
    }
    if (inertial.empty()) continue;
    std::sort(inertial.begin(), inertial.end());
    const double p90 = inertial[static_cast<std::size_t>(0.9 * static_cast<double>(inertial.size() - 1))];
    ++used;
    if (!(p90 <= worst)) worst = p90;
    const double ke = r.series.back().kinetic_energy_J / std::max(work, 1e-300);
    if (!(ke <= ke_over_w)) ke_over_w = ke;
  }
  st.measured = worst;
  st.realisations = used;
  if (used == 0) st.missing = "no completed realisation with a loading series";
  st.note = "d = " + fmt(d) + " m, rho = " + fmt(rho) + " kg/m^3, P over " +
            std::string(over_grain ? "the grain's cross-section" : "the cylinder's cross-section") +
            ", loading rate " + fmt(scene.loading.rate) + (scene.loading.mode == LoadingMode::kForce ? " N/s" : " m/s") +
            "; kinetic energy / plate work at the end (largest over the realisations): " + fmt(ke_over_w) +
            "; " + std::to_string(used) + " realisations";
  judge(st);
  return st;
}

std::string realisation_failure(const RunRecord& r) {
  if (!r.ok) return r.status.empty() ? std::string("not ok") : r.status;
  if (r.status == "stop_height" || r.status == "stop_force" || r.status == "stop_first_break") return "";
  return r.status + " (ended by a limit, not by the scene's stop)";
}

std::vector<Statistic> cross_case_statistics(const std::vector<Statistic>& all, const Published& published,
                                             double d_cm) {
  const Statistic* ff = nullptr;
  const Statistic* pre = nullptr;
  const Statistic* ex = nullptr;
  for (const Statistic& s : all) {
    if (s.name == "packed_bed_mechanics.first_fracture_kN") ff = &s;
    if (s.name == "strength_scaling.force_prefactor_kN_per_cm") pre = &s;
    if (s.name == "strength_scaling.force_exponent") ex = &s;
  }
  if (!ff || !pre || !ex) return {};
  const double fc = pre->measured * std::pow(d_cm, ex->measured);
  const double r = ff->measured / fc;
  // Interval: the relative half-widths of F_first, of the prefactor and of the exponent (times ln d, its
  // effect on F_c at d) combined as independent (the fit's covariance of prefactor and exponent is ignored).
  const auto rel = [](const Statistic& s) { return 0.5 * (s.ci95_hi - s.ci95_lo) / std::fabs(s.measured); };
  const double h = std::sqrt(rel(*ff) * rel(*ff) + rel(*pre) * rel(*pre) +
                             std::pow(0.5 * (ex->ci95_hi - ex->ci95_lo) * std::log(d_cm), 2.0));
  const double pub = published_value(published, "packed_bed_mechanics.first_fracture_force_kN") /
                     (published_value(published, "strength_scaling.force_prefactor_kN_per_cm") *
                      std::pow(d_cm, published_value(published, "strength_scaling.force_exponent")));
  Statistic s = compare("packed_bed_mechanics.first_fracture_over_fc", "Fig. 8, Fig. 3",
                        "applied load at the bed's first fracture / F_c(d) of a single grain of the same model", r,
                        r * (1.0 - h), r * (1.0 + h), pub, 0.2 * pub,
                        "F_c(" + fmt(d_cm) + " cm) = " + fmt(fc) + " kN from this run's strength_scaling fit (" +
                            fmt(pre->measured) + " d^" + fmt(ex->measured) +
                            "); the paper's 18 kN / (2.0 kN/cm x d); a bed of any width that fails at the "
                            "same multiple of its grains' strength has the same ratio");
  if (!std::isfinite(ff->measured)) s.missing = "no first-fracture load (" + ff->missing + ")";
  else if (!std::isfinite(fc) || fc <= 0.0) s.missing = "no single-grain F_c fit";
  judge(s);
  return {s};
}

}  // namespace crush::validation
