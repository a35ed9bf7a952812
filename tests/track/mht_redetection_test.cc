// The MHT's re-detection as a FrameExtension, on a rendered observation of
// the test subject and a toy cost around the true pelvis: a mode placed from
// the silhouette catches a walker the prediction lost, the turn heading
// follows the travel (or the guide), a cost jump marks a lost track, and
// the placement's depth scale is the clamped ratio of the known distance.
#include "llctrack/track/mht_redetection.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <memory>

#include "likelihood/likelihood_test_scene.h"
#include "llctrack/track/pose_decoder.h"
#include "llctrack/util/error.h"
#include "track/toy_problem.h"

namespace llctrack {
namespace {

using ::testing::HasSubstr;
using testing::LikelihoodScene;

constexpr int kFrame = 30;

class MhtRedetectionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const LikelihoodScene& scene = LikelihoodScene::Get();
    pose_ = body().pose_parameterization().FromChannels(scene.Channels(kFrame));
    camera_ = scene.CameraFor(kFrame);
    ObservationOptions options;  // 320 x 240: tall enough for placements
    options.width = 320;
    options.height = 240;
    BodyGeometry geometry;
    body().Pose(pose_, &geometry, nullptr);
    observation_ = testing::SyntheticObservation(geometry, camera_, options);
    likelihood_ = MakeLikelihood("analytic", {});
    decoder_ = std::make_unique<JointAngleDecoder>(body().pose_parameterization().Dims());
    cost_ = std::make_unique<HypothesisCost>(body(), *decoder_, likelihood_.get());
    mht_options_.modes = 3;
    mht_options_.temperature = 1.0;
  }

  static const BodyModel& body() { return *LikelihoodScene::Get().model; }

  // The MHT's state (pelvis, heading, g = 0) of `pose`.
  static Eigen::VectorXd StateOf(const PoseState& pose) {
    Eigen::VectorXd state = Eigen::VectorXd::Zero(StateDims(2));
    state.segment<3>(kStatePelvisRow) = pose.pelvis_mm;
    state[kStateHeadingRow] = pose.heading_rad;
    return state;
  }

  std::unique_ptr<MhtRedetection> Redetection(MhtTracker* mht,
                                              const MhtRedetectionOptions& options = {}) {
    return std::make_unique<MhtRedetection>(options, mht, body(), latent_, AutoInitOptions(),
                                            mht_options_, testing::ToyWalkerDynamics(1.0 / 30));
  }

  // Reports `pose` as the engine would after a measured frame of cost `cost`.
  static void Report(MhtRedetection* redetection, const PoseState& pose, double cost) {
    FrameEstimate estimate;
    estimate.state = StateOf(pose);
    estimate.cost = cost;
    redetection->AfterEstimate(pose, &estimate);
  }

  PoseState pose_;
  Camera camera_;
  Observation observation_;
  LatentModel latent_;  // the lost-track search's; not reached here
  std::unique_ptr<Likelihood> likelihood_;
  std::unique_ptr<PoseDecoder> decoder_;
  std::unique_ptr<HypothesisCost> cost_;
  MhtOptions mht_options_;
};

// The last estimate lies 700 mm too far along the viewing ray: one MHT
// update with a cost around the true pelvis stays there without the
// re-detection, and comes to the silhouette's placement with it.
TEST_F(MhtRedetectionTest, APlacedModeCatchesAWalkerThePredictionLost) {
  const Eigen::Vector3d center = camera_.CenterInWorld();
  PoseState lost = pose_;
  lost.pelvis_mm = pose_.pelvis_mm + 700.0 * (pose_.pelvis_mm - center).normalized();
  testing::ToyProblem problem;
  problem.targets = {StateOf(pose_)};
  problem.scale = Eigen::VectorXd(StateDims(2));
  problem.scale << 100, 100, 100, 0.1, 1.0, 1.0;
  auto error_after_update = [&](int modes) {
    MhtTracker mht(mht_options_, testing::TwoToyClusters(), testing::ToyWalkerDynamics(1.0 / 30));
    std::mt19937_64 rng(4);
    mht.Initialize(StateOf(lost), rng);
    MhtRedetectionOptions options;
    options.modes = modes;
    auto redetection = Redetection(&mht, options);
    redetection->OnInitialize(StateOf(lost), lost);
    Report(redetection.get(), lost, 1.0);
    redetection->BeforeUpdate(FrameContext{1, observation_, *cost_, rng});
    const FrameEstimate estimate = mht.Update(problem.CostAt(0), rng);
    return (estimate.state.head<3>() - pose_.pelvis_mm).norm();
  };
  EXPECT_GT(error_after_update(0), 500.0);
  const double placed =
      (PelvisFromSilhouette(observation_, body(), pose_) - pose_.pelvis_mm).norm();
  EXPECT_LT(error_after_update(1), placed + 100.0) << "placement " << placed << " mm off";
  EXPECT_LT(placed, 250.0);
}

TEST_F(MhtRedetectionTest, TheTurnHeadingFollowsTheTravelOrTheGuide) {
  MhtTracker mht(mht_options_, testing::TwoToyClusters(), testing::ToyWalkerDynamics(1.0 / 30));
  auto redetection = Redetection(&mht);
  EXPECT_FALSE(redetection->TurnHeading(0).has_value());  // nothing reported yet
  PoseState walker = pose_;
  walker.heading_rad = 0.0;
  redetection->OnInitialize(StateOf(walker), walker);
  for (int f = 0; f <= 10; ++f) {  // along world +x, facing +z (heading 0)
    walker.pelvis_mm = pose_.pelvis_mm + Eigen::Vector3d(50.0 * f, 0, 0);
    Report(redetection.get(), walker, 1.0);
  }
  const std::optional<double> turn = redetection->TurnHeading(11);
  ASSERT_TRUE(turn.has_value());
  // The dynamics walk along their heading frame's +z: turned, that is +x.
  const Eigen::Vector3d facing = HeadingRotation(*turn) * Eigen::Vector3d::UnitZ();
  EXPECT_LT((facing - Eigen::Vector3d::UnitX()).norm(), 1e-6) << facing.transpose();
  // On a guided frame the guide's heading, whatever the travel says.
  redetection->SetHeadingGuide({std::nullopt, std::nullopt, 1.0}, 0.2);
  ASSERT_TRUE(redetection->TurnHeading(2).has_value());
  EXPECT_NEAR(*redetection->TurnHeading(2), 1.0, 1e-12);
  const std::optional<MhtTracker::HeadingPrior> prior = redetection->GuidePriorAt(2);
  ASSERT_TRUE(prior.has_value());
  EXPECT_EQ(prior->heading_rad, 1.0);
  EXPECT_EQ(prior->sd_rad, 0.2);
  EXPECT_FALSE(redetection->GuidePriorAt(1).has_value());
  EXPECT_FALSE(redetection->GuidePriorAt(3).has_value());
  EXPECT_FALSE(redetection->GuidePriorAt(-1).has_value());
  // A guide heading within turn_rad of the last heading is no turn.
  redetection->SetHeadingGuide({0.3}, 0.2);
  EXPECT_FALSE(redetection->TurnHeading(0).has_value());
}

TEST_F(MhtRedetectionTest, ACostJumpMarksALostTrack) {
  MhtTracker mht(mht_options_, testing::TwoToyClusters(), testing::ToyWalkerDynamics(1.0 / 30));
  for (double last : {2.0, 1.5}) {
    auto redetection = Redetection(&mht);  // lost_ratio 1.6
    redetection->OnInitialize(StateOf(pose_), pose_);
    for (int f = 0; f < 9; ++f) Report(redetection.get(), pose_, 1.0);
    Report(redetection.get(), pose_, last);
    EXPECT_FALSE(redetection->TrackLooksLost()) << "9 frames before it are too few to judge";
    Report(redetection.get(), pose_, 1.0);
    Report(redetection.get(), pose_, last);
    // The median of the 11 frames before is 1.0: 2.0 is over 1.6 x it, 1.5 not.
    EXPECT_EQ(redetection->TrackLooksLost(), last == 2.0) << last;
  }
  MhtRedetectionOptions off;
  off.lost_ratio = 0;
  auto redetection = Redetection(&mht, off);
  for (int f = 0; f < 20; ++f) Report(redetection.get(), pose_, f < 19 ? 1.0 : 100.0);
  EXPECT_FALSE(redetection->TrackLooksLost());
}

TEST_F(MhtRedetectionTest, PlacementDepthScaleIsTheClampedRatioOfTheKnownDistance) {
  const Eigen::Vector3d center = camera_.CenterInWorld();
  const double placed = (PelvisFromSilhouette(observation_, body(), pose_) - center).norm();
  const double known = (pose_.pelvis_mm - center).norm();
  EXPECT_NEAR(PlacementDepthScale(observation_, body(), pose_), known / placed, 1e-12);
  EXPECT_GT(known / placed, 0.8);
  EXPECT_LT(known / placed, 1.25);
  PoseState far = pose_;
  far.pelvis_mm = center + 2.0 * (pose_.pelvis_mm - center);
  EXPECT_EQ(PlacementDepthScale(observation_, body(), far), 1.25);
  PoseState near = pose_;
  near.pelvis_mm = center + 0.5 * (pose_.pelvis_mm - center);
  EXPECT_EQ(PlacementDepthScale(observation_, body(), near), 0.8);
  const Observation empty = MakeObservation(cv::Mat::zeros(camera_.height, camera_.width, CV_8UC1),
                                            camera_, ObservationOptions());
  EXPECT_EQ(PlacementDepthScale(empty, body(), pose_), 1.0);
}

TEST_F(MhtRedetectionTest, NegativeOptionsAreErrors) {
  EXPECT_TRUE(MhtRedetectionOptions().Check(nullptr));
  for (int field = 0; field < 4; ++field) {
    MhtRedetectionOptions options;
    if (field == 0) options.modes = -1;
    if (field == 1) options.heading_rad = -0.1;
    if (field == 2) options.turn_rad = -0.1;
    if (field == 3) options.lost_ratio = -0.1;
    std::string error;
    EXPECT_FALSE(options.Check(&error)) << field;
    EXPECT_THAT(error, HasSubstr("must be >= 0"));
    MhtTracker mht(mht_options_, testing::TwoToyClusters(), testing::ToyWalkerDynamics(1.0 / 30));
    EXPECT_THROW(Redetection(&mht, options), Error);
  }
}

}  // namespace
}  // namespace llctrack
