// Dolan-More performance profiles (E. D. Dolan and J. J. More, "Benchmarking optimization software with
// performance profiles", Math. Program. 91, 201-213, 2002), as the FCLIB study (Acary, Bremond & Huber
// 2018) draws them.
//
// For problems p and solvers s with times t_ps (only where s solved p): the ratio
//   r_ps = t_ps / min_s' t_ps'          (over the solvers that solved p)
// and r_ps = +inf where s did not solve p (every ratio of a problem that no solver solved is +inf).
// The profile of s is rho_s(tau) = |{p : r_ps <= tau}| / n_p, the fraction of all n_p problems that s
// solved within tau times the best time; rho_s(1) is the fraction it was fastest on (ties count for every
// tied solver), rho_s(inf) the fraction it solved. Problems that no solver solved stay in n_p, so the
// curves can end below 1.
#pragma once

#include <vector>

namespace crush {

struct PerformanceProfile {
  int problems = 0;
  int solvers = 0;
  std::vector<std::vector<double>> ratio;   // [solver][problem]; +inf where the solver did not solve it
  std::vector<int> solved;                  // per solver
  int unsolved_by_all = 0;

  // rho_s(tau) for tau >= 1 (0 when there is no problem); a failure never counts, even at tau = +inf.
  double rho(int solver, double tau) const;
  // The finite ratios of a solver in ascending order: the steps of rho_s (rho jumps by 1/n_p at each).
  std::vector<double> sorted_ratios(int solver) const;
};

// times[p][s]: the seconds solver s needed on problem p when it solved it (finite and >= 0); NaN, +inf or
// a negative number means it did not. Every row must have the same length (the
// number of solvers); a ragged table gives an empty profile. Times below `time_floor` are raised to it
// (a solve faster than the clock's resolution must not make a division by zero).
PerformanceProfile performance_profile(const std::vector<std::vector<double>>& times, double time_floor = 1e-9);

}  // namespace crush
