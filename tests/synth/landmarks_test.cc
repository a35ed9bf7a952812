#include "llctrack/synth/landmarks.h"

#include <gtest/gtest.h>

#include "llctrack/mocap/asf_amc.h"
#include "llctrack/mocap/bvh.h"
#include "llctrack/util/error.h"
#include "test_paths.h"

namespace llctrack {
namespace {

using testing::AssetPath;

Motion Subject39Walk() {
  return ReadAsfAmc(AssetPath("cmu/amc/39/39_01.amc"), AssetPath("cmu/amc/39/39.asf"));
}

TEST(LandmarksTest, AsfLandmarksSitOnTheirJoints) {
  const Motion motion = Subject39Walk();
  const Skeleton& skeleton = motion.skeleton;
  const LandmarkJoints joints = FindLandmarkJoints(skeleton, "39.asf");
  const Eigen::VectorXd frame = motion.frames.row(10).transpose();
  const std::vector<Eigen::Vector3d> positions = ComputeJointPositions(skeleton, frame);
  const BodyLandmarks body = EvaluateLandmarks(joints, ComputeJointTransforms(skeleton, frame));
  EXPECT_TRUE(body.knee.left.isApprox(positions[skeleton.JointIndex("ltibia")]));
  EXPECT_TRUE(body.elbow.right.isApprox(positions[skeleton.JointIndex("rradius")]));
  EXPECT_TRUE(body.pelvis.isApprox(positions[0]));
  // Bone ends: the head top is one head-bone length beyond the head joint,
  // the hand tip beyond the wrist by the wrist + hand + fingers bones.
  const Joint& head = skeleton.joints[skeleton.JointIndex("head")];
  ASSERT_TRUE(head.end_site_mm.has_value());
  EXPECT_NEAR((body.head_top - body.head_base).norm(), head.end_site_mm->norm(), 1e-6);
  EXPECT_GT((body.hand_tip.left - body.wrist.left).norm(), 100.0);
  EXPECT_LT((body.hand_tip.left - body.wrist.left).norm(), 250.0);
  // Body frame: left points from the right hip to the left one, up along the spine.
  EXPECT_GT(body.PelvisLeft().dot(body.hip.left - body.hip.right), 0.0);
  EXPECT_NEAR(body.PelvisLeft().dot(body.SpineUp()), 0.0, 1e-9);
  EXPECT_GT(body.SpineUp().y(), 0.9);
}

TEST(LandmarksTest, BvhSkeletonUsesItsOwnJointNames) {
  const Motion motion = ReadBvh(AssetPath("cmu/bvh/39_07.bvh"));
  const LandmarkJoints joints = FindLandmarkJoints(motion.skeleton, "39_07.bvh");
  EXPECT_EQ(joints.knee.left.joint, motion.skeleton.JointIndex("LeftLeg"));
  EXPECT_EQ(joints.wrist.right.joint, motion.skeleton.JointIndex("RightHand"));
  const BodyLandmarks body = EvaluateLandmarks(
      joints, ComputeJointTransforms(motion.skeleton, motion.frames.row(5).transpose()));
  // A standing adult: head top well above the ankles.
  EXPECT_GT(body.head_top.y() - body.ankle.left.y(), 1300.0);
}

TEST(LandmarksTest, MissingJointIsAUserError) {
  Skeleton skeleton = Subject39Walk().skeleton;
  skeleton.joints[skeleton.JointIndex("ltibia")].name = "leftshin";
  try {
    FindLandmarkJoints(skeleton, "odd.asf");
    FAIL() << "expected llctrack::Error";
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("odd.asf"), std::string::npos) << message;
    EXPECT_NE(message.find("left knee"), std::string::npos) << message;
  }
}

TEST(LandmarksTest, FractionalFramesInterpolateBetweenNeighbours) {
  const Motion motion = Subject39Walk();
  const auto at3 = ComputeJointTransforms(motion.skeleton, motion.frames.row(3).transpose());
  const auto at4 = ComputeJointTransforms(motion.skeleton, motion.frames.row(4).transpose());
  const auto exact = JointTransformsAt(motion, 3.0);
  const auto half = JointTransformsAt(motion, 3.5);
  for (size_t j = 0; j < at3.size(); ++j) {
    EXPECT_TRUE(exact[j].isApprox(at3[j], 1e-12));
    EXPECT_TRUE(
        half[j].translation().isApprox(0.5 * (at3[j].translation() + at4[j].translation()), 1e-9));
    // Halfway rotation: equal angular distance to both neighbours.
    const Eigen::Quaterniond q(half[j].linear()), q3(at3[j].linear()), q4(at4[j].linear());
    EXPECT_NEAR(q.angularDistance(q3), q.angularDistance(q4), 1e-9);
  }
  // Outside the clip: clamped to the ends.
  const auto before = JointTransformsAt(motion, -2.0);
  EXPECT_TRUE(before[5].isApprox(
      ComputeJointTransforms(motion.skeleton, motion.frames.row(0).transpose())[5], 1e-12));
}

}  // namespace
}  // namespace llctrack
