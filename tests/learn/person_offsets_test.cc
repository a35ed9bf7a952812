// Per-person posture offsets of a training set (learn/person_offsets.h), on
// the bundled CMU walks of two persons, 07 and 39.
#include "llctrack/learn/person_offsets.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "test_paths.h"

namespace llctrack {
namespace {

using testing::AssetPath;

std::vector<MotionClip> Clips(const std::vector<std::string>& names) {
  std::vector<std::string> paths;
  for (const std::string& name : names) {
    paths.push_back(AssetPath("cmu/amc/" + name.substr(0, 2) + "/" + name + ".amc"));
  }
  return ReadMotionClips(paths, 30.0);
}

// Rows [begin, end) of `poses`, averaged.
Eigen::VectorXd MeanOfRows(const Eigen::MatrixXd& poses, Eigen::Index begin, Eigen::Index end) {
  return poses.middleRows(begin, end - begin).colwise().mean().transpose();
}

// Median over the rows of `a` of the distance to the nearest row of `b`
// (radians, Euclidean over every component), by brute force.
double MedianNearestDistance(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  std::vector<double> nearest;
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    nearest.push_back((b.rowwise() - a.row(i)).rowwise().norm().minCoeff());
  }
  std::nth_element(nearest.begin(), nearest.begin() + nearest.size() / 2, nearest.end());
  return nearest[nearest.size() / 2];
}

TEST(PersonOfEachClip, ClipsOfOneSkeletonAreOnePerson) {
  const std::vector<MotionClip> clips = Clips({"07_01", "39_01", "07_02", "39_09"});
  EXPECT_EQ(PersonOfEachClip(clips), (std::vector<int>{0, 1, 0, 1}));
}

TEST(PersonPostureOffsets, OnePersonIsLearnedAsGiven) {
  const std::vector<MotionClip> clips = Clips({"07_01", "07_02"});
  const PoseParameterization pose = ParameterizeClips(clips);
  EXPECT_TRUE(PersonPostureOffsets(pose, clips).empty());
}

// The offsets move both persons' mean poses onto the average of the two
// (checked on the raw stacked rows, split by clip lengths), and leave every
// frame's deviation from its person's mean as it was.
TEST(PersonPostureOffsets, BothPersonsMeanPosesMeetAtTheirAverage) {
  const std::vector<MotionClip> clips = Clips({"07_01", "07_02", "39_01"});
  const PoseParameterization pose = ParameterizeClips(clips);
  const std::vector<Eigen::VectorXd> offsets = PersonPostureOffsets(pose, clips);
  ASSERT_EQ(offsets.size(), 3u);
  const Eigen::MatrixXd raw = StackPoses(pose, clips);
  const Eigen::MatrixXd offset = StackPoses(pose, clips, offsets);
  const Eigen::Index split = clips[0].motion.NumFrames() + clips[1].motion.NumFrames();
  const Eigen::Index rows = raw.rows();
  const Eigen::VectorXd raw07 = MeanOfRows(raw, 0, split);
  const Eigen::VectorXd raw39 = MeanOfRows(raw, split, rows);
  // The two persons stand apart: more than 20 degrees over the 28 angles.
  EXPECT_GT((raw07 - raw39).norm(), 20.0 * M_PI / 180.0);
  const Eigen::VectorXd average = 0.5 * (raw07 + raw39);
  EXPECT_LT((MeanOfRows(offset, 0, split) - average).lpNorm<Eigen::Infinity>(), 1e-9);
  EXPECT_LT((MeanOfRows(offset, split, rows) - average).lpNorm<Eigen::Infinity>(), 1e-9);
  for (Eigen::Index n = 0; n < rows; ++n) {
    const Eigen::VectorXd& own_mean = n < split ? raw07 : raw39;
    const Eigen::VectorXd deviation = (raw.row(n).transpose() - own_mean);
    const Eigen::VectorXd after = offset.row(n).transpose() - average;
    ASSERT_LT((deviation - after).lpNorm<Eigen::Infinity>(), 1e-9) << "row " << n;
  }
}

// With the offsets removed the two persons' walks come near each other: a
// 39 frame's nearest 07 frame is much nearer than before.
TEST(PersonPostureOffsets, TheTwoWalksOverlapOnceTheOffsetsAreRemoved) {
  const std::vector<MotionClip> clips = Clips({"07_01", "07_02", "39_01"});
  const PoseParameterization pose = ParameterizeClips(clips);
  const Eigen::Index split = clips[0].motion.NumFrames() + clips[1].motion.NumFrames();
  const Eigen::MatrixXd raw = StackPoses(pose, clips);
  const Eigen::MatrixXd offset = StackPoses(pose, clips, PersonPostureOffsets(pose, clips));
  const Eigen::Index n39 = raw.rows() - split;
  const double before = MedianNearestDistance(raw.bottomRows(n39), raw.topRows(split));
  const double after = MedianNearestDistance(offset.bottomRows(n39), offset.topRows(split));
  EXPECT_LT(after, 0.75 * before) << "before " << before << " rad, after " << after;
}

TEST(ClusterPersons, MostFramesWinTheLowerPersonOnATieAndEmptyClustersArePersonZero) {
  //                 frames' clusters: 0  0  0  1  1  2  2
  const std::vector<int> cluster = {0, 0, 0, 1, 1, 2, 2};
  const std::vector<int> person = {1, 1, 0, 0, 1, 2, 2};
  EXPECT_EQ(ClusterPersons(cluster, person, 4), (std::vector<int>{1, 0, 2, 0}));
}

}  // namespace
}  // namespace llctrack
