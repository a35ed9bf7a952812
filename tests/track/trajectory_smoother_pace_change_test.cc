// The offline smoother's changing-pace dynamics (TrajectorySmootherOptions::
// pace_change_min_gain): a walker who starts from standing, and a steady walk.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "llctrack/track/trajectory_smoother.h"
#include "smoother_test_walk.h"

namespace llctrack {
namespace {

using testing::kDt;
using testing::KnownStart;
using testing::MeanHorizontalDistance;
using testing::Observe;
using testing::ObserveTrack;
using testing::StartAt;
using testing::TruePelvis;

// A walker who starts from standing: still for 0.5 s, then accelerating
// to 1,300 mm/s over 1.5 s and walking on, observed with sd 100 mm along
// the ray and 10 across, from a start whose velocity prior is a walking
// one. The default dynamics hold the prior's pace and run ahead along the
// ray; the changing dynamics over the first pace_change_s, kept by their
// likelihood, follow the walker.
TEST(TrajectorySmootherTest, PaceChangeFollowsAWalkerWhoStartsFromStanding) {
  const int n = 150;
  std::vector<Eigen::Vector3d> truth;
  Eigen::Vector2d position(-2000, 5000);
  for (int f = 0; f < n; ++f) {
    truth.emplace_back(position.x(), 950, position.y());
    const double s = f * kDt;
    const double speed = s < 0.5 ? 0.0 : 1300 * std::min(1.0, (s - 0.5) / 1.5);
    position += kDt * speed * Eigen::Vector2d(std::sqrt(0.5), std::sqrt(0.5));
  }
  const std::vector<TrackedPelvis> observed = ObserveTrack(truth, 100, 10, 11);
  const TrajectoryStart start = StartAt(truth[0], Eigen::Vector2d(900, 900));
  TrajectorySmootherOptions steady;
  EXPECT_TRUE(std::isinf(steady.pace_change_min_gain));  // off by default
  TrajectorySmootherOptions changing = steady;
  changing.pace_change_min_gain = 10;
  auto mean_error = [&](const SmoothedTrajectory& smoothed) {
    return MeanHorizontalDistance(smoothed.pelvis_mm, truth);
  };
  const SmoothedTrajectory followed =
      SmoothPelvisTrajectory(observed, Eigen::Vector3d::Zero(), kDt, start, changing);
  const SmoothedTrajectory held =
      SmoothPelvisTrajectory(observed, Eigen::Vector3d::Zero(), kDt, start, steady);
  EXPECT_TRUE(followed.pace_change);
  EXPECT_GT(followed.pace_change_gain, changing.pace_change_min_gain);
  EXPECT_FALSE(held.pace_change);
  EXPECT_EQ(held.pace_change_gain, 0);
  // Within the measurements' along-ray noise, and well below the steady
  // dynamics' error.
  EXPECT_LT(mean_error(followed), 100);
  EXPECT_LT(mean_error(followed), 0.5 * mean_error(held))
      << mean_error(followed) << " vs " << mean_error(held);
}

// A steady walk observed with white noise: the changing dynamics gain too
// little, and the result is the default dynamics' exactly.
TEST(TrajectorySmootherTest, PaceChangeLeavesASteadyWalkUnchanged) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const std::vector<TrackedPelvis> observed = Observe(150, 100, 10, seed);
    TrajectorySmootherOptions steady;
    TrajectorySmootherOptions changing = steady;
    changing.pace_change_min_gain = 10;
    const SmoothedTrajectory tried =
        SmoothPelvisTrajectory(observed, Eigen::Vector3d::Zero(), kDt, KnownStart(), changing);
    const SmoothedTrajectory plain =
        SmoothPelvisTrajectory(observed, Eigen::Vector3d::Zero(), kDt, KnownStart(), steady);
    EXPECT_FALSE(tried.pace_change) << seed;
    EXPECT_LT(tried.pace_change_gain, changing.pace_change_min_gain) << seed;
    EXPECT_NE(tried.pace_change_gain, 0) << seed;
    EXPECT_EQ(tried.pelvis_mm, plain.pelvis_mm) << seed;
    EXPECT_EQ(tried.pace_mm_s, plain.pace_mm_s) << seed;
  }
}

}  // namespace
}  // namespace llctrack
