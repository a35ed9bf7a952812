#include "llctrack/util/angle.h"

#include <gtest/gtest.h>

namespace llctrack {
namespace {

TEST(AngleTest, WrapAngleStaysWithinHalfATurnAndKeepsTheDirection) {
  for (double a : {-20.0, -3.5, -0.3, 0.0, 1.0, 3.0, 7.0, 40.0}) {
    const double w = WrapAngle(a);
    EXPECT_LE(std::abs(w), M_PI + 1e-12) << a;
    EXPECT_NEAR(std::cos(w), std::cos(a), 1e-12) << a;
    EXPECT_NEAR(std::sin(w), std::sin(a), 1e-12) << a;
  }
  EXPECT_NEAR(WrapAngle(2.0 * M_PI + 0.25), 0.25, 1e-12);
}

TEST(AngleTest, UnwrapNearLandsWithinHalfATurnOfTheReference) {
  for (double reference : {-9.0, -1.0, 0.0, 2.5, 12.0}) {
    for (double a : {-3.0, 0.1, 3.0}) {
      const double u = UnwrapNear(a, reference);
      EXPECT_LE(std::abs(u - reference), M_PI + 1e-12);
      EXPECT_NEAR(std::remainder(u - a, 2.0 * M_PI), 0.0, 1e-9);
    }
  }
  EXPECT_NEAR(UnwrapNear(-3.0, 3.0), 2.0 * M_PI - 3.0, 1e-12);
}

}  // namespace
}  // namespace llctrack
