#include "llctrack/track/subject_calibration.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "likelihood/likelihood_test_scene.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

using ::testing::HasSubstr;
using testing::LikelihoodScene;

constexpr int kFrame = 30;

// A person whose torso is narrower, thighs wider and head longer than the
// default subject's, rendered at 640 x 480 and seen at 320 x 240.
class SubjectCalibrationTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const LikelihoodScene& scene = LikelihoodScene::Get();
    const BodyModel& body = *scene.model;
    pose_ = body.pose_parameterization().FromChannels(scene.Channels(kFrame));
    truth_ = body.subject();
    truth_.Radii(BodyPart::kTorso) = Scaled(truth_.Radii(BodyPart::kTorso), 0.85);
    truth_.Radii(BodyPart::kLeftUpperLeg) = Scaled(truth_.Radii(BodyPart::kLeftUpperLeg), 1.15);
    truth_.Radii(BodyPart::kRightUpperLeg) = Scaled(truth_.Radii(BodyPart::kRightUpperLeg), 1.15);
    truth_.head_length_scale = 1.2;
    const Camera camera = scene.CameraFor(kFrame);
    GlContext context;
    Renderer renderer(context);
    const RenderedView view =
        renderer.Render(GeometryOf(truth_), camera, camera.width, camera.height);
    ObservationOptions options;
    options.width = 320;
    options.height = 240;
    observation_ = MakeObservation(view.silhouette, camera, options);
    likelihood_ = MakeLikelihood("raster", {});
  }

  static PartRadii Scaled(PartRadii radii, double factor) {
    return {radii.start_mm * factor, radii.end_mm * factor};
  }

  BodyGeometry GeometryOf(const Subject& subject) const {
    const BodyModel& body = *LikelihoodScene::Get().model;
    const BodyModel model(body.skeleton(), body.pose_parameterization(), subject);
    BodyGeometry geometry;
    model.Pose(pose_, &geometry, nullptr);
    return geometry;
  }

  PoseState pose_;
  Subject truth_;
  Observation observation_;
  std::unique_ptr<Likelihood> likelihood_;
};

TEST_F(SubjectCalibrationTest, RecoversTheRenderedPersonsProportions) {
  SubjectCalibrationOptions exact;
  exact.radius_margin = 1.0;
  const SubjectCalibration result = CalibrateSubject(observation_, *LikelihoodScene::Get().model,
                                                     pose_, likelihood_.get(), exact);
  EXPECT_NEAR(result.scales[0], 0.85, 0.03) << "torso";
  EXPECT_NEAR(result.scales[4], 1.15, 0.03) << "upper legs";
  EXPECT_NEAR(result.scales[7], 1.2, 0.06) << "head length";
  EXPECT_NEAR(result.subject.head_length_scale, result.scales[7], 1e-12);
  EXPECT_LT(result.cost_fit, 0.5 * result.cost_before) << result.cost_before;
  EXPECT_EQ(result.cost_after, result.cost_fit);
  EXPECT_GT(result.evaluations, kNumCalibrationScales);
}

TEST_F(SubjectCalibrationTest, TheMeasuredSubjectScoresTheReportedCost) {
  const SubjectCalibration result =
      CalibrateSubject(observation_, *LikelihoodScene::Get().model, pose_, likelihood_.get());
  const double cost = likelihood_->ScoreOne(observation_, GeometryOf(result.subject)).total;
  EXPECT_DOUBLE_EQ(cost, result.cost_after);
  const BodyModel& body = *LikelihoodScene::Get().model;
  EXPECT_DOUBLE_EQ(likelihood_->ScoreOne(observation_, GeometryOf(body.subject())).total,
                   result.cost_before);
  // Left and right share their scale.
  EXPECT_EQ(result.subject.Radii(BodyPart::kLeftUpperLeg).start_mm /
                body.subject().Radii(BodyPart::kLeftUpperLeg).start_mm,
            result.subject.Radii(BodyPart::kRightUpperLeg).start_mm /
                body.subject().Radii(BodyPart::kRightUpperLeg).start_mm);
}

TEST_F(SubjectCalibrationTest, NothingMovesWithoutRoomToMove) {
  SubjectCalibrationOptions fixed;
  fixed.min_scale = 1.0;
  fixed.max_scale = 1.0;
  fixed.radius_margin = 1.0;
  const SubjectCalibration result = CalibrateSubject(observation_, *LikelihoodScene::Get().model,
                                                     pose_, likelihood_.get(), fixed);
  for (double scale : result.scales) EXPECT_EQ(scale, 1.0);
  EXPECT_EQ(result.cost_after, result.cost_before);
}

TEST_F(SubjectCalibrationTest, TheMarginWidensTheFittedRadiiOnly) {
  const BodyModel& body = *LikelihoodScene::Get().model;
  SubjectCalibrationOptions exact, wide;
  exact.radius_margin = 1.0;
  wide.radius_margin = 1.2;
  const SubjectCalibration a =
      CalibrateSubject(observation_, body, pose_, likelihood_.get(), exact);
  const SubjectCalibration b = CalibrateSubject(observation_, body, pose_, likelihood_.get(), wide);
  for (int k = 0; k + 1 < kNumCalibrationScales; ++k)
    EXPECT_NEAR(b.scales[k], 1.2 * a.scales[k], 1e-12) << k;
  EXPECT_EQ(b.scales[kNumCalibrationScales - 1], a.scales[kNumCalibrationScales - 1]);
  EXPECT_EQ(b.cost_fit, a.cost_fit);
  EXPECT_NEAR(b.subject.Radii(BodyPart::kTorso).end_mm,
              1.2 * a.subject.Radii(BodyPart::kTorso).end_mm, 1e-9);
  // The reported cost is the widened body's: worse than the fit on a
  // person rendered from cylinders exactly.
  EXPECT_GT(b.cost_after, b.cost_fit);
}

TEST(SubjectCalibrationOptions, RejectsGridsThatCannotWork) {
  std::string error;
  EXPECT_TRUE(SubjectCalibrationOptions{}.Check(&error)) << error;
  SubjectCalibrationOptions bad;
  bad.min_scale = 1.2;
  EXPECT_FALSE(bad.Check(&error));
  EXPECT_THAT(error, HasSubstr("min_scale"));
  bad = {};
  bad.scale_step = 0;
  EXPECT_FALSE(bad.Check(&error));
  EXPECT_THAT(error, HasSubstr("scale_step"));
  bad = {};
  bad.sweeps = 0;
  EXPECT_FALSE(bad.Check(&error));
  EXPECT_THAT(error, HasSubstr("sweeps"));
  bad = {};
  bad.radius_margin = 0;
  EXPECT_FALSE(bad.Check(&error));
  EXPECT_THAT(error, HasSubstr("radius_margin"));
  const LikelihoodScene& scene = LikelihoodScene::Get();
  const PoseState pose = scene.model->pose_parameterization().FromChannels(scene.Channels(0));
  auto likelihood = MakeLikelihood("analytic", {});
  EXPECT_THROW(CalibrateSubject(Observation{}, *scene.model, pose, likelihood.get(), bad), Error);
}

}  // namespace
}  // namespace llctrack
