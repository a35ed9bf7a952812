#include "llctrack/body/pose_vector.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "body_test_util.h"
#include "llctrack/body/joint_names.h"
#include "llctrack/mocap/bvh.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

using testing::AllCmuAmcPaths;
using testing::AssetPath;
using ::testing::HasSubstr;
using testing::MakeStickSkeleton;

constexpr double kDeg = M_PI / 180.0;

// Smallest angle (degrees) between two rotations.
double RotationGapDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle() / kDeg;
}

double WrappedGapDeg(double a_deg, double b_deg) {
  return std::abs(std::remainder(a_deg - b_deg, 360.0));
}

TEST(PoseParameterization, DefaultHas28NamedComponents) {
  const auto pose = PoseParameterization::ForSkeleton(MakeStickSkeleton());
  ASSERT_EQ(pose.Dims(), 28);
  const std::vector<std::string> expected = {
      "root.pitch",   "root.roll",    "lowerback.rx", "lowerback.ry", "lowerback.rz",
      "upperback.rx", "upperback.ry", "upperback.rz", "lhumerus.rx",  "lhumerus.ry",
      "lhumerus.rz",  "lradius.rx",   "rhumerus.rx",  "rhumerus.ry",  "rhumerus.rz",
      "rradius.rx",   "lfemur.rx",    "lfemur.ry",    "lfemur.rz",    "ltibia.rx",
      "lfoot.rx",     "lfoot.rz",     "rfemur.rx",    "rfemur.ry",    "rfemur.rz",
      "rtibia.rx",    "rfoot.rx",     "rfoot.rz"};
  EXPECT_EQ(pose.ComponentNames(), expected);
  // Channel indices point at the named channel of the named joint.
  const Skeleton skeleton = MakeStickSkeleton();
  for (int k = 2; k < pose.Dims(); ++k) {
    const PoseComponent& c = pose.components()[k];
    const int j = skeleton.JointIndex(c.joint);
    ASSERT_GE(j, 0) << c.name;
    const int within = c.channel_index - skeleton.ChannelOffset(j);
    ASSERT_GE(within, 0);
    EXPECT_EQ(skeleton.joints[j].channels[within], c.channel) << c.name;
  }
}

TEST(PoseParameterization, OptionsCanAddTheNeckFor31Dims) {
  PoseParameterizationOptions options;
  options.joints.push_back("lowerneck");
  const auto pose = PoseParameterization::ForSkeleton(MakeStickSkeleton(), options);
  EXPECT_EQ(pose.Dims(), 31);
  EXPECT_EQ(pose.ComponentIndex("lowerneck.ry"), 29);
}

TEST(PoseParameterization, RejectsBadOptionsAndSkeletons) {
  PoseParameterizationOptions options;
  std::string error;
  options.joints = {"lfemur", "lfemur"};
  EXPECT_FALSE(options.Check(&error));
  EXPECT_THAT(error, HasSubstr("twice"));
  options.joints = {"knee"};
  EXPECT_FALSE(options.Check(&error));
  options.joints = {"root"};
  EXPECT_FALSE(options.Check(&error));
  options.joints = {"lhipjoint"};  // no dof
  EXPECT_FALSE(options.Check(&error));
  EXPECT_THROW(PoseParameterization::ForSkeleton(MakeStickSkeleton(), options), Error);

  Skeleton no_knee = MakeStickSkeleton();
  no_knee.joints[13].name = "lshin";
  EXPECT_THROW(PoseParameterization::ForSkeleton(no_knee), Error);
  Skeleton knee_without_rx = MakeStickSkeleton();
  knee_without_rx.joints[13].channels = {ChannelType::kZRotation};
  try {
    PoseParameterization::ForSkeleton(knee_without_rx);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("ltibia"));
    EXPECT_THAT(e.what(), HasSubstr("Xrotation"));
  }
  Skeleton fixed_root = MakeStickSkeleton();
  fixed_root.joints[0].channels.resize(3);  // positions only
  EXPECT_THROW(PoseParameterization::ForSkeleton(fixed_root), Error);
}

TEST(RootRotation, ComposeAndDecomposeAreInverse) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> heading(-M_PI, M_PI), tilt(-1.5, 1.5), roll(-M_PI, M_PI);
  for (int i = 0; i < 1000; ++i) {
    const double h = heading(rng), p = tilt(rng), r = roll(rng);
    const Eigen::Matrix3d m = ComposeRootRotation(h, p, r);
    // Independent construction of Ry(h) Rx(p) Rz(r).
    Eigen::Matrix3d ry, rx, rz;
    ry << std::cos(h), 0, std::sin(h), 0, 1, 0, -std::sin(h), 0, std::cos(h);
    rx << 1, 0, 0, 0, std::cos(p), -std::sin(p), 0, std::sin(p), std::cos(p);
    rz << std::cos(r), -std::sin(r), 0, std::sin(r), std::cos(r), 0, 0, 0, 1;
    ASSERT_LT((m - ry * rx * rz).norm(), 1e-12);
    double h2, p2, r2;
    DecomposeRootRotation(m, &h2, &p2, &r2);
    EXPECT_NEAR(std::remainder(h2 - h, 2 * M_PI), 0, 1e-9);
    EXPECT_NEAR(p2, p, 1e-9);
    EXPECT_NEAR(std::remainder(r2 - r, 2 * M_PI), 0, 1e-9);
  }
}

// Checks ToChannels(FromChannels(frame)) against frame: retained channels to
// 1e-6 deg, the root's position exactly and its rotation to 1e-6 deg.
void ExpectRoundTrip(const PoseParameterization& pose, const Skeleton& skeleton,
                     const Eigen::VectorXd& frame, const std::string& where) {
  const Eigen::VectorXd back = pose.ToChannels(pose.FromChannels(frame));
  const Joint& root = skeleton.joints[0];
  for (int c = static_cast<int>(root.channels.size()); c < frame.size(); ++c)
    if (pose.IsDetermined(c)) {
      ASSERT_LT(std::abs(back[c] - frame[c]), 1e-6) << where << " ch " << c;
    }
  for (size_t c = 0; c < root.channels.size(); ++c) {
    if (IsRotation(root.channels[c]))
      ASSERT_LT(WrappedGapDeg(back[c], frame[c]), 1e-6) << where << " root ch " << c;
    else
      ASSERT_NEAR(back[c], frame[c], 1e-9) << where << " root ch " << c;
  }
  ASSERT_LT(
      RotationGapDeg(JointLocalRotation(root, back.data()), JointLocalRotation(root, frame.data())),
      1e-6)
      << where;
}

TEST(PoseParameterization, RoundTripsEveryCmuAmcFrame) {
  int frames = 0;
  for (const std::string& path : AllCmuAmcPaths()) {
    const Motion motion = ReadAsfAmc(path);
    const auto pose = PoseParameterization::ForSkeleton(motion.skeleton);
    ASSERT_EQ(pose.Dims(), 28);
    for (int f = 0; f < motion.NumFrames(); ++f, ++frames)
      ExpectRoundTrip(pose, motion.skeleton, motion.frames.row(f).transpose(),
                      path + " frame " + std::to_string(f));
  }
  EXPECT_GT(frames, 4000);
}

TEST(PoseParameterization, ReconstructsJointPositionsWhenNothingIsDropped) {
  const Motion motion = ReadAsfAmc(AssetPath("cmu/amc/39/39_07.amc"));
  auto pose = PoseParameterization::ForSkeleton(motion.skeleton);
  double worst_mm = 0;
  for (int f = 0; f < motion.NumFrames(); f += 7) {
    const Eigen::VectorXd frame = motion.frames.row(f).transpose();
    pose.SetFixedChannels(frame);  // the dropped channels take this frame's values
    const auto original = ComputeJointPositions(motion.skeleton, frame);
    const auto rebuilt =
        ComputeJointPositions(motion.skeleton, pose.ToChannels(pose.FromChannels(frame)));
    for (size_t j = 0; j < original.size(); ++j)
      worst_mm = std::max(worst_mm, (original[j] - rebuilt[j]).norm());
  }
  EXPECT_LT(worst_mm, 1e-6);
}

TEST(PoseParameterization, YawingAMotionShiftsOnlyHeadingAndPelvis) {
  const Motion motion = ReadAsfAmc(AssetPath("cmu/amc/07/07_01.amc"));
  const auto pose = PoseParameterization::ForSkeleton(motion.skeleton);
  const double yaw = 2.0;  // rad, about 115 deg
  const Motion rotated = testing::YawMotion(motion, yaw);
  const auto before = pose.PoseStates(motion);
  const auto after = pose.PoseStates(rotated);
  const Eigen::Matrix3d yaw_matrix =
      Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()).toRotationMatrix();
  for (size_t f = 0; f < before.size(); ++f) {
    ASSERT_LT((after[f].y - before[f].y).cwiseAbs().maxCoeff(), 1e-9) << f;
    ASSERT_NEAR(std::remainder(after[f].heading_rad - before[f].heading_rad - yaw, 2 * M_PI), 0,
                1e-9);
    ASSERT_LT((after[f].pelvis_mm - yaw_matrix * before[f].pelvis_mm).norm(), 1e-6);
  }
  // And the heading is meaningful: 07_01 walks along -Z... or +Z; either way
  // a straight walk keeps its heading within a few degrees of its mean.
  double min_h = 1e9, max_h = -1e9;
  for (const PoseState& s : before) {
    min_h = std::min(min_h, s.heading_rad);
    max_h = std::max(max_h, s.heading_rad);
  }
  EXPECT_LT(max_h - min_h, 30 * kDeg);
}

TEST(PoseParameterization, HeadingMatchesTheDirectionOfTravel) {
  // Heading 0 faces the root's rest +Z; a walk's pelvis travels along its
  // heading, so the yaw of the displacement equals the mean heading.
  const Motion motion = ReadAsfAmc(AssetPath("cmu/amc/39/39_07.amc"));
  const auto states = PoseParameterization::ForSkeleton(motion.skeleton).PoseStates(motion);
  const Eigen::Vector3d travel = states.back().pelvis_mm - states.front().pelvis_mm;
  ASSERT_GT(std::hypot(travel.x(), travel.z()), 1000.0);
  double sum_sin = 0, sum_cos = 0;
  for (const PoseState& s : states) {
    sum_sin += std::sin(s.heading_rad);
    sum_cos += std::cos(s.heading_rad);
  }
  const double mean_heading = std::atan2(sum_sin, sum_cos);
  const double travel_heading = std::atan2(travel.x(), travel.z());
  EXPECT_LT(std::abs(std::remainder(mean_heading - travel_heading, 2 * M_PI)), 20 * kDeg);
}

TEST(PoseParameterization, UnwrapsHeadingAndAnglesAlongAMotion) {
  Motion motion;
  motion.skeleton = MakeStickSkeleton();
  const auto pose = PoseParameterization::ForSkeleton(motion.skeleton);
  const int frames = 200;
  motion.frames = Eigen::MatrixXd::Zero(frames, motion.skeleton.NumChannels());
  const int humerus_ry = pose.components()[pose.ComponentIndex("lhumerus.ry")].channel_index;
  for (int f = 0; f < frames; ++f) {
    Eigen::VectorXd frame = motion.frames.row(f).transpose();
    // Two full turns of heading, and an angle crossing +-180 as a reader
    // that wraps angles would report it.
    SetJointLocalRotation(motion.skeleton.joints[0],
                          ComposeRootRotation(f * 4.0 * kDeg, 0.1, -0.05), frame.data());
    frame[humerus_ry] = std::remainder(170.0 + f * 0.5, 360.0);
    motion.frames.row(f) = frame.transpose();
  }
  const auto states = pose.PoseStates(motion);
  const int k = pose.ComponentIndex("lhumerus.ry");
  for (int f = 0; f < frames; ++f) {
    EXPECT_NEAR(states[f].heading_rad, f * 4.0 * kDeg, 1e-9) << f;
    EXPECT_NEAR(states[f].y[k], (170.0 + f * 0.5) * kDeg, 1e-9) << f;
    EXPECT_NEAR(states[f].y[0], 0.1, 1e-9);
  }
  const Eigen::MatrixXd y = pose.PoseMatrix(motion);
  ASSERT_EQ(y.rows(), frames);
  ASSERT_EQ(y.cols(), 28);
  EXPECT_NEAR(y(frames - 1, k), (170.0 + (frames - 1) * 0.5) * kDeg, 1e-9);
}

TEST(PoseParameterization, CmuWalksHaveNoJumps) {
  for (const std::string& path : AllCmuAmcPaths()) {
    const Motion motion = ReadAsfAmc(path);
    const auto states = PoseParameterization::ForSkeleton(motion.skeleton).PoseStates(motion);
    for (size_t f = 1; f < states.size(); ++f) {
      // 120 fps: no body angle moves 30 deg in a frame.
      ASSERT_LT((states[f].y - states[f - 1].y).cwiseAbs().maxCoeff(), 30 * kDeg) << path << f;
      ASSERT_LT(std::abs(states[f].heading_rad - states[f - 1].heading_rad), 30 * kDeg);
    }
  }
}

TEST(PoseParameterization, FixedValuesAreCircularMeansOfDroppedChannels) {
  Motion motion;
  motion.skeleton = MakeStickSkeleton();
  auto pose = PoseParameterization::ForSkeleton(motion.skeleton);
  motion.frames = Eigen::MatrixXd::Zero(2, motion.skeleton.NumChannels());
  const int head = motion.skeleton.ChannelOffset(5);  // head: Z Y X, all dropped
  motion.frames(0, head) = 179;
  motion.frames(1, head) = -179;  // circular mean 180, arithmetic mean 0
  motion.frames(0, head + 1) = 10;
  motion.frames(1, head + 1) = 30;
  const int lfemur = motion.skeleton.ChannelOffset(12);  // retained
  motion.frames(0, lfemur) = 40;
  pose.SetFixedValuesFromMotion(motion);
  EXPECT_NEAR(std::abs(pose.fixed_channels()[head]), 180.0, 1e-9);
  EXPECT_NEAR(pose.fixed_channels()[head + 1], 20.0, 1e-9);
  EXPECT_EQ(pose.fixed_channels()[lfemur], 0.0);  // retained channels are not fixed
  EXPECT_FALSE(pose.IsDetermined(head));
  EXPECT_TRUE(pose.IsDetermined(lfemur));
  EXPECT_TRUE(pose.IsDetermined(0));

  // ToChannels puts the fixed values into the dropped channels.
  const Eigen::VectorXd frame =
      pose.ToChannels(pose.FromChannels(motion.frames.row(0).transpose()));
  EXPECT_NEAR(frame[head + 1], 20.0, 1e-9);
  EXPECT_NEAR(frame[lfemur], 40.0, 1e-9);
}

TEST(PoseParameterization, FixedValuesOverCmuTrainingSetAreItsMeans) {
  std::vector<Motion> motions;
  for (const char* trial : {"01", "02"})
    motions.push_back(ReadAsfAmc(AssetPath(std::string("cmu/amc/07/07_") + trial + ".amc")));
  auto pose = PoseParameterization::ForSkeleton(motions[0].skeleton);
  pose.SetFixedValuesFromMotions(motions);
  const int thorax = motions[0].skeleton.ChannelOffset(motions[0].skeleton.JointIndex("thorax"));
  double sum = 0;
  int n = 0;
  for (const Motion& m : motions)
    for (int f = 0; f < m.NumFrames(); ++f, ++n) sum += m.frames(f, thorax);
  // Thorax angles spread over a few degrees: circular and arithmetic means agree.
  EXPECT_NEAR(pose.fixed_channels()[thorax], sum / n, 1e-3);
}

TEST(PoseParameterization, JsonRoundTripAndMatching) {
  const Motion motion = ReadAsfAmc(AssetPath("cmu/amc/07/07_01.amc"));
  auto pose = PoseParameterization::ForSkeleton(motion.skeleton);
  pose.SetFixedValuesFromMotion(motion);
  const nlohmann::json json = pose.ToJson();
  const auto back =
      PoseParameterization::FromJson(nlohmann::json::parse(json.dump()), "model.json");
  EXPECT_EQ(back.ComponentNames(), pose.ComponentNames());
  EXPECT_EQ(back.fixed_channels(), pose.fixed_channels());
  std::string why;
  EXPECT_TRUE(back.Matches(motion.skeleton, &why)) << why;
  const PoseState state = pose.FromChannels(motion.frames.row(40).transpose());
  EXPECT_LT((back.ToChannels(state) - pose.ToChannels(state)).cwiseAbs().maxCoeff(), 1e-12);

  // Another CMU subject has the same layout: a model learned on 07 applies to 39.
  EXPECT_TRUE(back.Matches(ReadAsf(AssetPath("cmu/amc/39/39.asf")), &why)) << why;
  // The BVH of the same motion has another layout.
  EXPECT_FALSE(back.Matches(ReadBvh(AssetPath("cmu/bvh/07_01.bvh")).skeleton, &why));
  EXPECT_FALSE(why.empty());
  Skeleton other_axis = motion.skeleton;
  other_axis.joints[3].axis_from_rest =
      Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_FALSE(back.Matches(other_axis, &why));
  EXPECT_THAT(why, HasSubstr("axis"));
  EXPECT_FALSE(PoseParameterization().Matches(motion.skeleton, &why));
}

TEST(PoseParameterization, FromJsonRejectsMalformedInput) {
  const nlohmann::json good = PoseParameterization::ForSkeleton(MakeStickSkeleton()).ToJson();
  auto expect_error = [&](nlohmann::json json, const std::string& fragment) {
    try {
      PoseParameterization::FromJson(json, "m.json");
      ADD_FAILURE() << "no error for " << fragment;
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr("m.json: ")) << e.what();
      EXPECT_THAT(e.what(), HasSubstr(fragment)) << e.what();
    }
  };
  for (const char* key : {"skeleton", "joints", "root_offset_mm", "retained_joints", "components",
                          "fixed_channels"}) {
    nlohmann::json j = good;
    j.erase(key);
    expect_error(j, key);
  }
  nlohmann::json j = good;
  j["fixed_channels"].erase(0);
  expect_error(j, "fixed_channels");
  j = good;
  j["fixed_channels"][3] = std::nan("");
  expect_error(j, "not finite");
  j = good;
  j["components"][2] = "lowerback.ry";
  expect_error(j, "components");
  j = good;
  j["retained_joints"].push_back("thumb");
  expect_error(j, "thumb");
  j = good;
  j["joints"][13]["channels"][0] = "Wrotation";
  expect_error(j, "Wrotation");
  j = good;
  j["joints"][1]["axis_from_rest"][0] = {1, 0};
  expect_error(j, "axis_from_rest");
  j = good;
  j["joints"][2]["parent"] = 5;
  expect_error(j, "parent");
  expect_error(nlohmann::json::array(), "object");
}

TEST(PoseParameterization, CgspeedBvhUsesTheSameComponentsAndRootTilt) {
  const Motion bvh = ReadBvh(AssetPath("cmu/bvh/07_01.bvh"));
  const Motion amc = ReadAsfAmc(AssetPath("cmu/amc/07/07_01.amc"));
  const auto bvh_pose = PoseParameterization::ForSkeleton(bvh.skeleton);
  const auto amc_pose = PoseParameterization::ForSkeleton(amc.skeleton);
  EXPECT_EQ(bvh_pose.ComponentNames(), amc_pose.ComponentNames());
  EXPECT_EQ(bvh_pose.components()[bvh_pose.ComponentIndex("lfemur.rx")].joint, "LeftUpLeg");
  ASSERT_EQ(bvh.NumFrames(), amc.NumFrames() + 1);  // a rest frame first
  for (int f = 0; f < amc.NumFrames(); ++f) {
    const PoseState a = amc_pose.FromChannels(amc.frames.row(f).transpose());
    const PoseState b = bvh_pose.FromChannels(bvh.frames.row(f + 1).transpose());
    // Same root rotation in both files (to the BVH's 1e-4 deg rounding): same
    // tilt and heading.
    ASSERT_NEAR(a.y[0], b.y[0], 1e-5);
    ASSERT_NEAR(a.y[1], b.y[1], 1e-5);
    ASSERT_NEAR(std::remainder(a.heading_rad - b.heading_rad, 2 * M_PI), 0, 1e-5);
    ASSERT_LT((a.pelvis_mm - b.pelvis_mm).norm(), 0.01);
    ExpectRoundTrip(bvh_pose, bvh.skeleton, bvh.frames.row(f + 1).transpose(), "bvh");
  }
}

TEST(JointNames, ResolvesAsfNamesAndBvhAliases) {
  const Skeleton asf = MakeStickSkeleton();
  EXPECT_EQ(FindJoint(asf, "lfemur"), 12);
  EXPECT_EQ(FindJoint(asf, "thorax"), -1);
  EXPECT_EQ(FindJoint(asf, "nonsense"), -1);
  const Skeleton bvh = ReadBvh(AssetPath("cmu/bvh/07_01.bvh")).skeleton;
  for (const CanonicalJoint& joint : CanonicalJoints()) {
    const int index = FindJoint(bvh, joint.name);
    ASSERT_GE(index, 0) << joint.name;
    EXPECT_EQ(bvh.joints[index].name, joint.aliases.front());
  }
  const Skeleton cmu = ReadAsf(AssetPath("cmu/amc/07/07.asf"));
  for (const CanonicalJoint& joint : CanonicalJoints()) {
    const int index = FindJoint(cmu, joint.name);
    ASSERT_GE(index, 0) << joint.name;
    // The table's dofs are the ASF's.
    std::vector<ChannelType> dofs;
    if (index > 0)
      for (ChannelType type : cmu.joints[index].channels) dofs.insert(dofs.begin(), type);
    std::sort(dofs.begin(), dofs.end());
    EXPECT_EQ(dofs, joint.asf_dofs) << joint.name;
  }
}

}  // namespace
}  // namespace llctrack
