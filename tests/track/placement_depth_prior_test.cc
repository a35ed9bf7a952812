#include "llctrack/track/placement_depth_prior.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "llctrack/util/error.h"

namespace llctrack {
namespace {

constexpr double kDt = 1.0 / 30;

// A walker at 1300 mm/s towards a camera 6 m away, placed with 150 mm of
// noise along each axis: the prior's distance at the last frame is the
// true one within its sd (the line's prediction sd: 150 mm x 2 / sqrt(61)
// = 38 mm with the 50 mm floor), far closer than one placement.
TEST(PlacementDepthPriorTest, TheFitFollowsAWalkerTheSamplesScatterAbout) {
  PlacementDepthPriorOptions options;
  options.enabled = true;
  PlacementDepthPrior prior(options, kDt);
  const Eigen::Vector3d camera(0, 1350, 0);
  const Eigen::Vector3d start(500, 900, 6000);
  const Eigen::Vector3d velocity(-200, 0, -1285);  // mm/s
  std::mt19937_64 rng(4);
  std::normal_distribution<double> noise(0.0, 150.0);
  prior.Reset(10, start);
  EXPECT_FALSE(prior.At(10, camera));  // one sample
  double worst = 0;
  for (int f = 11; f <= 100; ++f) {
    const Eigen::Vector3d truth = start + velocity * ((f - 10) * kDt);
    prior.Add(f, truth + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
    const std::optional<DepthPrior> p = prior.At(f, camera);
    ASSERT_TRUE(p);
    EXPECT_EQ(p->camera_center_mm, camera);
    if (f >= 40) worst = std::max(worst, std::abs(p->distance_mm - (truth - camera).norm()));
  }
  EXPECT_LT(worst, 100.0);
  // The window holds the last 61 frames (2 s): the sd is the formula's.
  const double sd = std::sqrt(50.0 * 50 + 150.0 * 150 * (1.0 / 61 + 30.0 * 30 / 18910));
  EXPECT_NEAR(prior.At(100, camera)->sd_mm, sd, 1e-9);
  // Extrapolated 30 frames on, the fit is less certain.
  EXPECT_GT(prior.At(130, camera)->sd_mm, 2 * sd);
}

TEST(PlacementDepthPriorTest, TwoSamplesGiveTheirLineAndOffGivesNone) {
  PlacementDepthPriorOptions options;
  options.enabled = true;
  options.floor_sd_mm = 0;
  PlacementDepthPrior prior(options, kDt);
  const Eigen::Vector3d camera = Eigen::Vector3d::Zero();
  prior.Reset(0, Eigen::Vector3d(0, 0, 5000));
  prior.Add(1, Eigen::Vector3d(0, 0, 4900));
  // The line through both, at frame 3: 4700 mm; sd 150 x sqrt(1/2 + 2.5^2 / 0.5).
  const std::optional<DepthPrior> p = prior.At(3, camera);
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->distance_mm, 4700, 1e-9);
  EXPECT_NEAR(p->sd_mm, 150 * std::sqrt(0.5 + 2.5 * 2.5 / 0.5), 1e-9);
  // Beyond the window (60 frames) both samples have left it.
  EXPECT_FALSE(prior.At(70, camera));

  options.enabled = false;
  PlacementDepthPrior off(options, kDt);
  off.Reset(0, Eigen::Vector3d(0, 0, 5000));
  off.Add(1, Eigen::Vector3d(0, 0, 4900));
  EXPECT_FALSE(off.At(1, camera));
  EXPECT_FALSE(off.enabled());
}

TEST(PlacementDepthPriorTest, InvalidOptionsAreErrors) {
  PlacementDepthPriorOptions options;
  options.placement_sd_mm = 0;
  EXPECT_THROW(PlacementDepthPrior(options, kDt), Error);
  options = PlacementDepthPriorOptions();
  options.floor_sd_mm = -1;
  std::string error;
  EXPECT_FALSE(options.Check(&error));
  EXPECT_NE(error.find("floor_sd_mm"), std::string::npos);
  options = PlacementDepthPriorOptions();
  options.window_s = std::nan("");
  EXPECT_FALSE(options.Check(&error));
}

}  // namespace
}  // namespace llctrack
