#include "validation/packed_bed_stats.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <unordered_map>

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/connected_components.hpp>

#include "solver/common/constants.h"
#include "solver/dynamics/world.h"
#include "validation/stats/goodness_of_fit.h"

namespace crush::validation::packed_bed {

using stats::kNaN;
using stats::Status;

namespace {

bool is_wall_id(std::int64_t id) { return id < 0; }

}  // namespace

// ---------------------------------------------------------------- sizes

NormalisedSizes normalised_sizes(const Snapshot& s, double d_max_m) {
  NormalisedSizes out;
  if (std::isnan(d_max_m)) return out;
  if (s.fragments.empty()) {
    out.status = Status::kTooFewPoints;
    return out;
  }
  double largest = 0.0;
  for (const FragmentRecord& f : s.fragments) {
    if (!std::isfinite(f.diameter_m) || !std::isfinite(f.volume_m3)) return out;
    if (!(f.diameter_m > 0.0) || f.volume_m3 < 0.0) {
      out.status = Status::kNonPositive;
      return out;
    }
    largest = std::max(largest, f.diameter_m);
  }
  out.d_max_m = d_max_m > 0.0 ? d_max_m : largest;
  out.x.reserve(s.fragments.size());
  for (const FragmentRecord& f : s.fragments) {
    out.x.push_back(f.diameter_m / out.d_max_m);
    out.volume_m3.push_back(f.volume_m3);
    out.coordination.push_back(static_cast<double>(f.coordination));
  }
  out.status = Status::kOk;
  return out;
}

NormalisedSizes pool(const std::vector<NormalisedSizes>& parts) {
  NormalisedSizes out;
  out.status = Status::kTooFewPoints;
  for (const NormalisedSizes& p : parts) {
    if (p.status != Status::kOk) continue;
    out.x.insert(out.x.end(), p.x.begin(), p.x.end());
    out.volume_m3.insert(out.volume_m3.end(), p.volume_m3.begin(), p.volume_m3.end());
    out.coordination.insert(out.coordination.end(), p.coordination.begin(), p.coordination.end());
    out.d_max_m = std::isnan(out.d_max_m) ? p.d_max_m : std::max(out.d_max_m, p.d_max_m);
    out.status = Status::kOk;
  }
  return out;
}

PsdExponent psd_exponent(const std::vector<double>& x, const PsdOptions& o) {
  PsdExponent r;
  r.n_total = static_cast<int>(x.size());
  for (double v : x)
    if (v >= o.x_min && v <= o.x_max) ++r.n_tail;
  r.lsq = stats::fit_power_law_log_binned(x, o.x_min, o.x_max, o.bins, o.confidence);
  r.mle = stats::fit_power_law(x, o.x_min, o.x_max, o.confidence);
  r.status = r.lsq.status;
  return r;
}

SteadyState psd_steady_state(const std::vector<NormalisedSizes>& by_load) {
  SteadyState r;
  for (const NormalisedSizes& s : by_load) {
    if (s.status != Status::kOk) {
      r.status = s.status;
      return r;
    }
  }
  if (by_load.size() < 3) {
    r.status = Status::kTooFewPoints;
    return r;
  }
  for (std::size_t k = 0; k + 1 < by_load.size(); ++k) {
    const stats::KsResult ks =
        stats::ks_two_sample(by_load[k].x, by_load[k].volume_m3, by_load[k + 1].x, by_load[k + 1].volume_m3);
    if (ks.status != Status::kOk) {
      r.status = ks.status;
      return r;
    }
    r.ks_distance.push_back(ks.statistic);
  }
  r.first = r.ks_distance.front();
  r.last = r.ks_distance.back();
  r.approaching = r.last < r.first;
  r.status = Status::kOk;
  return r;
}

// ---------------------------------------------------------------- coordination

CoordinationProfile coordination_profile(const std::vector<double>& x, const std::vector<double>& z,
                                         const CoordinationOptions& o) {
  CoordinationProfile r;
  if (x.size() != z.size() || o.bins < 1 || !(o.fit_hi >= o.fit_lo) || o.min_per_bin < 1) return r;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (!std::isfinite(x[i]) || !std::isfinite(z[i])) return r;
  const std::size_t nb = static_cast<std::size_t>(o.bins);
  std::vector<double> sx(nb, 0.0), sz(nb, 0.0), szz(nb, 0.0);
  std::vector<int> n(nb, 0);
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (x[i] < 0.0 || x[i] > 1.0) continue;
    const std::size_t k = std::min(nb - 1, static_cast<std::size_t>(std::floor(x[i] * o.bins)));
    sx[k] += x[i];
    sz[k] += z[i];
    szz[k] += z[i] * z[i];
    ++n[k];
  }
  std::vector<double> fx, fz;
  for (std::size_t k = 0; k < nb; ++k) {
    if (n[k] == 0) continue;
    const double m = static_cast<double>(n[k]);
    const double mean = sz[k] / m;
    const double var = n[k] > 1 ? std::max(0.0, (szz[k] - m * mean * mean) / (m - 1.0)) : 0.0;
    r.centre.push_back(sx[k] / m);
    r.mean_z.push_back(mean);
    r.se_z.push_back(std::sqrt(var / m));
    r.count.push_back(n[k]);
    const bool use = r.centre.back() >= o.fit_lo && r.centre.back() <= o.fit_hi && n[k] >= o.min_per_bin && mean > 0.0;
    r.fitted.push_back(use);
    if (use) {
      fx.push_back(r.centre.back());
      fz.push_back(mean);
    }
  }
  r.fit = stats::fit_exponential(fx, fz, o.confidence);
  r.status = r.fit.status;
  return r;
}

stats::LineFit coordination_rate_against_load(const std::vector<double>& load, const std::vector<double>& c,
                                              double confidence) {
  if (load.size() != c.size()) return stats::LineFit{};
  std::vector<double> x, y;
  for (std::size_t i = 0; i < load.size(); ++i)
    if (std::isfinite(load[i]) && std::isfinite(c[i])) {
      x.push_back(load[i]);
      y.push_back(c[i]);
    }
  return stats::fit_line(x, y, confidence);
}

std::vector<int> coordination_from_contacts(const Snapshot& s, bool include_walls) {
  std::unordered_map<std::int64_t, std::set<std::int64_t>> partners;
  for (const ContactPairRecord& c : s.contacts) {
    if (!(c.normal_force_N > 0.0)) continue;  // as FragmentRecord::coordination: a non-zero normal force
    const bool wa = is_wall_id(c.id_a), wb = is_wall_id(c.id_b);
    if (!wb && (include_walls || !wa)) partners[c.id_b].insert(c.id_a);
    if (!wa && (include_walls || !wb)) partners[c.id_a].insert(c.id_b);
  }
  std::vector<int> z;
  z.reserve(s.fragments.size());
  for (const FragmentRecord& f : s.fragments) {
    const auto it = partners.find(f.id);
    z.push_back(it == partners.end() ? 0 : static_cast<int>(it->second.size()));
  }
  return z;
}

// ---------------------------------------------------------------- anisotropy

const char* to_string(ContactSet s) {
  switch (s) {
    case ContactSet::kAllGrains: return "all_grains";
    case ContactSet::kFewGenerations: return "few_generations";
  }
  return "unknown";
}

bool in_contact_set(const ContactPairRecord& c, ContactSet set, int generation_limit) {
  if (is_wall_id(c.id_a) || is_wall_id(c.id_b)) return false;
  if (set == ContactSet::kAllGrains) return true;
  return c.generation_a >= 0 && c.generation_b >= 0 && c.generation_a < generation_limit &&
         c.generation_b < generation_limit;
}

double zenith_angle_deg(const Vec3& n) {
  const double r = n.norm();
  if (!std::isfinite(r) || !(r > 0.0)) return kNaN;
  const double c = std::clamp(n.z() / r, -1.0, 1.0);
  return std::acos(c) * 180.0 / kPi;
}

double legendre_p2(double cos_phi) { return 0.5 * (3.0 * cos_phi * cos_phi - 1.0); }

ForceAnisotropy force_anisotropy(const std::vector<ContactPairRecord>& contacts, ContactSet set,
                                 const AnisotropyOptions& o) {
  ForceAnisotropy r;
  if (o.bins < 1) return r;
  const std::size_t nb = static_cast<std::size_t>(o.bins);
  const double width = 180.0 / o.bins;
  r.phi_deg.resize(nb);
  for (std::size_t k = 0; k < nb; ++k) r.phi_deg[k] = (static_cast<double>(k) + 0.5) * width;
  std::vector<double> sum(nb, 0.0);
  r.count.assign(nb, 0);
  std::vector<double> p2, fn;
  for (const ContactPairRecord& c : contacts) {
    if (!in_contact_set(c, set, o.generation_limit)) continue;
    const double phi = zenith_angle_deg(c.normal);
    if (!std::isfinite(phi) || !std::isfinite(c.normal_force_N)) return r;
    const std::size_t k = std::min(nb - 1, static_cast<std::size_t>(std::floor(phi / width)));
    sum[k] += c.normal_force_N;
    ++r.count[k];
    p2.push_back(legendre_p2(std::cos(phi * kPi / 180.0)));
    fn.push_back(c.normal_force_N);
  }
  r.contacts = static_cast<int>(fn.size());
  double total = 0.0;
  for (double f : fn) total += f;
  if (r.contacts > 0) r.mean_force_N = total / r.contacts;
  r.mean_force_N_bin.assign(nb, kNaN);
  r.normalised.assign(nb, kNaN);
  double top = -stats::kInfinity;
  for (std::size_t k = 0; k < nb; ++k)
    if (r.count[k] > 0) {
      r.mean_force_N_bin[k] = sum[k] / r.count[k];  // Eq. (5)
      top = std::max(top, r.mean_force_N_bin[k]);
    }
  for (std::size_t k = 0; k < nb; ++k)
    if (r.count[k] > 0 && top > 0.0) r.normalised[k] = r.mean_force_N_bin[k] / top;  // Eq. (6)
  if (r.contacts < 3) {
    r.status = Status::kTooFewPoints;
    return r;
  }
  r.line = stats::fit_line(p2, fn, o.confidence);
  if (r.line.status != Status::kOk) {
    r.status = r.line.status;
    return r;
  }
  const double a = r.line.intercept, b = r.line.slope;
  if (!(std::fabs(a) > 0.0)) {
    r.status = Status::kDegenerate;
    return r;
  }
  r.f0_N = a;
  r.a_n = b / a;
  // Delta method for b / a: var = var(b)/a^2 + b^2 var(a)/a^4 - 2 b cov(a, b)/a^3.
  const double var = r.line.se_slope * r.line.se_slope / (a * a) +
                     b * b * r.line.se_intercept * r.line.se_intercept / (a * a * a * a) -
                     2.0 * b * r.line.cov_intercept_slope / (a * a * a);
  r.se_a_n = std::sqrt(std::max(0.0, var));
  const double zq = stats::normal_two_sided_quantile(o.confidence);
  r.ci_a_n = {r.a_n - zq * r.se_a_n, r.a_n + zq * r.se_a_n};
  r.status = Status::kOk;
  return r;
}

// ---------------------------------------------------------------- force chains

ForceChains force_chains(const Snapshot& s, const ForceChainOptions& o) {
  ForceChains r;
  if (!(o.strong_factor >= 0.0) || !std::isfinite(o.strong_factor)) return r;
  // Threshold from every grain-grain contact of the snapshot.
  double total = 0.0;
  int grain_contacts = 0;
  for (const ContactPairRecord& c : s.contacts) {
    if (!std::isfinite(c.normal_force_N)) return r;
    if (is_wall_id(c.id_a) || is_wall_id(c.id_b)) continue;
    total += c.normal_force_N;
    ++grain_contacts;
  }
  // Vertices: grains of the set (from the fragment table), then the two plates.
  std::unordered_map<std::int64_t, std::size_t> vertex;
  for (const FragmentRecord& f : s.fragments)
    if (f.generation >= 0 && f.generation < o.generation_limit) vertex.emplace(f.id, vertex.size());
  r.nodes = static_cast<int>(vertex.size());
  if (grain_contacts == 0 || r.nodes == 0) {
    r.status = Status::kTooFewPoints;
    return r;
  }
  r.threshold_N = o.strong_factor * total / grain_contacts;
  const std::size_t bottom = vertex.size(), top = vertex.size() + 1;
  using Graph = boost::adjacency_list<boost::vecS, boost::vecS, boost::undirectedS>;
  Graph with_plates(vertex.size() + 2), grains_only(vertex.size());
  for (const ContactPairRecord& c : s.contacts) {
    if (!(c.normal_force_N > r.threshold_N)) continue;
    const bool wa = is_wall_id(c.id_a), wb = is_wall_id(c.id_b);
    if (wa && wb) continue;
    if (wa || wb) {
      const std::int64_t wall = wa ? c.id_a : c.id_b, grain = wa ? c.id_b : c.id_a;
      const auto it = vertex.find(grain);
      if (it == vertex.end()) continue;
      if (wall == kBottomPlate) {
        boost::add_edge(it->second, bottom, with_plates);
        ++r.bottom_links;
      } else if (wall == kTopPlate) {
        boost::add_edge(it->second, top, with_plates);
        ++r.top_links;
      }
      continue;  // the cylinder is not a node: Fig. 9 asks for chains between the plates
    }
    const auto ia = vertex.find(c.id_a), ib = vertex.find(c.id_b);
    if (ia == vertex.end() || ib == vertex.end()) continue;
    boost::add_edge(ia->second, ib->second, with_plates);
    boost::add_edge(ia->second, ib->second, grains_only);
    ++r.strong_edges;
  }
  std::vector<int> comp(boost::num_vertices(with_plates));
  boost::connected_components(with_plates, comp.data());
  r.spans = comp[bottom] == comp[top];
  if (r.spans)
    for (std::size_t v = 0; v < vertex.size(); ++v) r.spanning_cluster += comp[v] == comp[bottom];
  std::vector<int> gcomp(boost::num_vertices(grains_only));
  const int n_comp = boost::connected_components(grains_only, gcomp.data());
  std::vector<int> size(static_cast<std::size_t>(n_comp), 0);
  for (int c : gcomp) ++size[static_cast<std::size_t>(c)];
  r.largest_cluster = size.empty() ? 0 : *std::max_element(size.begin(), size.end());
  r.largest_cluster_fraction = static_cast<double>(r.largest_cluster) / r.nodes;
  r.status = Status::kOk;
  return r;
}

// ---------------------------------------------------------------- mechanics

double interpolate_series(const std::vector<TimeRow>& series, double t_s, double TimeRow::*column) {
  if (series.empty() || !std::isfinite(t_s)) return kNaN;
  if (t_s <= series.front().t_s) return series.front().*column;
  if (t_s >= series.back().t_s) return series.back().*column;
  const auto it = std::upper_bound(series.begin(), series.end(), t_s,
                                   [](double t, const TimeRow& row) { return t < row.t_s; });
  const TimeRow& b = *it;
  const TimeRow& a = *(it - 1);
  const double span = b.t_s - a.t_s;
  if (!(span > 0.0)) return b.*column;
  const double w = (t_s - a.t_s) / span;
  return (1.0 - w) * (a.*column) + w * (b.*column);
}

Mechanics mechanics(const RunRecord& r) {
  Mechanics m;
  if (r.series.empty()) {
    m.status = Status::kTooFewPoints;
    return m;
  }
  for (const TimeRow& row : r.series)
    if (!std::isfinite(row.t_s) || !std::isfinite(row.load_N) || !std::isfinite(row.u_z_m)) return m;
  const TimeRow& last = r.series.back();
  m.start_height_m = r.plate_start_height_m > 0.0 ? r.plate_start_height_m : r.series.front().h_m + r.series.front().u_z_m;
  m.final_u_z_m = r.final_u_z_m != 0.0 ? r.final_u_z_m : last.u_z_m;
  m.final_load_N = last.load_N;
  for (const Snapshot& s : r.snapshots) m.final_load_N = std::max(m.final_load_N, s.load_N);
  if (!(m.start_height_m > 0.0) || !std::isfinite(m.start_height_m)) {
    m.status = Status::kDegenerate;
    return m;
  }
  m.final_strain = m.final_u_z_m / m.start_height_m;
  if (r.first_break) {
    m.fractured = true;
    m.first_fracture_load_N = interpolate_series(r.series, r.first_break->time_s, &TimeRow::load_N);
    // Displacement control has no applied load; the plate's reaction is the load there.
    if (!(m.first_fracture_load_N > 0.0)) m.first_fracture_load_N = r.first_break->top_force_N;
    m.first_fracture_u_z_m = interpolate_series(r.series, r.first_break->time_s, &TimeRow::u_z_m);
    m.first_fracture_strain = m.first_fracture_u_z_m / m.start_height_m;
  }
  m.status = Status::kOk;
  return m;
}

}  // namespace crush::validation::packed_bed
