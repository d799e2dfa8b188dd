// The paired difference of a case's statistics between two rules run on the same realisations (issue 15,
// `crushbench compare-rules`): realisation i of both runs has the same scene but for the rule, hence the
// same seed and the same grains.
//
// Value: statistic(b) - statistic(a), each from the case's evaluate() on all records. Interval: a paired,
// stratified percentile bootstrap. Realisations are grouped in strata (those whose scenes differ only by
// their seed, e.g. one grain size of the strength scaling); a replicate draws, within every stratum, as many
// realisations with replacement as it holds and places the same draw in both runs, so the scatter between
// seeds, which the rules share, cancels in the difference. 2.5% and 97.5% percentiles of the replicates'
// differences; fixed generator seed, so the interval is reproducible. A stratum of one realisation adds no
// resampling variance (its interval then understates the uncertainty; the caller states it).
#pragma once

#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "validation/cases/case.h"
#include "validation/ensemble.h"

namespace crush::validation {

struct PairedDifference {
  double value = std::numeric_limits<double>::quiet_NaN();
  double ci95_lo = std::numeric_limits<double>::quiet_NaN();
  double ci95_hi = std::numeric_limits<double>::quiet_NaN();
  int replicates = 0;  // replicates where both values were finite (the interval needs half of those asked)
};

// Per statistic name of c.evaluate(). `strata[i]` is the stratum of realisation i (same size as a and b);
// a[i] and b[i] must share their seed (std::invalid_argument otherwise).
std::map<std::string, PairedDifference> paired_differences(const ValidationCase& c, Tier tier,
                                                           const std::vector<int>& strata,
                                                           const std::vector<RunRecord>& a,
                                                           const std::vector<RunRecord>& b, const Published& published,
                                                           int replicates, std::uint64_t seed);

}  // namespace crush::validation
