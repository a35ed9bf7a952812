#include "llctrack/util/check_failure.h"

#include <gtest/gtest.h>

namespace llctrack {
namespace {

// A check in the documented shape: the first rule that fails is the one reported.
struct Range {
  int low = 0;
  int high = 1;
  bool Check(std::string* error) const {
    const CheckFailure fail(error, "range: ");
    if (low < 0) return fail("low must be >= 0 (got " + std::to_string(low) + ")");
    if (high <= low) return fail("high must exceed low");
    return true;
  }
};

TEST(CheckFailureTest, ReportsTheFirstFailedRuleWithThePrefix) {
  std::string error;
  EXPECT_FALSE((Range{-1, -5}.Check(&error)));
  EXPECT_EQ(error, "range: low must be >= 0 (got -1)");
  EXPECT_FALSE((Range{3, 3}.Check(&error)));
  EXPECT_EQ(error, "range: high must exceed low");
}

TEST(CheckFailureTest, APassingCheckLeavesTheMessageAlone) {
  std::string error = "earlier";
  EXPECT_TRUE((Range{0, 2}.Check(&error)));
  EXPECT_EQ(error, "earlier");
}

TEST(CheckFailureTest, ANullOutParameterGivesOnlyTheVerdict) {
  EXPECT_FALSE((Range{5, 1}.Check(nullptr)));
  EXPECT_TRUE((Range{1, 5}.Check(nullptr)));
}

TEST(CheckFailureTest, WithoutAPrefixTheMessageIsStoredAsGiven) {
  std::string error;
  const CheckFailure fail(&error);
  EXPECT_FALSE(fail("count must be >= 1"));
  EXPECT_EQ(error, "count must be >= 1");
}

TEST(CheckFailureTest, PartsAreWrittenAsAnOstreamWritesThem) {
  const double width = 0.25;
  const int count = -3;
  std::ostringstream expected;
  expected << "width " << width << ", count " << count << ", " << 1e-7;
  std::string error;
  EXPECT_FALSE(CheckFailure(&error)("width ", width, ", count ", count, ", ", 1e-7));
  EXPECT_EQ(error, expected.str());
  EXPECT_EQ(error, "width 0.25, count -3, 1e-07");
}

}  // namespace
}  // namespace llctrack
