#include "llctrack/track/body_estimation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "likelihood/likelihood_test_scene.h"
#include "llctrack/body/joint_names.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

using testing::LikelihoodScene;

constexpr int kFrame = 30;
constexpr double kHeightMm = 1700.0;

// The person of `truth`, rendered at 640 x 480 and seen at 320 x 240 at the
// frame's true pose and pelvis.
Observation PersonOf(const BodyModel& truth, const PoseState& pose) {
  const LikelihoodScene& scene = LikelihoodScene::Get();
  BodyGeometry geometry;
  truth.Pose(pose, &geometry, nullptr);
  const Camera camera = scene.CameraFor(kFrame);
  GlContext context;
  Renderer renderer(context);
  const RenderedView view = renderer.Render(geometry, camera, camera.width, camera.height);
  ObservationOptions options;
  options.width = 320;
  options.height = 240;
  return MakeObservation(view.silhouette, camera, options);
}

// A person `true_scale` times the nominal body of a 1.7 m person (bone
// lengths and radii).
Observation PersonScaledBy(double true_scale, const PoseParameterization& pose_vector,
                           const PoseState& pose) {
  const BodyEstimate nominal = NominalBody(LikelihoodScene::Get().motion.skeleton, kHeightMm);
  const BodyModel truth(ScaledSkeleton(nominal.skeleton, true_scale), pose_vector,
                        ScaledSubject(nominal.subject, nominal.skeleton, true_scale));
  return PersonOf(truth, pose);
}

// A person of `skeleton` (the nominal 1.7 m body's skeleton, edited) with the
// nominal body's radii.
Observation PersonWithSkeleton(const Skeleton& skeleton, const PoseParameterization& pose_vector,
                               const PoseState& pose) {
  const BodyEstimate nominal = NominalBody(LikelihoodScene::Get().motion.skeleton, kHeightMm);
  const BodyModel truth(skeleton, pose_vector, WithBoneLengthsOf(nominal.subject, skeleton));
  return PersonOf(truth, pose);
}

// The summed length (mm) of the bones named `bones` in `skeleton`.
double LengthOf(const Skeleton& skeleton, const std::vector<std::string>& bones) {
  double sum = 0;
  for (const auto& [name, length] : BoneLengthsMm(skeleton))
    if (std::find(bones.begin(), bones.end(), name) != bones.end()) sum += length;
  return sum;
}

TEST(BodyEstimation, NominalBodyHasTheRequestedStature) {
  const Skeleton& skeleton = LikelihoodScene::Get().motion.skeleton;
  for (double height : {1500.0, 1700.0, 1900.0}) {
    const BodyEstimate nominal = NominalBody(skeleton, height);
    EXPECT_NEAR(RestStatureMm(nominal.skeleton), kRestStaturePerHeight * height, 1e-6);
    std::string why;
    EXPECT_TRUE(nominal.subject.Matches(nominal.skeleton, &why)) << why;
  }
  EXPECT_THROW(NominalBody(skeleton, 100.0), Error);
}

TEST(BodyEstimation, AverageSkeletonHasTheMeanProportions) {
  const Skeleton& a = LikelihoodScene::Get().motion.skeleton;
  Skeleton b = ScaledSkeleton(a, 1.3);  // same proportions, another size
  b.joints[5].offset_mm *= 1.1;         // one bone 10 % longer
  const Skeleton mean = AverageSkeleton({a, b});
  const double sa = RestStatureMm(a), sb = RestStatureMm(b);
  const Eigen::Vector3d expected = 0.5 * (a.joints[5].offset_mm / sa + b.joints[5].offset_mm / sb);
  EXPECT_LT((mean.joints[5].offset_mm - expected).norm(), 1e-12);
  const Eigen::Vector3d other = 0.5 * (a.joints[9].offset_mm / sa + b.joints[9].offset_mm / sb);
  EXPECT_LT((mean.joints[9].offset_mm - other).norm(), 1e-12);
  Skeleton other_layout = a;
  other_layout.joints.pop_back();
  EXPECT_THROW(AverageSkeleton({a, other_layout}), Error);
}

// The synthetic check: a person 6 % larger or smaller than the nominal
// 1.7 m body is measured as such, to within 2 %.
TEST(BodyEstimation, RecoversAKnownScaleFromTheSilhouette) {
  const LikelihoodScene& scene = LikelihoodScene::Get();
  const PoseParameterization& pose_vector = scene.model->pose_parameterization();
  const PoseState pose = pose_vector.FromChannels(scene.Channels(kFrame));
  std::unique_ptr<Likelihood> likelihood = MakeLikelihood("raster", {});
  BodyEstimationOptions options;
  options.refine_radii = false;
  for (double true_scale : {0.94, 1.06}) {
    const Observation observation = PersonScaledBy(true_scale, pose_vector, pose);
    const BodyEstimate estimate = EstimateBody(observation, scene.motion.skeleton, pose_vector,
                                               pose, likelihood.get(), options);
    EXPECT_NEAR(estimate.scale, true_scale, 0.02) << true_scale;
    EXPECT_NEAR(estimate.height_mm / (kHeightMm * true_scale), 1.0, 0.02) << true_scale;
    EXPECT_NEAR(RestStatureMm(estimate.skeleton), kRestStaturePerHeight * kHeightMm * true_scale,
                0.02 * kRestStaturePerHeight * kHeightMm)
        << true_scale;
    EXPECT_LT(estimate.cost_scaled, estimate.cost_nominal);
  }
}

TEST(BodyEstimation, RefiningTheRadiiNeverRaisesTheFitCost) {
  const LikelihoodScene& scene = LikelihoodScene::Get();
  const PoseParameterization& pose_vector = scene.model->pose_parameterization();
  const PoseState pose = pose_vector.FromChannels(scene.Channels(kFrame));
  std::unique_ptr<Likelihood> likelihood = MakeLikelihood("raster", {});
  const Observation observation = PersonScaledBy(1.04, pose_vector, pose);
  BodyEstimationOptions options;  // the default radius margin, 1: the fit itself
  const BodyEstimate estimate = EstimateBody(observation, scene.motion.skeleton, pose_vector, pose,
                                             likelihood.get(), options);
  EXPECT_LE(estimate.cost_final, estimate.cost_scaled);
  std::string why;
  EXPECT_TRUE(estimate.subject.Matches(estimate.skeleton, &why)) << why;
  options.person_height_mm = 3000;
  EXPECT_THROW(EstimateBody(observation, scene.motion.skeleton, pose_vector, pose, likelihood.get(),
                            options),
               Error);
}

TEST(BodyEstimation, ScalingASegmentScalesItsBonesOnly) {
  const Skeleton& skeleton = LikelihoodScene::Get().motion.skeleton;
  const std::vector<std::string> legs = {"lfemur", "ltibia", "rfemur", "rtibia"};
  const std::vector<std::string> arms = {"lhumerus", "lradius", "rhumerus", "rradius"};
  const Skeleton longer = WithSegmentScaled(skeleton, 0, 1.1);  // "legs"
  EXPECT_STREQ(kLengthSegments[0], "legs");
  EXPECT_NEAR(LengthOf(longer, legs), 1.1 * LengthOf(skeleton, legs), 1e-9);
  EXPECT_NEAR(LengthOf(longer, arms), LengthOf(skeleton, arms), 1e-9);
  EXPECT_NEAR(LengthOf(longer, {"lfoot"}), LengthOf(skeleton, {"lfoot"}), 1e-9);
}

// A person whose torso and arms are not the average proportions' (torso
// 10 % longer, arms 10 % shorter, at the nominal height): the fitted
// lengths are the person's to within 3 %, and the fit lowers the cost.
TEST(BodyEstimation, FittingTheLengthsRecoversKnownSegmentLengths) {
  const LikelihoodScene& scene = LikelihoodScene::Get();
  const PoseParameterization& pose_vector = scene.model->pose_parameterization();
  const PoseState pose = pose_vector.FromChannels(scene.Channels(kFrame));
  std::unique_ptr<Likelihood> likelihood = MakeLikelihood("raster", {});
  const BodyEstimate nominal = NominalBody(scene.motion.skeleton, kHeightMm);
  const Skeleton true_skeleton =
      WithSegmentScaled(WithSegmentScaled(nominal.skeleton, 1, 1.1), 3, 0.9);
  const Observation observation = PersonWithSkeleton(true_skeleton, pose_vector, pose);
  BodyEstimationOptions options;
  options.refine_radii = false;
  options.fit_lengths = true;
  const BodyEstimate estimate = EstimateBody(observation, scene.motion.skeleton, pose_vector, pose,
                                             likelihood.get(), options);
  ASSERT_TRUE(estimate.lengths_fitted);
  EXPECT_LT(estimate.cost_lengths, estimate.cost_scaled);
  const std::vector<std::vector<std::string>> segments = {
      {"lfemur", "ltibia", "rfemur", "rtibia"},
      {"lowerback", "upperback", "thorax"},
      {"lhumerus", "lradius", "rhumerus", "rradius"}};
  for (const auto& bones : segments) {
    EXPECT_NEAR(LengthOf(estimate.skeleton, bones) / LengthOf(true_skeleton, bones), 1.0, 0.03)
        << bones.front();
  }
  std::string why;
  EXPECT_TRUE(estimate.subject.Matches(estimate.skeleton, &why)) << why;
  EXPECT_TRUE(estimate.ToJson().contains("length_scales"));
  options.length_sweeps = 0;
  EXPECT_THROW(EstimateBody(observation, scene.motion.skeleton, pose_vector, pose, likelihood.get(),
                            options),
               Error);
}

TEST(BodyEstimation, TurningTheHipJointsMirrorsLeftAndRight) {
  const Skeleton& skeleton = LikelihoodScene::Get().motion.skeleton;
  const Skeleton turned = WithHipJointsTurned(skeleton, 0.1);
  const int left = FindJoint(skeleton, "lfemur"), right = FindJoint(skeleton, "rfemur");
  ASSERT_GE(left, 0);
  ASSERT_GE(right, 0);
  // Both hips lower, by the same amount, and keep their bone lengths.
  EXPECT_LT(turned.joints[left].offset_mm.y(), skeleton.joints[left].offset_mm.y());
  EXPECT_LT(turned.joints[right].offset_mm.y(), skeleton.joints[right].offset_mm.y());
  EXPECT_NEAR(turned.joints[left].offset_mm.norm(), skeleton.joints[left].offset_mm.norm(), 1e-9);
  EXPECT_NEAR(turned.joints[left].offset_mm.y() - skeleton.joints[left].offset_mm.y(),
              turned.joints[right].offset_mm.y() - skeleton.joints[right].offset_mm.y(),
              0.05 * std::abs(skeleton.joints[left].offset_mm.y()));
}

// A person whose hip joints point 6 degrees lower than the average
// proportions': the fitted angle is within 3 degrees of it.
TEST(BodyEstimation, FittingTheHipsRecoversAKnownAngle) {
  const LikelihoodScene& scene = LikelihoodScene::Get();
  const PoseParameterization& pose_vector = scene.model->pose_parameterization();
  const PoseState pose = pose_vector.FromChannels(scene.Channels(kFrame));
  std::unique_ptr<Likelihood> likelihood = MakeLikelihood("raster", {});
  const BodyEstimate nominal = NominalBody(scene.motion.skeleton, kHeightMm);
  const Skeleton true_skeleton = WithHipJointsTurned(nominal.skeleton, 6.0 * M_PI / 180.0);
  const Observation observation = PersonWithSkeleton(true_skeleton, pose_vector, pose);
  BodyEstimationOptions options;
  options.refine_radii = false;
  options.fit_hip_directions = true;
  const BodyEstimate estimate = EstimateBody(observation, scene.motion.skeleton, pose_vector, pose,
                                             likelihood.get(), options);
  ASSERT_TRUE(estimate.hips_fitted);
  EXPECT_NEAR(estimate.hip_angle_deg, 6.0, 3.0);
  EXPECT_LT(estimate.cost_hips, estimate.cost_scaled);
  EXPECT_TRUE(estimate.ToJson().contains("hip_angle_deg"));
  options.hip_angle_step_deg = 0;
  EXPECT_THROW(EstimateBody(observation, scene.motion.skeleton, pose_vector, pose, likelihood.get(),
                            options),
               Error);
}

}  // namespace
}  // namespace llctrack
