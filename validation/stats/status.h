// Shared vocabulary of crush::stats: the status every result carries, a closed interval, and the switch
// that stops GSL from aborting the process on an error.
//
// Every function of this library returns a plain result struct whose first member is a Status. Numbers in a
// result whose status is not kOk are unspecified (they are set to NaN where that is cheap, but callers must
// branch on the status, never on the numbers).
#pragma once

#include <limits>
#include <string>

namespace crush::stats {

enum class Status {
  kOk,
  kTooFewPoints,   // fewer points than the method needs (e.g. a line needs 3 for standard errors)
  kNonPositive,    // a log-based method met x <= 0 (or a scale/x_min <= 0)
  kDegenerate,     // the data carry no information for the estimate (all x equal, zero variance, ...)
  kNotConverged,   // an iterative solver (root finder, minimiser) did not meet its tolerance
  kInvalidInput,   // NaN/inf, mismatched array sizes, negative weights, bad options
  kAtBoundary,     // the optimum lies on the edge of the allowed search range (the value there is returned)
  kNoRoot,         // a likelihood equation has no root in the admissible range (the MLE does not exist)
};

std::string to_string(Status status);

// A closed interval [lo, hi], typically a confidence interval.
struct Interval {
  double lo = std::numeric_limits<double>::quiet_NaN();
  double hi = std::numeric_limits<double>::quiet_NaN();
  bool contains(double v) const { return v >= lo && v <= hi; }
  double width() const { return hi - lo; }
};

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Turns GSL's default error handler (which calls abort()) off, once per process. Every function of this
// library that calls GSL calls this first and checks GSL's return codes itself.
void ensure_gsl_error_handler_off();

// Two-sided quantiles used for confidence intervals: Student t with `dof` degrees of freedom and the
// standard normal, for a central interval of probability `level` (e.g. 0.95 -> the 0.975 quantile).
double student_t_two_sided_quantile(double level, double dof);
double normal_two_sided_quantile(double level);

}  // namespace crush::stats
