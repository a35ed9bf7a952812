#include "llctrack/track/pose_smoother.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "llctrack/util/error.h"

namespace llctrack {
namespace {

// A pose whose two joint angles and heading are the given values.
PoseState Pose(double a, double b, double heading) {
  PoseState pose;
  pose.pelvis_mm = Eigen::Vector3d(1, 2, 3);
  pose.heading_rad = heading;
  pose.y = Eigen::Vector2d(a, b);
  return pose;
}

// The kernel written out: sum_j w(i - j) x_j / sum_j w(i - j) over |i - j| <=
// ceil(3 sd), j inside the run.
double BruteForce(const std::vector<double>& x, int i, double sd_frames) {
  const int radius = static_cast<int>(std::ceil(3 * sd_frames));
  double sum = 0, weight = 0;
  for (int j = 0; j < static_cast<int>(x.size()); ++j) {
    if (std::abs(i - j) > radius) continue;
    const double w = std::exp(-0.5 * std::pow((i - j) / sd_frames, 2));
    sum += w * x[j];
    weight += w;
  }
  return sum / weight;
}

TEST(PoseSmoother, MatchesTheKernelWrittenOutAndKeepsThePelvis) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0, 0.1);
  std::vector<double> a;
  std::vector<PoseState> poses;
  for (int f = 0; f < 40; ++f) {
    a.push_back(std::sin(0.3 * f) + noise(rng));
    poses.push_back(Pose(a.back(), 0.5, 0.0));
  }
  PoseSmootherOptions options;
  options.sd_s = 0.1;
  const double fps = 25;
  SmoothPoses(options, fps, std::vector<bool>(poses.size(), true), &poses);
  for (int f = 0; f < 40; ++f) {
    EXPECT_NEAR(poses[f].y[0], BruteForce(a, f, options.sd_s * fps), 1e-12) << f;
    EXPECT_NEAR(poses[f].y[1], 0.5, 1e-12);
    EXPECT_EQ(poses[f].pelvis_mm, Eigen::Vector3d(1, 2, 3));
  }
}

TEST(PoseSmoother, ReducesJitterAroundASmoothMotion) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0, 0.15);
  std::vector<PoseState> poses;
  std::vector<double> truth;
  for (int f = 0; f < 90; ++f) {
    truth.push_back(0.5 * std::sin(2 * M_PI * f / 30.0));  // a one-second gait cycle
    poses.push_back(Pose(truth.back() + noise(rng), 0, 0));
  }
  double before = 0, after = 0;
  for (int f = 0; f < 90; ++f) before += std::abs(poses[f].y[0] - truth[f]);
  SmoothPoses({}, 30, std::vector<bool>(poses.size(), true), &poses);
  for (int f = 0; f < 90; ++f) after += std::abs(poses[f].y[0] - truth[f]);
  EXPECT_LT(after, 0.75 * before);
}

TEST(PoseSmoother, UnwrapsTheHeadingThroughPlusMinusPi) {
  // A walker turning steadily through pi: the wrapped headings jump by 2 pi.
  std::vector<PoseState> poses;
  for (int f = 0; f < 30; ++f) {
    poses.push_back(Pose(0, 0, std::remainder(M_PI - 0.5 + 0.033 * f, 2 * M_PI)));
  }
  const std::vector<PoseState> tracked = poses;
  SmoothPoses({}, 30, std::vector<bool>(poses.size(), true), &poses);
  // A linear turn is kept by a symmetric kernel away from the run's ends
  // (the default kernel reaches ceil(3 sd) = 7 frames).
  for (int f = 7; f < 23; ++f) {
    EXPECT_NEAR(std::remainder(poses[f].heading_rad - tracked[f].heading_rad, 2 * M_PI), 0, 1e-9)
        << f;
    EXPECT_LE(std::abs(poses[f].heading_rad), M_PI);
  }
}

TEST(PoseSmoother, LeavesUnmeasuredFramesAloneAndNeverSmoothsAcrossThem) {
  std::vector<PoseState> poses;
  for (int f = 0; f < 20; ++f) poses.push_back(Pose(f < 10 ? 0.0 : 1.0, 0, 0));
  std::vector<bool> measured(20, true);
  measured[10] = false;
  poses[10] = Pose(7, 7, 2);
  PoseSmootherOptions options;
  options.sd_s = 0.2;
  SmoothPoses(options, 30, measured, &poses);
  for (int f = 0; f < 20; ++f) {
    if (f == 10) {
      EXPECT_EQ(poses[f].y[0], 7);
      EXPECT_EQ(poses[f].heading_rad, 2);
    } else {
      EXPECT_NEAR(poses[f].y[0], f < 10 ? 0.0 : 1.0, 1e-12) << f;
    }
  }
}

TEST(PoseSmoother, ZeroSdAndHeadingOffKeepWhatTheySay) {
  std::vector<PoseState> poses = {Pose(0, 0, 0), Pose(1, 1, 1), Pose(0, 0, 0)};
  const std::vector<PoseState> tracked = poses;
  PoseSmootherOptions off;
  off.sd_s = 0;
  SmoothPoses(off, 30, {true, true, true}, &poses);
  for (size_t f = 0; f < poses.size(); ++f) EXPECT_EQ(poses[f].y, tracked[f].y);
  PoseSmootherOptions y_only;
  y_only.heading = false;
  SmoothPoses(y_only, 30, {true, true, true}, &poses);
  EXPECT_LT(poses[1].y[0], 1.0);
  EXPECT_EQ(poses[1].heading_rad, 1.0);
}

TEST(PoseSmoother, RejectsBadOptionsAndSizes) {
  std::vector<PoseState> poses = {Pose(0, 0, 0), Pose(1, 1, 1)};
  PoseSmootherOptions bad;
  bad.sd_s = -1;
  EXPECT_THROW(SmoothPoses(bad, 30, {true, true}, &poses), Error);
  EXPECT_THROW(SmoothPoses({}, 0, {true, true}, &poses), Error);
  EXPECT_THROW(SmoothPoses({}, 30, {true}, &poses), Error);
  poses[1].y = Eigen::Vector3d::Zero();
  EXPECT_THROW(SmoothPoses({}, 30, {true, true}, &poses), Error);
}

}  // namespace
}  // namespace llctrack
