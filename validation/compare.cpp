#include "validation/compare.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

namespace crush::validation {

std::map<std::string, PairedDifference> paired_differences(const ValidationCase& c, Tier tier,
                                                           const std::vector<int>& strata,
                                                           const std::vector<RunRecord>& a,
                                                           const std::vector<RunRecord>& b, const Published& published,
                                                           int replicates, std::uint64_t seed) {
  if (a.size() != b.size() || a.size() != strata.size())
    throw std::invalid_argument("paired_differences: " + std::to_string(a.size()) + " and " + std::to_string(b.size()) +
                                " records for " + std::to_string(strata.size()) + " realisations");
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].seed != b[i].seed)
      throw std::invalid_argument("paired_differences: realisation " + std::to_string(i) + " has seeds " +
                                  std::to_string(a[i].seed) + " and " + std::to_string(b[i].seed));
  std::map<std::string, PairedDifference> out;
  const CaseResult ra = c.evaluate(tier, a, published), rb = c.evaluate(tier, b, published);
  std::map<std::string, double> vb;
  for (const Statistic& s : rb.statistics) vb[s.name] = s.measured;
  for (const Statistic& s : ra.statistics) {
    const auto it = vb.find(s.name);
    if (it != vb.end()) out[s.name].value = it->second - s.measured;
  }
  // Members of each stratum, in realisation order.
  std::map<int, std::vector<std::size_t>> members;
  for (std::size_t i = 0; i < strata.size(); ++i) members[strata[i]].push_back(i);
  std::mt19937_64 gen(seed);
  std::map<std::string, std::vector<double>> diffs;
  std::vector<RunRecord> sa(a.size()), sb(b.size());
  for (int rep = 0; rep < replicates; ++rep) {
    for (const auto& [id, idx] : members) {
      std::uniform_int_distribution<std::size_t> pick(0, idx.size() - 1);
      for (std::size_t pos : idx) {
        const std::size_t q = idx[pick(gen)];
        sa[pos] = a[q];
        sb[pos] = b[q];
      }
    }
    const CaseResult xa = c.evaluate(tier, sa, published), xb = c.evaluate(tier, sb, published);
    std::map<std::string, double> mb;
    for (const Statistic& s : xb.statistics) mb[s.name] = s.measured;
    for (const Statistic& s : xa.statistics) {
      const auto it = mb.find(s.name);
      if (it == mb.end() || !out.count(s.name)) continue;
      const double d = it->second - s.measured;
      if (std::isfinite(d)) diffs[s.name].push_back(d);
    }
  }
  for (auto& [name, pd] : out) {
    std::vector<double>& v = diffs[name];
    pd.replicates = static_cast<int>(v.size());
    if (v.empty() || 2 * v.size() < static_cast<std::size_t>(replicates)) continue;
    std::sort(v.begin(), v.end());
    const auto at = [&](double q) {  // linear interpolation between order statistics
      const double x = q * static_cast<double>(v.size() - 1);
      const std::size_t lo = static_cast<std::size_t>(std::floor(x));
      const std::size_t hi = std::min(v.size() - 1, lo + 1);
      return v[lo] + (x - static_cast<double>(lo)) * (v[hi] - v[lo]);
    };
    pd.ci95_lo = at(0.025);
    pd.ci95_hi = at(0.975);
  }
  return out;
}

}  // namespace crush::validation
