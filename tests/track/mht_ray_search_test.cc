#include "llctrack/track/mht_ray_search.h"

#include <gtest/gtest.h>

#include <cmath>

#include "llctrack/track/mht.h"
#include "toy_problem.h"

namespace llctrack {
namespace {

using testing::ToyProblem;

MhtOptions ToyOptions(bool ray_search) {
  MhtOptions options;
  options.modes = 3;
  options.temperature = 1.0;  // the toy cost is an exact negative log-likelihood
  options.ray_search.enabled = ray_search;
  return options;
}

TEST(MhtRaySearchTest, HorizontalRayOffsetsAndStepPrior) {
  const Eigen::Vector3d ray =
      HorizontalRay(Eigen::Vector3d(0, 1500, 0), Eigen::Vector3d(3000, 900, 4000));
  EXPECT_NEAR((ray - Eigen::Vector3d(0.6, 0, 0.8)).norm(), 0, 1e-12);
  EXPECT_TRUE(HorizontalRay(Eigen::Vector3d(5, 2000, 5), Eigen::Vector3d(5, 900, 5)).isZero());

  MhtRaySearchOptions options;
  options.steps = 3;
  options.step_mm = 40;
  EXPECT_EQ(RayOffsetsMm(options), (std::vector<double>{40, -40, 80, -80, 120, -120}));
  EXPECT_EQ(options.ExtraEvaluations(), options.modes * 6 * options.samples_per_offset);

  // A step of 30 along the ray and 40 across it (vertical): 30^2 / 900 +
  // 40^2 / 100 = 17; with no ray, isotropic: 2500 / 100.
  const Eigen::Vector3d step = 30 * ray + Eigen::Vector3d(0, 40, 0);
  EXPECT_NEAR(PelvisStepSquared(step, ray, 100, 900), 17.0, 1e-9);
  EXPECT_NEAR(PelvisStepSquared(step, Eigen::Vector3d::Zero(), 100, 900), 25.0, 1e-9);
}

TEST(MhtRaySearchTest, InvalidOptionsAreRejected) {
  std::string error;
  MhtOptions options;
  EXPECT_TRUE(options.Check(&error));
  options.ray_search.step_mm = 0;
  EXPECT_FALSE(options.Check(&error));
  EXPECT_NE(error.find("step_mm"), std::string::npos);
  options = MhtOptions();
  options.ray_search.modes = 0;
  EXPECT_FALSE(options.Check(&error));
  options = MhtOptions();
  options.ray_search.ray_sd_mm = std::nan("");
  EXPECT_FALSE(options.Check(&error));
}

// A walker seen from a camera on its left (-x): the likelihood is broad
// along the viewing ray (60 mm, one camera's weak depth) and sharp across it.
struct RayProblem {
  ToyProblem problem;
  Eigen::Vector3d camera_mm;
};

RayProblem MakeRayProblem(int frames) {
  RayProblem ray;
  std::vector<Eigen::VectorXd> poses(frames, Eigen::Vector2d(0.2, 0.0));
  ray.problem.targets = testing::WalkerTargets(testing::ToyWalkerDynamics(1.0 / 30), poses);
  ray.problem.scale = Eigen::VectorXd(StateDims(2));
  ray.problem.scale << 60, 15, 15, 0.04, 0.1, 0.1;
  ray.camera_mm = ray.problem.targets[0].segment<3>(kStatePelvisRow) - Eigen::Vector3d(4000, 0, 0);
  return ray;
}

// Tracks frames 1.. from frame 0's state with the pelvis moved `start_off_mm`
// along the ray; the last estimate's pelvis error along the ray, mm.
double FinalAlongRayError(const MhtOptions& options, RayProblem ray, double start_off_mm,
                          bool set_camera, std::vector<FrameEstimate>* estimates = nullptr) {
  MhtTracker tracker(options, testing::TwoToyClusters(), testing::ToyWalkerDynamics(1.0 / 30));
  Eigen::VectorXd start = ray.problem.targets[0];
  start.segment<3>(kStatePelvisRow) += start_off_mm * Eigen::Vector3d::UnitX();
  std::mt19937_64 rng(11);
  tracker.Initialize(start, rng);
  if (set_camera) tracker.SetCameraCenter(ray.camera_mm);
  FrameEstimate estimate;
  for (int f = 1; f < static_cast<int>(ray.problem.targets.size()); ++f) {
    estimate = tracker.Update(ray.problem.CostAt(f), rng);
    if (estimates) estimates->push_back(estimate);
  }
  const Eigen::Vector3d target = ray.problem.targets.back().segment<3>(kStatePelvisRow);
  const Eigen::Vector3d pelvis = estimate.state.segment<3>(kStatePelvisRow);
  return std::abs((pelvis - target).dot(HorizontalRay(ray.camera_mm, target)));
}

// Started 150 mm too far along the ray, the MHT alone stays there (its
// prior holds each frame's pelvis step to ~10 mm in every direction, and its
// isotropic samples rarely improve one direction); the ray search takes most
// of the error back within a few frames. Started right, it stays right.
TEST(MhtRaySearchTest, RecoversAPelvisStartedOffAlongTheRay) {
  const RayProblem ray = MakeRayProblem(11);
  EXPECT_GT(FinalAlongRayError(ToyOptions(false), ray, 150, true), 130.0);
  EXPECT_LT(FinalAlongRayError(ToyOptions(true), ray, 150, true), 60.0);
  EXPECT_LT(FinalAlongRayError(ToyOptions(true), ray, 0, true), 10.0);
}

// Off, or on without a camera centre, the MHT is unchanged: the same
// estimates to the bit and the same evaluations; on, each frame adds the
// search's seeds to the first batch (no extra batch).
TEST(MhtRaySearchTest, OffLeavesTheTrackerUnchanged) {
  const RayProblem ray = MakeRayProblem(6);
  std::vector<FrameEstimate> plain, off_with_camera, on_without_camera, on;
  FinalAlongRayError(ToyOptions(false), ray, 100, false, &plain);
  FinalAlongRayError(ToyOptions(false), ray, 100, true, &off_with_camera);
  FinalAlongRayError(ToyOptions(true), ray, 100, false, &on_without_camera);
  RayProblem counted = ray;
  MhtTracker tracker(ToyOptions(true), testing::TwoToyClusters(),
                     testing::ToyWalkerDynamics(1.0 / 30));
  std::mt19937_64 rng(11);
  tracker.Initialize(ray.problem.targets[0], rng);
  tracker.SetCameraCenter(ray.camera_mm);
  const FrameEstimate first = tracker.Update(counted.problem.CostAt(1), rng);
  ASSERT_EQ(plain.size(), 5u);
  for (size_t f = 0; f < plain.size(); ++f) {
    EXPECT_EQ(plain[f].state, off_with_camera[f].state);
    EXPECT_EQ(plain[f].state, on_without_camera[f].state);
    EXPECT_EQ(plain[f].evaluations, on_without_camera[f].evaluations);
  }
  EXPECT_EQ(first.evaluations,
            plain[0].evaluations + ToyOptions(true).ray_search.ExtraEvaluations());
  EXPECT_EQ(counted.problem.batches, 1 + ToyOptions(true).search_rounds);
}

}  // namespace
}  // namespace llctrack
