// The ground placement on a rendered observation of the test subject at a
// known position: it finds the pelvis on the ground, a body 10 % too small
// or too large lands where the right one does (where the height placement
// moves by hundreds of mm), and feet cut by the image's edge, a ground the
// rays do not meet, no ground or an empty silhouette give no placement or an
// error. The re-detection hands the chosen placement on.
#include "llctrack/track/ground_placement.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "likelihood/likelihood_test_scene.h"
#include "llctrack/body/body_proportions.h"
#include "llctrack/camera/camera.h"
#include "llctrack/likelihood/observation.h"
#include "llctrack/track/auto_init.h"
#include "llctrack/track/hypothesis_cost.h"
#include "llctrack/track/mht_redetection.h"
#include "llctrack/track/pose_decoder.h"
#include "llctrack/util/error.h"
#include "track/toy_problem.h"

namespace llctrack {
namespace {

using ::testing::HasSubstr;
using testing::LikelihoodScene;

constexpr int kFrame = 30;

double Horizontal(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return Eigen::Vector2d(a.x() - b.x(), a.z() - b.z()).norm();
}

class GroundPlacementTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const LikelihoodScene& scene = LikelihoodScene::Get();
    pose_ = body().pose_parameterization().FromChannels(scene.Channels(kFrame));
    camera_ = scene.CameraFor(kFrame);
    options_.width = 320;
    options_.height = 240;
    BodyGeometry geometry;
    body().Pose(pose_, &geometry, nullptr);
    ground_y_mm_ = HypothesisCost::LowestPoint(geometry);
    observation_ = testing::SyntheticObservation(geometry, camera_, options_);
  }

  static const BodyModel& body() { return *LikelihoodScene::Get().model; }

  // The test subject's body scaled uniformly (bones and radii) by `scale`.
  static BodyModel Scaled(double scale) {
    const Skeleton& skeleton = LikelihoodScene::Get().motion.skeleton;
    const Skeleton scaled = ScaledSkeleton(skeleton, scale);
    return BodyModel(scaled, PoseParameterization::ForSkeleton(scaled),
                     ScaledSubject(DefaultSubject(skeleton), skeleton, scale));
  }

  PoseState pose_;
  Camera camera_;
  ObservationOptions options_;
  double ground_y_mm_ = 0;
  Observation observation_;
};

TEST_F(GroundPlacementTest, PlacesTheRenderedBodyWhereItStands) {
  const std::optional<Eigen::Vector3d> placed =
      PelvisFromGroundContact(observation_, body(), pose_, ground_y_mm_);
  ASSERT_TRUE(placed.has_value());
  // The rendered person is 8 % wider than the model and the silhouette is
  // at 320 x 240 (a pixel is about 25 mm at the feet's 4.5 m).
  EXPECT_LT(Horizontal(*placed, pose_.pelvis_mm), 40.0) << placed->transpose();
  // On the ground: the placed body's lowest point at the ground's height.
  PoseState standing = pose_;
  standing.pelvis_mm = *placed;
  BodyGeometry geometry;
  body().Pose(standing, &geometry, nullptr);
  EXPECT_NEAR(HypothesisCost::LowestPoint(geometry), ground_y_mm_, 1e-6);
  // From a start 600 mm off the pose it converges to the same point.
  PoseState off = pose_;
  off.pelvis_mm += Eigen::Vector3d(600, 0, -400);
  const std::optional<Eigen::Vector3d> again =
      PelvisFromGroundContact(observation_, body(), off, ground_y_mm_);
  ASSERT_TRUE(again.has_value());
  EXPECT_LT((*again - *placed).norm(), 1.0);
}

// The walker's size does not move the ground placement (only its feet's
// offset from the pelvis scales); the height placement's distance scales
// with the body.
TEST_F(GroundPlacementTest, DoesNotDependOnTheBodysScale) {
  const Eigen::Vector3d center = camera_.CenterInWorld();
  const Eigen::Vector3d height_right = PelvisFromSilhouette(observation_, body(), pose_);
  for (double scale : {0.9, 1.1}) {
    const BodyModel scaled = Scaled(scale);
    const std::optional<Eigen::Vector3d> placed =
        PelvisFromGroundContact(observation_, scaled, pose_, ground_y_mm_);
    ASSERT_TRUE(placed.has_value()) << scale;
    EXPECT_LT(Horizontal(*placed, pose_.pelvis_mm), 60.0) << scale << ": " << placed->transpose();
    const Eigen::Vector3d by_height = PelvisFromSilhouette(observation_, scaled, pose_);
    const double moved = (by_height - center).norm() - (height_right - center).norm();
    // About 10 % of the 4.5 m distance, farther for the larger body.
    EXPECT_GT(std::abs(moved), 300.0) << scale;
    EXPECT_EQ(moved > 0, scale > 1) << scale;
  }
}

TEST_F(GroundPlacementTest, NoGroundCutFeetOrAGroundOutOfSightGiveNone) {
  EXPECT_FALSE(PelvisFromGroundContact(observation_, body(), pose_, std::nullopt).has_value());
  // Legs running out of the image's bottom: the feet are not seen.
  Observation cut = observation_;
  const cv::Rect box = cv::boundingRect(cut.silhouette);
  cut.silhouette = observation_.silhouette.clone();
  cv::rectangle(cut.silhouette,
                cv::Rect(box.x + box.width / 3, box.y + box.height - 1, box.width / 3,
                         cut.height() - (box.y + box.height - 1)),
                cv::Scalar(255), cv::FILLED);
  EXPECT_FALSE(PelvisFromGroundContact(cut, body(), pose_, ground_y_mm_).has_value());
  // A bottom margin larger than the gap below the feet counts them as cut.
  const int gap = observation_.height() - (box.y + box.height);
  EXPECT_TRUE(PelvisFromGroundContact(observation_, body(), pose_, ground_y_mm_, gap - 2));
  EXPECT_FALSE(PelvisFromGroundContact(observation_, body(), pose_, ground_y_mm_, gap));
  // A "ground" above the camera: no ray below the horizon meets it.
  EXPECT_FALSE(
      PelvisFromGroundContact(observation_, body(), pose_, camera_.CenterInWorld().y() + 100.0)
          .has_value());
  const Observation empty =
      MakeObservation(cv::Mat::zeros(camera_.height, camera_.width, CV_8UC1), camera_, options_);
  EXPECT_THROW(PelvisFromGroundContact(empty, body(), pose_, ground_y_mm_), Error);
}

TEST_F(GroundPlacementTest, ChoosePlacementFollowsTheSource) {
  const Eigen::Vector3d height(1000, 900, 3000), ground(1100, 880, 3400);
  SilhouettePlacementOptions options;
  EXPECT_EQ(ChoosePlacement(options, height, ground), height);  // the default: height
  options.source = PlacementSource::kGround;
  EXPECT_EQ(ChoosePlacement(options, height, ground), ground);
  EXPECT_EQ(ChoosePlacement(options, height, std::nullopt), height);
  options.source = PlacementSource::kCombined;
  options.height_sd_mm = 100;
  options.ground_sd_mm = 50;
  // Weights 1/100^2 and 1/50^2: one fifth height, four fifths ground.
  EXPECT_LT((ChoosePlacement(options, height, ground) - (0.2 * height + 0.8 * ground)).norm(),
            1e-9);
  EXPECT_EQ(ChoosePlacement(options, height, std::nullopt), height);
}

TEST_F(GroundPlacementTest, NamesAndOptionsAreChecked) {
  for (PlacementSource source :
       {PlacementSource::kHeight, PlacementSource::kGround, PlacementSource::kCombined}) {
    EXPECT_EQ(ParsePlacementSource(PlacementSourceName(source), "--placement"), source);
  }
  try {
    ParsePlacementSource("feet", "--placement");
    ADD_FAILURE() << "no error";
  } catch (const Error& error) {
    EXPECT_THAT(error.what(), HasSubstr("--placement: unknown placement 'feet'"));
  }
  EXPECT_TRUE(SilhouettePlacementOptions().Check(nullptr));
  for (int field = 0; field < 4; ++field) {
    SilhouettePlacementOptions options;
    if (field == 0) options.height_sd_mm = 0;
    if (field == 1) options.ground_sd_mm = std::numeric_limits<double>::infinity();
    if (field == 2) options.ground_sd_mm = std::nan("");
    if (field == 3) options.bottom_margin_px = -1;
    std::string error;
    EXPECT_FALSE(options.Check(&error)) << field;
    EXPECT_THAT(error, HasSubstr("placement:"));
    MhtRedetectionOptions redetection;
    redetection.placement = options;
    EXPECT_FALSE(redetection.Check(nullptr)) << field;
  }
}

// The re-detection's placement is the chosen one, on the ground the cost's
// hypotheses stand on; the height placement where the cost has no ground.
TEST_F(GroundPlacementTest, TheRedetectionPlacesOnTheCostsGround) {
  const LatentModel latent;
  const std::unique_ptr<Likelihood> likelihood = MakeLikelihood("analytic", {});
  const JointAngleDecoder decoder(body().pose_parameterization().Dims());
  HypothesisCost cost(body(), decoder, likelihood.get());
  MhtOptions mht_options;
  mht_options.modes = 3;
  MhtTracker mht(mht_options, testing::TwoToyClusters(), testing::ToyWalkerDynamics(1.0 / 30));
  Eigen::VectorXd state = Eigen::VectorXd::Zero(StateDims(2));
  state.segment<3>(kStatePelvisRow) = pose_.pelvis_mm;
  state[kStateHeadingRow] = pose_.heading_rad;
  auto placement_with = [&](PlacementSource source, bool ground, bool record) {
    MhtRedetectionOptions options;
    options.placement.source = source;
    options.placement.record = record;
    MhtRedetection redetection(options, &mht, body(), latent, AutoInitOptions(), mht_options,
                               testing::ToyWalkerDynamics(1.0 / 30));
    if (ground) {
      cost.SetGround(ground_y_mm_);
    } else {
      cost.ClearGround();
    }
    std::mt19937_64 rng(2);
    redetection.OnInitialize(state, pose_);
    FrameEstimate estimate;
    estimate.state = state;
    estimate.cost = 1.0;
    redetection.AfterEstimate(pose_, &estimate);
    redetection.BeforeUpdate(FrameContext{1, observation_, cost, rng});
    EXPECT_TRUE(redetection.PlacementAt(1).has_value());
    FrameEstimate next = estimate;
    next.summary.emplace<MhtSummary>();
    redetection.AfterEstimate(pose_, &next);
    const MhtSummary& summary = std::get<MhtSummary>(next.summary);
    EXPECT_EQ(summary.placement_height_mm.has_value(), record);
    if (record) {
      EXPECT_EQ(summary.placement_ground_mm.has_value(), ground);
    }
    return redetection.PlacementAt(1).value_or(Eigen::Vector3d::Zero());
  };
  const Eigen::Vector3d by_ground =
      *PelvisFromGroundContact(observation_, body(), pose_, ground_y_mm_);
  const Eigen::Vector3d by_height = PelvisFromSilhouette(observation_, body(), pose_);
  EXPECT_LT((placement_with(PlacementSource::kGround, true, false) - by_ground).norm(), 1e-9);
  EXPECT_LT((placement_with(PlacementSource::kGround, false, true) - by_height).norm(), 1e-9);
  EXPECT_LT((placement_with(PlacementSource::kHeight, true, true) - by_height).norm(), 1e-9);
}

// The frame-resolution box (Observation::frame_box_px): the frame
// silhouette's extent in likelihood pixels, finer than the likelihood
// silhouette's; the height placement reads it when present.
TEST(FrameSilhouetteBoxTest, MeasuresTheFrameSilhouettesExtentInLikelihoodPixels) {
  Camera frame =
      LookAtCamera(Eigen::Vector3d(0, 1400, -5000), Eigen::Vector3d(0, 900, 0), 640, 480, 60.0);
  ObservationOptions options;  // 160 x 120: 4 frame pixels per likelihood pixel
  cv::Mat mask(480, 640, CV_8UC1, cv::Scalar(0));
  mask(cv::Rect(202, 101, 79, 199)).setTo(7);  // columns 202..280, rows 101..299
  const std::optional<cv::Rect2d> box = FrameSilhouetteBox(mask, frame, options);
  ASSERT_TRUE(box.has_value());
  EXPECT_DOUBLE_EQ(box->x, 50.5);
  EXPECT_DOUBLE_EQ(box->y, 25.25);
  EXPECT_DOUBLE_EQ(box->width, 19.75);
  EXPECT_DOUBLE_EQ(box->height, 49.75);
  // The likelihood silhouette's box is whole pixels.
  const cv::Rect coarse = cv::boundingRect(LikelihoodSilhouette(mask, frame, options));
  EXPECT_NE(coarse.height, box->height);
  EXPECT_FALSE(FrameSilhouetteBox(cv::Mat(480, 640, CV_8UC1, cv::Scalar(0)), frame, options));
  EXPECT_THROW(FrameSilhouetteBox(cv::Mat(240, 320, CV_8UC1, cv::Scalar(0)), frame, options),
               Error);
}

TEST_F(GroundPlacementTest, HeightPlacementReadsTheFrameBox) {
  const Eigen::Vector3d center = camera_.CenterInWorld();
  const Eigen::Vector3d plain = PelvisFromSilhouette(observation_, body(), pose_);
  Observation boxed = observation_;
  const cv::Rect2d rect(cv::boundingRect(observation_.silhouette));
  boxed.frame_box_px = rect;
  EXPECT_LT((PelvisFromSilhouette(boxed, body(), pose_) - plain).norm(), 1e-6);
  // A box 4 % shorter about the same centre: the body is placed about 4 % farther.
  const double shrink = 0.04 * rect.height;
  boxed.frame_box_px = cv::Rect2d(rect.x, rect.y + 0.5 * shrink, rect.width, rect.height - shrink);
  const double ratio =
      (PelvisFromSilhouette(boxed, body(), pose_) - center).norm() / (plain - center).norm();
  EXPECT_NEAR(ratio, 1.0 / 0.96, 0.01);
}

}  // namespace
}  // namespace llctrack
