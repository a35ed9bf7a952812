#include "llctrack/track/online_heading_guide.h"

#include <gtest/gtest.h>

#include <cmath>

#include "llctrack/util/error.h"
#include "toy_problem.h"

namespace llctrack {
namespace {

constexpr double kDt = 1.0 / 30;

// Frame t of a straight walk at `speed_mm_s` along heading `travel_rad`
// (x = sin, z = cos: the toy dynamics walk along +z at heading 0).
Eigen::Vector3d Walk(int t, double travel_rad, double speed_mm_s) {
  return Eigen::Vector3d(std::sin(travel_rad), 0, std::cos(travel_rad)) * speed_mm_s * kDt * t +
         Eigen::Vector3d(100, 950, -3000);
}

TEST(OnlineHeadingGuideTest, AgreeingHeadingNeverTriggers) {
  OnlineHeadingGuide guide({}, testing::ToyWalkerDynamics(kDt), kDt);
  for (int t = 0; t < 100; ++t) {
    guide.Add(Walk(t, 0.7, 1400), 0.7 + 0.1 * std::sin(t));  // within 0.1 rad of the travel
    EXPECT_FALSE(guide.NextHeading().has_value()) << t;
  }
  EXPECT_FALSE(guide.triggered());
  EXPECT_GT(guide.max_disagreement_rad(), 0.0);
  EXPECT_LE(guide.max_disagreement_rad(), 0.1 + 1e-12);
}

TEST(OnlineHeadingGuideTest, TriggersAfterTheWindowAndGuidesAlongTheTravel) {
  const HeadingGuideOptions options;  // half_window 8, trigger_window 10, 20 degrees
  OnlineHeadingGuide guide(options, testing::ToyWalkerDynamics(kDt), kDt);
  // The tracker faces 30 degrees off the travel: the first travel heading
  // is frame 2 half_window's, and trigger_window of them trigger.
  const int first_triggered = 2 * options.half_window + options.trigger_window - 1;
  for (int t = 0; t < 60; ++t) {
    guide.Add(Walk(t, -1.2, 1400), -1.2 + 30 * M_PI / 180);
    ASSERT_EQ(guide.triggered(), t >= first_triggered) << t;
    if (t >= first_triggered) {
      ASSERT_TRUE(guide.NextHeading().has_value()) << t;
      EXPECT_NEAR(*guide.NextHeading(), -1.2, 1e-9) << t;
    }
  }
  EXPECT_NEAR(guide.max_disagreement_rad(), 30 * M_PI / 180, 1e-9);
  // Once triggered it stays, guiding along the last travel; standing still
  // gives no travel and so no heading.
  for (int t = 0; t < 2 * options.half_window + 1; ++t) guide.Add(Walk(59, -1.2, 1400), -1.2);
  EXPECT_TRUE(guide.triggered());
  EXPECT_FALSE(guide.NextHeading().has_value());
}

TEST(OnlineHeadingGuideTest, SlowerThanMinSpeedHasNoTravel) {
  HeadingGuideOptions options;
  options.min_speed_mm_s = 300;
  OnlineHeadingGuide guide(options, testing::ToyWalkerDynamics(kDt), kDt);
  for (int t = 0; t < 60; ++t) guide.Add(Walk(t, 0.3, 250), 2.0);
  EXPECT_FALSE(guide.triggered());
  EXPECT_EQ(guide.max_disagreement_rad(), 0.0);
}

TEST(OnlineHeadingGuideTest, BadOptionsThrow) {
  HeadingGuideOptions options;
  options.half_window = 0;
  EXPECT_THROW(OnlineHeadingGuide(options, testing::ToyWalkerDynamics(kDt), kDt), Error);
}

}  // namespace
}  // namespace llctrack
