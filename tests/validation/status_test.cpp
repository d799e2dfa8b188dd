#include "validation/stats/status.h"

#include "validation/stats/stats.h"  // the umbrella header must compile on its own

#include <gsl/gsl_errno.h>
#include <gsl/gsl_sf_log.h>
#include <gtest/gtest.h>

#include <set>
#include <string>

namespace crush::stats {
namespace {

TEST(StatsStatus, EveryStatusHasADistinctName) {
  const Status all[] = {Status::kOk,          Status::kTooFewPoints, Status::kNonPositive, Status::kDegenerate,
                        Status::kNotConverged, Status::kInvalidInput, Status::kAtBoundary,  Status::kNoRoot};
  std::set<std::string> names;
  for (Status s : all) {
    const std::string name = to_string(s);
    EXPECT_NE(name, "unknown");
    names.insert(name);
  }
  EXPECT_EQ(names.size(), std::size(all));
  EXPECT_EQ(to_string(Status::kOk), "ok");
}

TEST(StatsStatus, GslErrorsReturnCodesInsteadOfAborting) {
  ensure_gsl_error_handler_off();
  ensure_gsl_error_handler_off();  // idempotent
  gsl_sf_result r;
  // ln(-1) is a domain error: with the default handler this would abort the test program.
  EXPECT_EQ(gsl_sf_log_e(-1.0, &r), GSL_EDOM);
}

TEST(StatsStatus, TwoSidedQuantilesMatchTables) {
  // Textbook values: z_0.975 = 1.959964, t_0.975(3) = 3.182446, t_0.975(10) = 2.228139.
  EXPECT_NEAR(normal_two_sided_quantile(0.95), 1.959964, 1e-6);
  EXPECT_NEAR(student_t_two_sided_quantile(0.95, 3.0), 3.182446, 1e-6);
  EXPECT_NEAR(student_t_two_sided_quantile(0.95, 10.0), 2.228139, 1e-6);
}

TEST(StatsStatus, IntervalContainsItsEnds) {
  const Interval i{1.0, 2.0};
  EXPECT_TRUE(i.contains(1.0));
  EXPECT_TRUE(i.contains(2.0));
  EXPECT_FALSE(i.contains(2.5));
  EXPECT_DOUBLE_EQ(i.width(), 1.0);
  EXPECT_FALSE(Interval{}.contains(0.0));  // the default (NaN) interval contains nothing
}

}  // namespace
}  // namespace crush::stats
