#include "llctrack/mocap/resample.h"

#include <gtest/gtest.h>

#include <cmath>

#include "llctrack/mocap/asf_amc.h"
#include "llctrack/util/error.h"
#include "test_paths.h"

namespace llctrack {
namespace {

using testing::AssetPath;

Eigen::Matrix3d AxisAngle(int axis, double degrees) {
  return Eigen::AngleAxisd(degrees * M_PI / 180, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
}

// A root with 6 channels, a 3-dof joint with an axis pre-rotation and a
// 1-dof joint, with `frames` set by the caller.
Motion SmallMotion(double fps, const std::vector<std::vector<double>>& rows) {
  Motion motion;
  motion.fps = fps;
  Joint root;
  root.name = "root";
  root.channels = {ChannelType::kXPosition, ChannelType::kYPosition, ChannelType::kZPosition,
                   ChannelType::kZRotation, ChannelType::kYRotation, ChannelType::kXRotation};
  Joint hip;
  hip.name = "hip";
  hip.parent = 0;
  hip.offset_mm = Eigen::Vector3d(100, 0, 0);
  hip.axis_from_rest = AxisAngle(2, 20);
  hip.channels = {ChannelType::kZRotation, ChannelType::kYRotation, ChannelType::kXRotation};
  Joint knee;
  knee.name = "knee";
  knee.parent = 1;
  knee.offset_mm = Eigen::Vector3d(0, -400, 0);
  knee.channels = {ChannelType::kXRotation};
  knee.end_site_mm = Eigen::Vector3d(0, -400, 0);
  motion.skeleton.joints = {root, hip, knee};
  motion.frames.resize(rows.size(), 10);
  for (size_t f = 0; f < rows.size(); ++f)
    for (int c = 0; c < 10; ++c) motion.frames(f, c) = rows[f][c];
  return motion;
}

TEST(ResampleMotion, Cmu120To30PicksEveryFourthFrame) {
  const Motion motion = ReadAsfAmc(AssetPath("cmu/amc/07/07_01.amc"));
  ASSERT_EQ(motion.NumFrames(), 316);
  const Motion resampled = ResampleMotion(motion, 30);
  EXPECT_EQ(resampled.fps, 30.0);
  ASSERT_EQ(resampled.NumFrames(), 79);
  for (int k = 0; k < resampled.NumFrames(); ++k)
    EXPECT_TRUE(resampled.frames.row(k) == motion.frames.row(4 * k)) << k;
}

TEST(ResampleMotion, FrameCountIsCeiling) {
  Motion motion = SmallMotion(120, std::vector<std::vector<double>>(317, std::vector<double>(10)));
  EXPECT_EQ(ResampleMotion(motion, 30).NumFrames(), 80);  // ceil(317 / 4)
  EXPECT_EQ(ResampleMotion(motion, 120).NumFrames(), 317);
  EXPECT_EQ(ResampleMotion(motion, 240).NumFrames(), 634);
  motion.frames.resize(0, 10);
  EXPECT_EQ(ResampleMotion(motion, 30).NumFrames(), 0);
}

TEST(ResampleMotion, InterpolatesTranslationsLinearlyAndRotationsBySlerp) {
  const Motion motion = SmallMotion(
      30, {{0, 0, 0, 0, 0, 0, 10, 20, 30, 10}, {30, 60, -90, 90, 0, 0, 40, -30, 60, 50}});
  const Motion up = ResampleMotion(motion, 120);  // 4 output frames per source frame
  ASSERT_EQ(up.NumFrames(), 8);
  const double w = 0.25;  // output frame 1
  EXPECT_NEAR(up.frames(1, 0), 7.5, 1e-12);
  EXPECT_NEAR(up.frames(1, 1), 15, 1e-12);
  EXPECT_NEAR(up.frames(1, 2), -22.5, 1e-12);
  // Root: rotation about Z only, slerp = linear in the angle.
  EXPECT_NEAR(up.frames(1, 3), 22.5, 1e-9);
  // 1-dof knee: linear in its angle.
  EXPECT_NEAR(up.frames(1, 9), 20, 1e-12);
  // 3-dof hip: R0 * exp(w log(R0^T R1)), computed with AngleAxis.
  const Joint& hip = motion.skeleton.joints[1];
  const Eigen::VectorXd f0 = motion.frames.row(0).transpose(),
                        f1 = motion.frames.row(1).transpose();
  const Eigen::Matrix3d r0 = JointLocalRotation(hip, f0.data() + 6);
  const Eigen::Matrix3d r1 = JointLocalRotation(hip, f1.data() + 6);
  Eigen::AngleAxisd delta(r0.transpose() * r1);
  delta.angle() *= w;
  const Eigen::Matrix3d expected = r0 * delta.toRotationMatrix();
  const Eigen::VectorXd out = up.frames.row(1).transpose();
  EXPECT_LT((JointLocalRotation(hip, out.data() + 6) - expected).norm(), 1e-9);
  // Past the last source frame: the last frame is held.
  EXPECT_TRUE(up.frames.row(7) == motion.frames.row(1));
  EXPECT_TRUE(up.frames.row(4) == motion.frames.row(1));
}

TEST(ResampleMotion, InterpolatesAcrossTheAngleWrap) {
  // Root yaw 170 -> -170 is a 20 degree turn, not 340.
  const Motion motion =
      SmallMotion(30, {{0, 0, 0, 170, 0, 0, 0, 0, 0, 0}, {0, 0, 0, -170, 0, 0, 0, 0, 0, 0}});
  const Motion up = ResampleMotion(motion, 60);
  ASSERT_EQ(up.NumFrames(), 4);
  EXPECT_NEAR(std::remainder(up.frames(1, 3) - 180.0, 360.0), 0, 1e-9);
  EXPECT_NEAR(up.frames(1, 4), 0, 1e-9);
}

TEST(ResampleMotion, RejectsBadFrameRates) {
  const Motion motion = SmallMotion(30, {std::vector<double>(10)});
  EXPECT_THROW(ResampleMotion(motion, 0), Error);
  EXPECT_THROW(ResampleMotion(motion, -30), Error);
  EXPECT_THROW(ResampleMotion(motion, std::nan("")), Error);
  Motion no_rate = motion;
  no_rate.fps = 0;
  EXPECT_THROW(ResampleMotion(no_rate, 30), Error);
}

TEST(UnwrapAngles, RemovesFullTurnJumpsAndKeepsPoses) {
  Motion motion = SmallMotion(30, {{5, 0, 0, 170, 10, 0, 0, 0, 0, -179},
                                   {5, 0, 0, -175, 10, 0, 0, 0, 0, 179},
                                   {5, 0, 0, -160, 370, 0, 0, 0, 0, -178},
                                   {5, 0, 0, 175, 10, 0, 0, 0, 0, 178}});
  const Motion original = motion;
  UnwrapAngles(&motion);
  const std::vector<double> yaw = {170, 185, 200, 175};
  const std::vector<double> knee = {-179, -181, -178, -182};
  for (int f = 0; f < 4; ++f) {
    EXPECT_NEAR(motion.frames(f, 3), yaw[f], 1e-12) << f;
    EXPECT_NEAR(motion.frames(f, 4), 10, 1e-12) << f;
    EXPECT_NEAR(motion.frames(f, 9), knee[f], 1e-12) << f;
    EXPECT_EQ(motion.frames(f, 0), 5.0);  // translations untouched
    const auto a = ComputeJointPositions(motion.skeleton, motion.frames.row(f).transpose());
    const auto b = ComputeJointPositions(original.skeleton, original.frames.row(f).transpose());
    for (size_t j = 0; j < a.size(); ++j) EXPECT_LT((a[j] - b[j]).norm(), 1e-9);
  }
}

TEST(UnwrapAngles, CmuMotionHasNoJumpsAfterwards) {
  Motion motion = ReadAsfAmc(AssetPath("cmu/amc/07/07_01.amc"));
  UnwrapAngles(&motion);
  int column = 0;
  for (const Joint& joint : motion.skeleton.joints) {
    for (ChannelType type : joint.channels) {
      if (IsRotation(type)) {
        for (int f = 1; f < motion.NumFrames(); ++f)
          ASSERT_LE(std::abs(motion.frames(f, column) - motion.frames(f - 1, column)), 180.0);
      }
      ++column;
    }
  }
}

}  // namespace
}  // namespace llctrack
