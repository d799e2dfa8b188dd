#include "solver/contact/contact_types.h"

namespace crush {

const char* to_string(ContactStatus s) {
  switch (s) {
    case ContactStatus::kOk: return "ok";
    case ContactStatus::kNotConverged: return "not_converged";
    case ContactStatus::kDegenerate: return "degenerate";
    case ContactStatus::kInvalidInput: return "invalid_input";
    case ContactStatus::kMethodFailed: return "method_failed";
    case ContactStatus::kMissedOverlap: return "missed_overlap";
  }
  return "unknown";
}

const char* to_string(ContactType t) {
  switch (t) {
    case ContactType::kNone: return "none";
    case ContactType::kPoint: return "point";
    case ContactType::kLine: return "line";
    case ContactType::kArea: return "area";
  }
  return "unknown";
}

}  // namespace crush
