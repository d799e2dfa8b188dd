// The validation cases, in report order. A new case is one file defining its make_*_case() plus one line here.
#include "validation/cases/case.h"

namespace crush::validation {

std::unique_ptr<ValidationCase> make_strength_scaling_case();
std::unique_ptr<ValidationCase> make_single_grain_case();
std::unique_ptr<ValidationCase> make_packed_bed_case();

std::vector<std::unique_ptr<ValidationCase>> make_cases() {
  std::vector<std::unique_ptr<ValidationCase>> cases;
  cases.push_back(make_strength_scaling_case());
  cases.push_back(make_single_grain_case());
  cases.push_back(make_packed_bed_case());
  return cases;
}

}  // namespace crush::validation
