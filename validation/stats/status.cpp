#include "validation/stats/status.h"

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_errno.h>

#include <mutex>

namespace crush::stats {

std::string to_string(Status status) {
  switch (status) {
    case Status::kOk: return "ok";
    case Status::kTooFewPoints: return "too_few_points";
    case Status::kNonPositive: return "non_positive";
    case Status::kDegenerate: return "degenerate";
    case Status::kNotConverged: return "not_converged";
    case Status::kInvalidInput: return "invalid_input";
    case Status::kAtBoundary: return "at_boundary";
    case Status::kNoRoot: return "no_root";
  }
  return "unknown";
}

void ensure_gsl_error_handler_off() {
  static std::once_flag once;
  std::call_once(once, [] { gsl_set_error_handler_off(); });
}

double student_t_two_sided_quantile(double level, double dof) {
  ensure_gsl_error_handler_off();
  return gsl_cdf_tdist_Pinv(0.5 + 0.5 * level, dof);
}

double normal_two_sided_quantile(double level) {
  ensure_gsl_error_handler_off();
  return gsl_cdf_ugaussian_Pinv(0.5 + 0.5 * level);
}

}  // namespace crush::stats
