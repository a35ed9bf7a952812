#include "llctrack/track/auto_camera.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "likelihood/likelihood_test_scene.h"
#include "llctrack/track/hypothesis_cost.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

using testing::LikelihoodScene;

constexpr double kPi = 3.14159265358979323846;

// The rows of a person's sole (on the ground) and crown (height_mm above
// it) at (x, z) as `camera` projects them.
SilhouetteExtent ProjectedPerson(const Camera& camera, double x, double z, double height_mm) {
  const Eigen::Vector2d sole = camera.Project({x, 0, z});
  const Eigen::Vector2d crown = camera.Project({x, height_mm, z});
  return {crown.y(), sole.y(), sole.x()};
}

TEST(AutoCamera, CameraStandsAtItsHeightTiltedDown) {
  const Camera camera = AutoCamera(640, 480, 60.0, 1500.0, 10.0);
  EXPECT_NO_THROW(camera.Validate("auto"));
  EXPECT_NEAR((camera.CenterInWorld() - Eigen::Vector3d(0, 1500, 0)).norm(), 0.0, 1e-9);
  // The optical axis meets the ground 1500 / tan(10 deg) ahead.
  const double ahead = 1500.0 / std::tan(10.0 * kPi / 180.0);
  const Eigen::Vector2d centre = camera.Project({0, 0, ahead});
  EXPECT_NEAR(centre.x(), 319.5, 1e-6);
  EXPECT_NEAR(centre.y(), 239.5, 1e-6);
  EXPECT_NEAR(camera.K(0, 0), 320.0 / std::tan(30.0 * kPi / 180.0), 1e-9);
  ASSERT_TRUE(camera.ground_plane.has_value());
  EXPECT_EQ(*camera.ground_plane, Eigen::Vector4d(0, 1, 0, 0));
}

// A walk towards the camera (its depth changes) fixes height and tilt.
TEST(AutoCamera, RecoversHeightAndTiltFromAWalkInDepth) {
  for (const auto& [height, tilt] : {std::pair{1400.0, 5.0}, {3000.0, 25.0}, {1200.0, -4.0}}) {
    const Camera truth = AutoCamera(640, 480, 60.0, height, tilt);
    std::vector<SilhouetteExtent> extents;
    for (double z = 3000; z <= 9000; z += 250) {
      extents.push_back(ProjectedPerson(truth, 0.2 * (z - 6000), z, 1700.0));
    }
    AutoCameraOptions options;
    options.horizontal_fov_deg = 60.0;
    options.tilt_step_deg = 0.05;
    const AutoCameraEstimate estimate = EstimateAutoCamera(extents, 640, 480, options);
    EXPECT_NEAR(estimate.height_mm, height, 0.01 * height) << tilt;
    EXPECT_NEAR(estimate.tilt_deg, tilt, 0.2) << height;
    EXPECT_LT(estimate.rms_px, 0.2);
    EXPECT_EQ(estimate.frames_used, static_cast<int>(extents.size()));
  }
}

// A walk at one depth leaves tilt and height traded against each other: the
// estimate still explains the rows, and the prior keeps it nearer level.
TEST(AutoCamera, ASideOnWalkIsExplainedByALevellerCamera) {
  const Camera truth = AutoCamera(640, 480, 60.0, 1600.0, 8.0);
  std::vector<SilhouetteExtent> extents;
  for (double x = -2000; x <= 2000; x += 200)
    extents.push_back(ProjectedPerson(truth, x, 6000, 1700));
  const AutoCameraEstimate estimate = EstimateAutoCamera(extents, 640, 480, {});
  EXPECT_LT(estimate.rms_px, 0.5);
  EXPECT_LT(std::abs(estimate.tilt_deg), 8.0);
  // The person's foot row still places it 6 m ahead, give or take the default field of view.
  const Eigen::Vector2d sole = estimate.camera.Project({0, 0, 6000});
  EXPECT_GT(sole.y(), 239.5);
}

TEST(AutoCamera, WholeSilhouettesOnly) {
  AutoCameraOptions options;
  cv::Mat mask(100, 200, CV_8UC1, cv::Scalar(0));
  EXPECT_FALSE(WholeSilhouetteExtent(mask, options));
  mask(cv::Rect(50, 10, 20, 60)).setTo(255);
  const auto extent = WholeSilhouetteExtent(mask, options);
  ASSERT_TRUE(extent);
  EXPECT_DOUBLE_EQ(extent->top_px, 9.5);
  EXPECT_DOUBLE_EQ(extent->bottom_px, 69.5);
  EXPECT_DOUBLE_EQ(extent->center_x_px, 59.5);
  mask(cv::Rect(0, 40, 5, 5)).setTo(255);  // something at the left border: cut off
  EXPECT_FALSE(WholeSilhouetteExtent(mask, options));
  EXPECT_THROW(EstimateAutoCamera({*extent, *extent}, 200, 100, options), Error);
  options.horizontal_fov_deg = 5;
  EXPECT_THROW(EstimateAutoCamera({*extent, *extent, *extent}, 200, 100, options), Error);
}

double HighestPoint(BodyGeometry geometry) {
  for (TaperedCylinder& part : geometry.parts) {
    part.start_mm.y() = -part.start_mm.y();
    part.end_mm.y() = -part.end_mm.y();
  }
  return -HypothesisCost::LowestPoint(geometry);
}

// The synthetic clip: CMU 39_01 rendered by a camera 2.6 m above the ground
// that watches the walk come diagonally towards it; the person's height is
// its walking crown height (the median over frames, measured on the body).
// Height within 10 %, tilt within 2.5 degrees.
TEST(AutoCamera, RecoversAKnownCameraFromARenderedWalk) {
  const LikelihoodScene& scene = LikelihoodScene::Get();
  std::vector<BodyGeometry> bodies;
  double ground = std::numeric_limits<double>::infinity();
  for (int f = 0; f < scene.motion.NumFrames(); f += 6) {
    bodies.push_back(scene.Geometry(scene.Channels(f)));
    ground = std::min(ground, HypothesisCost::LowestPoint(bodies.back()));
  }
  std::vector<double> crowns;
  for (const BodyGeometry& body : bodies) crowns.push_back(HighestPoint(body) - ground);
  std::nth_element(crowns.begin(), crowns.begin() + crowns.size() / 2, crowns.end());
  const double person_height = crowns[crowns.size() / 2];

  const auto pelvis = [&](int f) {
    return ComputeJointPositions(scene.motion.skeleton, scene.Channels(f)).front();
  };
  const Eigen::Vector3d start = pelvis(0), end = pelvis(scene.motion.NumFrames() - 1);
  const Eigen::Vector3d along =
      Eigen::Vector3d(end.x() - start.x(), 0, end.z() - start.z()).normalized();
  const Eigen::Vector3d side(-along.z(), 0, along.x());
  const Eigen::Vector3d target(0.5 * (start.x() + end.x()), ground + 900,
                               0.5 * (start.z() + end.z()));
  const double camera_height = 2600.0;
  Eigen::Vector3d center = target + 3500 * along + 2500 * side;
  center.y() = ground + camera_height;
  const Camera camera = LookAtCamera(center, target, 640, 480, 60.0);
  const Eigen::Vector3d offset = target - center;
  const double tilt = std::atan2(-offset.y(), std::hypot(offset.x(), offset.z())) * 180.0 / kPi;

  AutoCameraOptions options;
  options.horizontal_fov_deg = 60.0;
  options.person_height_mm = person_height;
  GlContext context;
  Renderer renderer(context);
  std::vector<SilhouetteExtent> extents;
  for (const BodyGeometry& body : bodies) {
    const RenderedView view = renderer.Render(body, camera, camera.width, camera.height);
    if (auto extent = WholeSilhouetteExtent(view.silhouette, options)) extents.push_back(*extent);
  }
  ASSERT_GE(extents.size(), 20u);
  const AutoCameraEstimate estimate = EstimateAutoCamera(extents, 640, 480, options);
  // The sole seen lowest is the nearer foot, up to half a stride from
  // under the crown: the bounds hold that bias.
  EXPECT_NEAR(estimate.height_mm, camera_height, 0.1 * camera_height);
  EXPECT_NEAR(estimate.tilt_deg, tilt, 2.5);
  EXPECT_LT(estimate.rms_px, 3.0);
}

}  // namespace
}  // namespace llctrack
