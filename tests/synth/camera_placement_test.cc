#include "llctrack/synth/camera_placement.h"

#include <gtest/gtest.h>

#include <cmath>

#include "llctrack/util/error.h"

namespace llctrack {
namespace {

// A walk along `direction` (ground plane) with a sideways pelvis sway.
std::vector<Eigen::Vector3d> SwayingWalk(const Eigen::Vector3d& direction, int frames) {
  const Eigen::Vector3d side = Eigen::Vector3d::UnitY().cross(direction);
  std::vector<Eigen::Vector3d> pelvis;
  for (int f = 0; f < frames; ++f) {
    const double along = 40.0 * f;
    pelvis.push_back(Eigen::Vector3d(300, 900, -200) + along * direction +
                     35.0 * std::sin(0.4 * f) * side);
  }
  return pelvis;
}

// A box of points the size of a person around every pelvis position.
std::vector<Eigen::Vector3d> BodyPoints(const std::vector<Eigen::Vector3d>& pelvis) {
  std::vector<Eigen::Vector3d> points;
  for (const Eigen::Vector3d& p : pelvis)
    for (int corner = 0; corner < 8; ++corner)
      points.push_back(p + Eigen::Vector3d(corner & 1 ? 250 : -250, corner & 2 ? 850 : -900,
                                           corner & 4 ? 200 : -200));
  return points;
}

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

TEST(CameraPlacementTest, WalkDirectionIgnoresTheSway) {
  const Eigen::Vector3d direction(std::cos(0.5), 0.0, std::sin(0.5));
  EXPECT_LT(AngleDeg(EstimateWalkDirection(SwayingWalk(direction, 90)), direction), 1.0);
  std::vector<Eigen::Vector3d> back = SwayingWalk(direction, 90);
  std::reverse(back.begin(), back.end());
  EXPECT_LT(AngleDeg(EstimateWalkDirection(back), -direction), 1.0);
}

TEST(CameraPlacementTest, StandingStillFallsBackToForward) {
  const std::vector<Eigen::Vector3d> still(20, Eigen::Vector3d(5, 900, 7));
  EXPECT_TRUE(EstimateWalkDirection(still).isApprox(Eigen::Vector3d::UnitZ()));
}

TEST(CameraPlacementTest, FourCamerasAroundTheWalkSeeEverything) {
  const Eigen::Vector3d direction(std::cos(-2.0), 0.0, std::sin(-2.0));
  const std::vector<Eigen::Vector3d> pelvis = SwayingWalk(direction, 100);  // 4 m
  const std::vector<Eigen::Vector3d> points = BodyPoints(pelvis);
  CameraRigOptions options;
  const std::vector<Camera> cameras = PlaceCamerasAroundWalk(points, pelvis, options);
  ASSERT_EQ(cameras.size(), 4u);
  Eigen::Vector3d low = points[0], high = points[0];
  for (const Eigen::Vector3d& p : points) {
    low = low.cwiseMin(p);
    high = high.cwiseMax(p);
  }
  const Eigen::Vector3d center = 0.5 * (low + high);
  const double expected_azimuth[] = {45, 135, 225, 315};
  for (size_t k = 0; k < cameras.size(); ++k) {
    const Camera& camera = cameras[k];
    EXPECT_EQ(camera.name, "cam" + std::to_string(k));
    EXPECT_EQ(camera.width, 640);
    EXPECT_EQ(camera.height, 480);
    const Eigen::Vector3d c = camera.CenterInWorld();
    EXPECT_NEAR(c.y(), options.lens_height_mm, 1e-6);
    // Azimuth from the walking direction, about +Y.
    const Eigen::Vector3d ground(c.x() - center.x(), 0.0, c.z() - center.z());
    const double azimuth =
        std::atan2(direction.cross(ground).y(), direction.dot(ground)) * 180.0 / M_PI;
    EXPECT_NEAR(std::remainder(azimuth - expected_azimuth[k], 360.0), 0.0, 0.5) << k;
    // Everything in view with the margin, and the fit is tight (not far away).
    const double ratio = ViewFitRatio(camera, points, options.margin_fraction);
    EXPECT_LE(ratio, 1.0);
    EXPECT_GT(ratio, 0.95);
    EXPECT_TRUE(AllPointsInView(camera, points, 0.05 * camera.height));
    // It looks at the centre of the walk.
    const Eigen::Vector2d middle = camera.Project(center);
    EXPECT_NEAR(middle.x(), camera.K(0, 2), 1.0);
    EXPECT_NEAR(middle.y(), camera.K(1, 2), 1.0);
  }
}

// A chained long walk (mocap/chain_walks.h) goes around a square: the rig
// must frame the whole square, each camera from its own side.
TEST(CameraPlacementTest, FourCamerasSeeAWalkAroundASquare) {
  std::vector<Eigen::Vector3d> pelvis;
  Eigen::Vector3d position(-2500, 900, -2500), direction = Eigen::Vector3d::UnitZ();
  for (int side = 0; side < 8; ++side) {  // twice around, 5 m sides
    for (const Eigen::Vector3d& p : SwayingWalk(direction, 125))
      pelvis.push_back(position + p - SwayingWalk(direction, 1).front());
    position += 5000.0 * direction;
    direction = Eigen::Vector3d(direction.z(), 0.0, -direction.x());  // left turn
  }
  const std::vector<Eigen::Vector3d> body = BodyPoints(pelvis);
  CameraRigOptions options;
  options.width = 320;
  options.height = 240;
  const std::vector<Camera> cameras = PlaceCamerasAroundWalk(body, pelvis, options);
  ASSERT_EQ(cameras.size(), 4u);
  std::vector<Eigen::Vector3d> offsets;  // camera centres from the square's centre, on the ground
  for (const Camera& camera : cameras) {
    EXPECT_TRUE(AllPointsInView(camera, body, 0.1 * 120)) << camera.name;
    Eigen::Vector3d centre = -camera.R.transpose() * camera.t;
    centre.y() = 0.0;
    offsets.push_back(centre);
    EXPECT_GT(centre.norm(), 5000.0) << camera.name;  // outside the square
  }
  for (size_t k = 0; k < 4; ++k) EXPECT_NEAR(AngleDeg(offsets[k], offsets[(k + 1) % 4]), 90.0, 1.0);
}

TEST(CameraPlacementTest, ViewFitRatioMeasuresTheReachTowardsTheBorder) {
  const Camera camera =
      LookAtCamera(Eigen::Vector3d(0, 1000, -5000), Eigen::Vector3d(0, 1000, 0), 640, 480, 60.0);
  // A point projecting halfway from the principal point to the right border.
  const double fx = camera.K(0, 0);
  const double half_reach_x = 0.5 * (639 - camera.K(0, 2));
  const Eigen::Vector3d point(-half_reach_x * 5000.0 / fx, 1000, 0);  // image x = -world x here
  const Eigen::Vector2d px = camera.Project(point);
  ASSERT_NEAR(px.x(), camera.K(0, 2) + half_reach_x, 1e-6);
  EXPECT_NEAR(ViewFitRatio(camera, {point}, 0.0), 0.5, 1e-9);
  EXPECT_NEAR(ViewFitRatio(camera, {point}, 0.5), 1.0, 1e-9);
  EXPECT_TRUE(std::isinf(ViewFitRatio(camera, {Eigen::Vector3d(0, 1000, -6000)}, 0.0)));
  EXPECT_FALSE(AllPointsInView(camera, {Eigen::Vector3d(0, 1000, -6000)}, 0.0));
}

TEST(CameraPlacementTest, BadOptionsAreUserErrors) {
  CameraRigOptions options;
  options.num_cameras = 0;
  std::string why;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("cameras"), std::string::npos);
  const std::vector<Eigen::Vector3d> pelvis = SwayingWalk(Eigen::Vector3d::UnitX(), 10);
  EXPECT_THROW(PlaceCamerasAroundWalk(BodyPoints(pelvis), pelvis, options), Error);
  EXPECT_THROW(PlaceCamerasAroundWalk({}, pelvis, CameraRigOptions()), Error);
}

}  // namespace
}  // namespace llctrack
