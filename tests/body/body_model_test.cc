#include "llctrack/body/body_model.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "body_test_util.h"
#include "llctrack/body/joint_names.h"
#include "llctrack/mocap/bvh.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

using testing::AssetPath;
using ::testing::HasSubstr;
using testing::MakeStickSkeleton;

constexpr double kDeg = M_PI / 180.0;

MATCHER_P(IsNear, expected, "") { return (arg - expected).norm() < 1e-9; }

class StickBody : public ::testing::Test {
 protected:
  StickBody()
      : skeleton_(MakeStickSkeleton()),
        pose_(PoseParameterization::ForSkeleton(skeleton_)),
        model_(skeleton_, pose_, DefaultSubject(skeleton_)) {}

  PoseState Standing() const {
    PoseState state;
    state.pelvis_mm = {0, 1000, 0};
    state.y = Eigen::VectorXd::Zero(pose_.Dims());
    return state;
  }
  Markers MarkersOf(const PoseState& state) const {
    Markers markers;
    model_.Pose(state, nullptr, &markers);
    return markers;
  }
  int Y(const std::string& name) const { return pose_.ComponentIndex(name); }

  Skeleton skeleton_;
  PoseParameterization pose_;
  BodyModel model_;
};

// Expected positions below are worked out by hand from the stick figure's
// offsets (body_test_util.h).
TEST_F(StickBody, RestPoseMarkers) {
  const Markers m = MarkersOf(Standing());
  EXPECT_THAT(m[MarkerId::kPelvis], IsNear(Eigen::Vector3d(0, 1000, 0)));
  EXPECT_THAT(m[MarkerId::kThorax], IsNear(Eigen::Vector3d(0, 1200, 0)));
  EXPECT_THAT(m[MarkerId::kHead], IsNear(Eigen::Vector3d(0, 1400, 0)));
  EXPECT_THAT(m[MarkerId::kLeftShoulder], IsNear(Eigen::Vector3d(150, 1200, 0)));
  EXPECT_THAT(m[MarkerId::kLeftElbow], IsNear(Eigen::Vector3d(400, 1200, 0)));
  EXPECT_THAT(m[MarkerId::kLeftWrist], IsNear(Eigen::Vector3d(600, 1200, 0)));
  EXPECT_THAT(m[MarkerId::kRightWrist], IsNear(Eigen::Vector3d(-600, 1200, 0)));
  EXPECT_THAT(m[MarkerId::kLeftHip], IsNear(Eigen::Vector3d(100, 1000, 0)));
  EXPECT_THAT(m[MarkerId::kLeftKnee], IsNear(Eigen::Vector3d(100, 600, 0)));
  EXPECT_THAT(m[MarkerId::kLeftAnkle], IsNear(Eigen::Vector3d(100, 200, 0)));
  EXPECT_THAT(m[MarkerId::kRightAnkle], IsNear(Eigen::Vector3d(-100, 200, 0)));
}

TEST_F(StickBody, HeadingOfNinetyDegreesTurnsXIntoMinusZ) {
  PoseState state = Standing();
  state.heading_rad = M_PI / 2;  // Ry(90): (1,0,0) -> (0,0,-1), (0,0,1) -> (1,0,0)
  const Markers m = MarkersOf(state);
  EXPECT_THAT(m[MarkerId::kLeftHip], IsNear(Eigen::Vector3d(0, 1000, -100)));
  EXPECT_THAT(m[MarkerId::kLeftWrist], IsNear(Eigen::Vector3d(0, 1200, -600)));
  BodyGeometry body;
  model_.Pose(state, &body, nullptr);
  const TaperedCylinder& left_foot = body.parts[static_cast<int>(BodyPart::kLeftFoot)];
  EXPECT_THAT(left_foot.start_mm, IsNear(Eigen::Vector3d(0, 200, -100)));
  EXPECT_THAT(left_foot.end_mm, IsNear(Eigen::Vector3d(200, 200, -100)));  // toes +200 along x
}

TEST_F(StickBody, KneeFlexionOfNinetyDegreesPointsTheShinBackwards) {
  PoseState state = Standing();
  state.y[Y("ltibia.rx")] = M_PI / 2;  // Rx(90): (0,-400,0) -> (0,0,-400)
  const Markers m = MarkersOf(state);
  EXPECT_THAT(m[MarkerId::kLeftKnee], IsNear(Eigen::Vector3d(100, 600, 0)));
  EXPECT_THAT(m[MarkerId::kLeftAnkle], IsNear(Eigen::Vector3d(100, 600, -400)));
}

TEST_F(StickBody, HipAbductionRotatesTheWholeLeg) {
  PoseState state = Standing();
  state.y[Y("lfemur.rz")] = M_PI / 2;  // Rz(90): (0,-400,0) -> (400,0,0)
  const Markers m = MarkersOf(state);
  EXPECT_THAT(m[MarkerId::kLeftKnee], IsNear(Eigen::Vector3d(500, 1000, 0)));
  EXPECT_THAT(m[MarkerId::kLeftAnkle], IsNear(Eigen::Vector3d(900, 1000, 0)));
}

TEST_F(StickBody, AxisPreRotationChangesTheKneeAxis) {
  // rtibia's axis_from_rest is Ry(90), so rx turns about Ry(90)*x = -z:
  // Rz(-90) takes (0,-400,0) to (-400,0,0).
  PoseState state = Standing();
  state.y[Y("rtibia.rx")] = M_PI / 2;
  EXPECT_THAT(MarkersOf(state)[MarkerId::kRightAnkle], IsNear(Eigen::Vector3d(-500, 600, 0)));
}

TEST_F(StickBody, RootPitchThenHeadingTiltsTheTorso) {
  PoseState state = Standing();
  state.y[Y("root.pitch")] = M_PI / 2;  // Rx(90): (0,200,0) -> (0,0,200)
  EXPECT_THAT(MarkersOf(state)[MarkerId::kThorax], IsNear(Eigen::Vector3d(0, 1000, 200)));
  state.heading_rad = M_PI / 2;  // then Ry(90): (0,0,200) -> (200,0,0)
  EXPECT_THAT(MarkersOf(state)[MarkerId::kThorax], IsNear(Eigen::Vector3d(200, 1000, 0)));
  state = Standing();
  state.y[Y("root.roll")] = M_PI / 2;  // Rz(90): (0,200,0) -> (-200,0,0)
  EXPECT_THAT(MarkersOf(state)[MarkerId::kThorax], IsNear(Eigen::Vector3d(-200, 1000, 0)));
}

TEST_F(StickBody, ElbowAndSpineChainCompose) {
  PoseState state = Standing();
  state.y[Y("upperback.ry")] = M_PI / 2;  // chest turns: (150,100,0) -> (0,100,-150)
  state.y[Y("lradius.rx")] = M_PI / 2;    // forearm about x: along x it stays along x
  const Markers m = MarkersOf(state);
  EXPECT_THAT(m[MarkerId::kLeftShoulder], IsNear(Eigen::Vector3d(0, 1200, -150)));
  EXPECT_THAT(m[MarkerId::kLeftElbow], IsNear(Eigen::Vector3d(0, 1200, -400)));
  EXPECT_THAT(m[MarkerId::kLeftWrist], IsNear(Eigen::Vector3d(0, 1200, -600)));
  EXPECT_THAT(m[MarkerId::kThorax], IsNear(Eigen::Vector3d(0, 1200, 0)));
}

TEST_F(StickBody, CylindersSpanTheirBonesWithTheSubjectsRadii) {
  BodyGeometry body;
  model_.Pose(Standing(), &body, nullptr);
  ASSERT_EQ(body.parts.size(), static_cast<size_t>(kNumBodyParts));
  for (int i = 0; i < kNumBodyParts; ++i) {
    EXPECT_EQ(body.parts[i].part, static_cast<BodyPart>(i));
    EXPECT_EQ(body.parts[i].start_radius_mm, model_.subject().radii[i].start_mm);
    EXPECT_EQ(body.parts[i].end_radius_mm, model_.subject().radii[i].end_mm);
  }
  const auto& torso = body.parts[static_cast<int>(BodyPart::kTorso)];
  EXPECT_THAT(torso.start_mm, IsNear(Eigen::Vector3d(0, 1000, 0)));
  EXPECT_THAT(torso.end_mm, IsNear(Eigen::Vector3d(0, 1200, 0)));
  const auto& head = body.parts[static_cast<int>(BodyPart::kHead)];
  EXPECT_THAT(head.start_mm, IsNear(Eigen::Vector3d(0, 1250, 0)));
  EXPECT_THAT(head.end_mm, IsNear(Eigen::Vector3d(0, 1400, 0)));
  const auto& shin = body.parts[static_cast<int>(BodyPart::kRightLowerLeg)];
  EXPECT_THAT(shin.start_mm, IsNear(Eigen::Vector3d(-100, 600, 0)));
  EXPECT_THAT(shin.end_mm, IsNear(Eigen::Vector3d(-100, 200, 0)));

  Subject no_feet = DefaultSubject(skeleton_);
  no_feet.include_feet = false;
  const BodyModel footless(skeleton_, pose_, no_feet);
  footless.Pose(Standing(), &body, nullptr);
  EXPECT_EQ(body.parts.size(), static_cast<size_t>(kNumBodyParts - 2));
  EXPECT_EQ(footless.NumParts(), kNumBodyParts - 2);
}

TEST_F(StickBody, HeadLengthScaleLengthensTheHeadCylinderButNotTheHeadMarker) {
  Subject tall = DefaultSubject(skeleton_);
  tall.head_length_scale = 1.2;
  const BodyModel model(skeleton_, pose_, tall);
  BodyGeometry body;
  Markers markers;
  model.Pose(Standing(), &body, &markers);
  const auto& head = body.parts[static_cast<int>(BodyPart::kHead)];
  EXPECT_THAT(head.start_mm, IsNear(Eigen::Vector3d(0, 1250, 0)));
  EXPECT_THAT(head.end_mm, IsNear(Eigen::Vector3d(0, 1250 + 1.2 * 150, 0)));
  EXPECT_THAT(markers[MarkerId::kHead], IsNear(Eigen::Vector3d(0, 1400, 0)));
  const auto& torso = body.parts[static_cast<int>(BodyPart::kTorso)];
  EXPECT_THAT(torso.end_mm, IsNear(Eigen::Vector3d(0, 1200, 0)));
}

TEST_F(StickBody, RejectsMismatchedSubjectAndParameterisation) {
  Skeleton longer = skeleton_;
  longer.joints[13].offset_mm.y() = -450;  // ltibia starts lower: a longer thigh
  try {
    const BodyModel model(longer, pose_, DefaultSubject(skeleton_));
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("bone 'lfemur' is 450"));  // the thigh's bone, by its name
  }
  EXPECT_NO_THROW({ const BodyModel model(longer, pose_, DefaultSubject(longer)); });
  const auto cmu_pose = PoseParameterization::ForSkeleton(ReadAsf(AssetPath("cmu/amc/07/07.asf")));
  EXPECT_THROW({ const BodyModel model(skeleton_, cmu_pose, DefaultSubject(skeleton_)); }, Error);
  Skeleton headless = skeleton_;
  headless.joints[4].name = "neck2";  // no upperneck
  EXPECT_THROW(
      {
        const BodyModel model(headless, PoseParameterization::ForSkeleton(headless),
                              DefaultSubject(headless));
      },
      Error);
}

class CmuBody : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    motion_ = new Motion(ReadAsfAmc(AssetPath("cmu/amc/07/07_01.amc")));
    pose_ = new PoseParameterization(PoseParameterization::ForSkeleton(motion_->skeleton));
    pose_->SetFixedValuesFromMotion(*motion_);
    model_ = new BodyModel(motion_->skeleton, *pose_, DefaultSubject(motion_->skeleton));
  }
  static void TearDownTestSuite() {
    delete model_;
    delete pose_;
    delete motion_;
  }
  static Eigen::VectorXd Frame(int f) { return motion_->frames.row(f).transpose(); }
  static Eigen::Vector3d JointPosition(const std::vector<Eigen::Vector3d>& positions,
                                       const char* canonical) {
    return positions[FindJoint(motion_->skeleton, canonical)];
  }

  static Motion* motion_;
  static PoseParameterization* pose_;
  static BodyModel* model_;
};
Motion* CmuBody::motion_ = nullptr;
PoseParameterization* CmuBody::pose_ = nullptr;
BodyModel* CmuBody::model_ = nullptr;

TEST_F(CmuBody, MarkersAreTheNamedJointsOfComputeJointPositions) {
  for (int f = 0; f < motion_->NumFrames(); f += 25) {
    Markers m;
    model_->PoseChannels(Frame(f), nullptr, &m);
    const auto joints = ComputeJointPositions(motion_->skeleton, Frame(f));
    const std::vector<std::pair<MarkerId, const char*>> at_joint = {
        {MarkerId::kPelvis, "root"},           {MarkerId::kThorax, "lowerneck"},
        {MarkerId::kLeftShoulder, "lhumerus"}, {MarkerId::kLeftElbow, "lradius"},
        {MarkerId::kLeftWrist, "lwrist"},      {MarkerId::kRightShoulder, "rhumerus"},
        {MarkerId::kRightElbow, "rradius"},    {MarkerId::kRightWrist, "rwrist"},
        {MarkerId::kLeftHip, "lfemur"},        {MarkerId::kLeftKnee, "ltibia"},
        {MarkerId::kLeftAnkle, "lfoot"},       {MarkerId::kRightHip, "rfemur"},
        {MarkerId::kRightKnee, "rtibia"},      {MarkerId::kRightAnkle, "rfoot"}};
    for (const auto& [id, joint] : at_joint)
      EXPECT_LT((m[id] - JointPosition(joints, joint)).norm(), 1e-9) << MarkerName(id);
    // The crown is one head-bone length from the head joint.
    const double head_bone =
        motion_->skeleton.joints[motion_->skeleton.JointIndex("head")].end_site_mm->norm();
    EXPECT_NEAR((m[MarkerId::kHead] - JointPosition(joints, "head")).norm(), head_bone, 1e-9);
  }
}

TEST_F(CmuBody, MarkersOfAStandingFrameArePlausible) {
  Markers m;
  model_->PoseChannels(Frame(0), nullptr, &m);
  for (const Eigen::Vector3d& p : m.positions_mm) EXPECT_TRUE(p.allFinite());
  const double head_above_pelvis = m[MarkerId::kHead].y() - m[MarkerId::kPelvis].y();
  EXPECT_GT(head_above_pelvis, 400);
  EXPECT_LT(head_above_pelvis, 800);
  for (auto [hip, knee, ankle] :
       {std::tuple{MarkerId::kLeftHip, MarkerId::kLeftKnee, MarkerId::kLeftAnkle},
        std::tuple{MarkerId::kRightHip, MarkerId::kRightKnee, MarkerId::kRightAnkle}}) {
    EXPECT_LT(m[knee].y(), m[hip].y());
    EXPECT_GT(m[knee].y(), m[ankle].y());
    // Thigh and shin of an adult: 300-550 mm each.
    EXPECT_GT((m[knee] - m[hip]).norm(), 300);
    EXPECT_LT((m[knee] - m[hip]).norm(), 550);
    EXPECT_GT((m[ankle] - m[knee]).norm(), 300);
    EXPECT_LT((m[ankle] - m[knee]).norm(), 550);
  }
  // Shoulders about 30-45 cm apart, hips 15-30 cm.
  const double shoulders = (m[MarkerId::kLeftShoulder] - m[MarkerId::kRightShoulder]).norm();
  EXPECT_GT(shoulders, 250);
  EXPECT_LT(shoulders, 450);
  const double hips = (m[MarkerId::kLeftHip] - m[MarkerId::kRightHip]).norm();
  EXPECT_GT(hips, 150);
  EXPECT_LT(hips, 300);
  EXPECT_GT(m[MarkerId::kThorax].y(), m[MarkerId::kPelvis].y() + 300);
}

TEST_F(CmuBody, PoseEqualsComputeJointTransformsOfToChannels) {
  // Random poses around the data: the fast FK must equal the reference FK of
  // the channels the parameterisation produces.
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 0.3);
  double worst_mm = 0;
  for (int trial = 0; trial < 50; ++trial) {
    PoseState state = pose_->FromChannels(Frame(trial * 5));
    for (int k = 0; k < state.y.size(); ++k) state.y[k] += noise(rng);
    state.heading_rad += noise(rng);
    BodyGeometry fast_body, reference_body;
    Markers fast, reference;
    model_->Pose(state, &fast_body, &fast);
    model_->PoseChannels(pose_->ToChannels(state), &reference_body, &reference);
    for (int i = 0; i < kNumMarkers; ++i)
      worst_mm = std::max(worst_mm, (fast.positions_mm[i] - reference.positions_mm[i]).norm());
    ASSERT_EQ(fast_body.parts.size(), reference_body.parts.size());
    for (size_t i = 0; i < fast_body.parts.size(); ++i) {
      worst_mm = std::max(worst_mm,
                          (fast_body.parts[i].start_mm - reference_body.parts[i].start_mm).norm());
      worst_mm =
          std::max(worst_mm, (fast_body.parts[i].end_mm - reference_body.parts[i].end_mm).norm());
    }
  }
  EXPECT_LT(worst_mm, 1e-9);
}

TEST_F(CmuBody, BatchEqualsSinglePoses) {
  std::vector<PoseState> states;
  for (int f = 0; f < motion_->NumFrames(); f += 2) states.push_back(pose_->FromChannels(Frame(f)));
  ASSERT_GT(states.size(), 64u);  // exercises the parallel path
  std::vector<BodyGeometry> bodies;
  std::vector<Markers> markers;
  model_->Pose(states, &bodies, &markers);
  ASSERT_EQ(bodies.size(), states.size());
  ASSERT_EQ(markers.size(), states.size());
  for (size_t i = 0; i < states.size(); ++i) {
    BodyGeometry body;
    Markers single;
    model_->Pose(states[i], &body, &single);
    for (int m = 0; m < kNumMarkers; ++m)
      ASSERT_EQ(markers[i].positions_mm[m], single.positions_mm[m]);
    for (size_t p = 0; p < body.parts.size(); ++p)
      ASSERT_EQ(bodies[i].parts[p].end_mm, body.parts[p].end_mm);
  }
  model_->Pose(states, nullptr, &markers);  // geometry not wanted
  EXPECT_EQ(markers.size(), states.size());
}

TEST_F(CmuBody, DroppedChannelsCostLittleOnWalking) {
  // With fixed values at the training means, the 28-dim pose loses little:
  // markers move by at most a few centimetres against the full mocap.
  double worst_mm = 0;
  for (int f = 0; f < motion_->NumFrames(); f += 10) {
    Markers full, reduced;
    model_->PoseChannels(Frame(f), nullptr, &full);
    model_->Pose(pose_->FromChannels(Frame(f)), nullptr, &reduced);
    for (int m = 0; m < kNumMarkers; ++m)
      worst_mm = std::max(worst_mm, (full.positions_mm[m] - reduced.positions_mm[m]).norm());
  }
  EXPECT_LT(worst_mm, 60.0);
}

TEST(BodyModelBvh, CgspeedSkeletonWorks) {
  const Motion bvh = ReadBvh(AssetPath("cmu/bvh/07_01.bvh"));
  const auto pose = PoseParameterization::ForSkeleton(bvh.skeleton);
  const BodyModel model(bvh.skeleton, pose, DefaultSubject(bvh.skeleton));
  const Motion amc = ReadAsfAmc(AssetPath("cmu/amc/07/07_01.amc"));
  const BodyModel amc_model(amc.skeleton, PoseParameterization::ForSkeleton(amc.skeleton),
                            DefaultSubject(amc.skeleton));
  // Legs agree between the two files (the README: 0.01 mm).
  Markers from_bvh, from_amc;
  model.PoseChannels(bvh.frames.row(100).transpose(), nullptr, &from_bvh);
  amc_model.PoseChannels(amc.frames.row(99).transpose(), nullptr, &from_amc);
  for (MarkerId id : {MarkerId::kPelvis, MarkerId::kLeftHip, MarkerId::kLeftKnee,
                      MarkerId::kLeftAnkle, MarkerId::kRightKnee, MarkerId::kRightAnkle})
    EXPECT_LT((from_bvh[id] - from_amc[id]).norm(), 0.1) << MarkerName(id);
}

TEST(Markers, FifteenDistinctCanonicalNames) {
  const auto& names = MarkerNames();
  ASSERT_EQ(names.size(), 15u);
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), 15u);
  EXPECT_EQ(names.front(), "pelvis");
  EXPECT_EQ(names[3], "lshoulder");
  EXPECT_EQ(names.back(), "rankle");
}

}  // namespace
}  // namespace llctrack
