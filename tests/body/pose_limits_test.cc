#include "llctrack/body/pose_limits.h"

#include <gtest/gtest.h>

#include <cmath>

#include "body_test_util.h"
#include "llctrack/mocap/asf_amc.h"
#include "llctrack/mocap/bvh.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

constexpr double kRadPerDeg = M_PI / 180.0;

TEST(PoseLimits, TakesTheAsfLimitsOfEachComponentsChannel) {
  const Skeleton skeleton = ReadAsf(testing::AssetPath("cmu/amc/39/39.asf"));
  const PoseParameterization pose = PoseParameterization::ForSkeleton(skeleton);
  const PoseLimits limits = PoseLimitsFor(pose, skeleton);
  ASSERT_EQ(limits.lower.size(), pose.Dims());
  // 39.asf: lfemur limits (-160 20) (-70 70) (-60 70) for rx ry rz; ltibia
  // (-10 170); lfoot (-45 90) (-70 20) for rx rz.
  auto expect = [&](const std::string& name, double low_deg, double high_deg) {
    const int i = pose.ComponentIndex(name);
    ASSERT_GE(i, 0) << name;
    EXPECT_NEAR(limits.lower[i], low_deg * kRadPerDeg, 1e-12) << name;
    EXPECT_NEAR(limits.upper[i], high_deg * kRadPerDeg, 1e-12) << name;
  };
  expect("lfemur.rx", -160, 20);
  expect("lfemur.ry", -70, 70);
  expect("lfemur.rz", -60, 70);
  expect("ltibia.rx", -10, 170);
  expect("lfoot.rx", -45, 90);
  expect("lfoot.rz", -70, 20);
  const int pitch = pose.ComponentIndex("root.pitch");
  EXPECT_TRUE(std::isinf(limits.lower[pitch]) && std::isinf(limits.upper[pitch]));
  EXPECT_EQ(
      limits.Clamp(Eigen::VectorXd::Constant(pose.Dims(), 10.0))[pose.ComponentIndex("ltibia.rx")],
      170 * kRadPerDeg);
}

// The BVH table holds every frame of the repository's cgspeed BVH clips
// (real walking), and it bounds every joint component it names.
TEST(PoseLimits, BvhRangesHoldTheBundledBvhWalks) {
  for (const char* clip : {"cmu/bvh/07_01.bvh", "cmu/bvh/39_07.bvh", "cmu/bvh/39_08.bvh"}) {
    const Motion motion = ReadBvh(testing::AssetPath(clip));
    const PoseParameterization pose = PoseParameterization::ForSkeleton(motion.skeleton);
    const PoseLimits limits = PoseLimitsFor(pose, motion.skeleton);
    for (int i = 2; i < pose.Dims(); ++i) {
      EXPECT_TRUE(std::isfinite(limits.lower[i]) && std::isfinite(limits.upper[i]))
          << pose.components()[i].name;
    }
    const Eigen::MatrixXd y = pose.PoseMatrix(motion);
    for (Eigen::Index f = 1; f < y.rows(); ++f) {  // row 0: the rest pose
      ASSERT_TRUE(limits.Contains(y.row(f).transpose())) << clip << " frame " << f;
    }
  }
}

TEST(PoseLimits, RejectsASkeletonOfAnotherLayout) {
  const Skeleton asf = ReadAsf(testing::AssetPath("cmu/amc/39/39.asf"));
  const Motion bvh = ReadBvh(testing::AssetPath("cmu/bvh/39_07.bvh"));
  EXPECT_THROW(PoseLimitsFor(PoseParameterization::ForSkeleton(asf), bvh.skeleton), Error);
}

}  // namespace
}  // namespace llctrack
