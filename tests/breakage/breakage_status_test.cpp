#include "solver/breakage/breakage_status.h"

#include <set>
#include <string>

#include <gtest/gtest.h>

namespace crush {
namespace {

TEST(BreakageStatus, EveryStatusHasADistinctName) {
  std::set<std::string> names;
  const int last = static_cast<int>(kLastBreakageStatus);
  for (int i = 0; i <= last; ++i) {
    const std::string n = to_string(static_cast<BreakageStatus>(i));
    EXPECT_NE(n, "unknown") << i;
    EXPECT_TRUE(names.insert(n).second) << "duplicate name " << n;
  }
  EXPECT_STREQ(to_string(BreakageStatus::kOk), "ok");
  EXPECT_STREQ(to_string(static_cast<BreakageStatus>(last + 1)), "unknown");
}

}  // namespace
}  // namespace crush
