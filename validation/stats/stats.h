// crush::stats: the statistics behind the checks of the paper's published numbers (Iliev, Wittel & Herrmann,
// PRE 99, 012904, 2019), on GSL. Pure computation, no I/O. Every fit returns a plain struct with a Status.
//
//   status.h            Status, to_string, Interval, ensure_gsl_error_handler_off, t / normal quantiles
//   linear_fit.h        fit_line (+ weighted), fit_power_law_loglog (Fig. 3), fit_exponential (Figs. 5, 12)
//   descriptive.h       mean_std, quantile, weighted_ecdf, cumulative_volume_fraction (Figs. 6(a), 11(a))
//   goodness_of_fit.h   ks_test (+ weighted, two-sample), anderson_darling_test, ..._normal_estimated
//   lognormal.h         fit_lognormal (+ weighted, truncated), lognormal_ks_test, lognormal_ad_test_estimated
//   power_law.h         fit_power_law (MLE, optional x_max), fit_power_law_select_xmin,
//                       fit_power_law_log_binned (the paper's Fig. 11(b) method)
//   model_comparison.h  compare_lognormal_power_law (Vuong's test)
//   data_collapse.h     fit_collapse_exponent (Fig. 6(c), 6(d): gamma)
//   weibull.h           fit_weibull (strength modulus m)
//   stats_tolerances.h  every tolerance and iteration cap
#pragma once

#include "validation/stats/data_collapse.h"
#include "validation/stats/descriptive.h"
#include "validation/stats/goodness_of_fit.h"
#include "validation/stats/linear_fit.h"
#include "validation/stats/lognormal.h"
#include "validation/stats/model_comparison.h"
#include "validation/stats/power_law.h"
#include "validation/stats/stats_tolerances.h"
#include "validation/stats/status.h"
#include "validation/stats/weibull.h"
