#include "reference/perf_profile.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace crush {

double PerformanceProfile::rho(int solver, double tau) const {
  if (problems <= 0 || solver < 0 || solver >= solvers) return 0.0;
  int count = 0;
  for (double r : ratio[static_cast<std::size_t>(solver)]) count += std::isfinite(r) && r <= tau ? 1 : 0;
  return static_cast<double>(count) / static_cast<double>(problems);
}

std::vector<double> PerformanceProfile::sorted_ratios(int solver) const {
  std::vector<double> out;
  if (solver < 0 || solver >= solvers) return out;
  for (double r : ratio[static_cast<std::size_t>(solver)]) {
    if (std::isfinite(r)) out.push_back(r);
  }
  std::sort(out.begin(), out.end());
  return out;
}

PerformanceProfile performance_profile(const std::vector<std::vector<double>>& times, double time_floor) {
  PerformanceProfile out;
  if (times.empty()) return out;
  const std::size_t ns = times.front().size();
  for (const auto& row : times) {
    if (row.size() != ns) return out;
  }
  out.problems = static_cast<int>(times.size());
  out.solvers = static_cast<int>(ns);
  const double inf = std::numeric_limits<double>::infinity();
  out.ratio.assign(ns, std::vector<double>(times.size(), inf));
  out.solved.assign(ns, 0);
  for (std::size_t p = 0; p < times.size(); ++p) {
    double best = inf;
    for (std::size_t s = 0; s < ns; ++s) {
      const double t = times[p][s];
      if (std::isfinite(t) && t >= 0.0) best = std::min(best, std::max(t, time_floor));
    }
    if (!std::isfinite(best)) {
      ++out.unsolved_by_all;
      continue;
    }
    for (std::size_t s = 0; s < ns; ++s) {
      const double t = times[p][s];
      if (std::isfinite(t) && t >= 0.0) {
        out.ratio[s][p] = std::max(t, time_floor) / best;
        ++out.solved[s];
      }
    }
  }
  return out;
}

}  // namespace crush
