#include "llctrack/render/overlay_framing.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "llctrack/body/markers.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

// A walker's 15 markers at pelvis (x, 900, z), its limbs swinging with `phase`.
MarkerPositions WalkerMarkers(double x, double z, double phase) {
  MarkerPositions m(kNumMarkers);
  auto set = [&](MarkerId id, double dx, double y, double dz) {
    m[static_cast<int>(id)] = {x + dx, y, z + dz};
  };
  const double swing = 300 * std::sin(phase);
  set(MarkerId::kPelvis, 0, 900, 0);
  set(MarkerId::kThorax, 0, 1400, 0);
  set(MarkerId::kHead, 0, 1650, 0);
  set(MarkerId::kLeftShoulder, 0, 1400, 180);
  set(MarkerId::kLeftElbow, 0.5 * swing, 1120, 200);
  set(MarkerId::kLeftWrist, swing, 880, 210);
  set(MarkerId::kRightShoulder, 0, 1400, -180);
  set(MarkerId::kRightElbow, -0.5 * swing, 1120, -200);
  set(MarkerId::kRightWrist, -swing, 880, -210);
  set(MarkerId::kLeftHip, 0, 900, 90);
  set(MarkerId::kLeftKnee, -0.5 * swing, 480, 95);
  set(MarkerId::kLeftAnkle, -swing, 80, 100);
  set(MarkerId::kRightHip, 0, 900, -90);
  set(MarkerId::kRightKnee, 0.5 * swing, 480, -95);
  set(MarkerId::kRightAnkle, swing, 80, -100);
  return m;
}

// A side-on camera 12 m from a walk along x: the person is about a sixth of
// the frame's height.
Camera FarSideCamera() { return LookAtCamera({0, 1200, -12000}, {0, 900, 0}, 640, 480, 60.0); }

TEST(OverlayFraming, CropFollowsASmallWalkerAndHoldsItsMarkers) {
  const Camera camera = FarSideCamera();
  std::vector<MarkerPositions> walk;
  std::vector<cv::Rect2d> boxes;
  for (int f = 0; f < 120; ++f) {
    walk.push_back(WalkerMarkers(-4000 + 60.0 * f, 0, 0.4 * f));
    boxes.push_back(PersonBoxInImage(camera, walk.back()));
  }
  const std::vector<cv::Rect> windows = OverlayCropWindows(boxes, {640, 480});
  ASSERT_EQ(windows.size(), walk.size());
  const cv::Rect frame(0, 0, 640, 480);
  for (size_t f = 0; f < walk.size(); ++f) {
    EXPECT_EQ(windows[f].size(), windows.front().size());
    EXPECT_EQ(windows[f] & frame, windows[f]) << f;
    for (const Eigen::Vector3d& marker : walk[f]) {
      const Eigen::Vector2d pixel = camera.Project(marker);
      EXPECT_TRUE(windows[f].contains(cv::Point(std::floor(pixel.x()), std::floor(pixel.y()))))
          << "frame " << f << " marker at " << pixel.transpose();
    }
  }
  // Smaller than the frame, at its aspect ratio.
  EXPECT_LT(windows.front().height, 300);
  EXPECT_NEAR(static_cast<double>(windows.front().width) / windows.front().height, 640.0 / 480,
              0.01);
}

// The limbs' swing and box noise move the box centre by several pixels per
// frame; the window moves by about the walk's own steady pace.
TEST(OverlayFraming, CropDoesNotJitter) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 4.0);
  std::vector<cv::Rect2d> boxes;
  for (int f = 0; f < 150; ++f) {
    boxes.emplace_back(100 + 2.0 * f + noise(rng), 200 + noise(rng), 30 + noise(rng), 80);
  }
  const std::vector<cv::Rect> windows = OverlayCropWindows(boxes, {640, 480});
  ASSERT_EQ(windows.size(), boxes.size());
  double box_steps = 0, window_steps = 0;
  for (size_t f = 1; f < boxes.size(); ++f) {
    box_steps += std::abs((boxes[f].x + 0.5 * boxes[f].width) -
                          (boxes[f - 1].x + 0.5 * boxes[f - 1].width) - 2.0);
    window_steps += std::abs(windows[f].x - windows[f - 1].x - 2.0);
  }
  EXPECT_LT(window_steps, 0.25 * box_steps);
}

TEST(OverlayFraming, NoCropForALargePerson) {
  std::vector<cv::Rect2d> boxes = {{100, 40, 120, 380}, {110, 40, 120, 380}};
  EXPECT_TRUE(OverlayCropWindows(boxes, {640, 480}).empty());
  EXPECT_TRUE(OverlayCropWindows({}, {640, 480}).empty());
  OverlayCropOptions never;
  never.small_fraction = 0;
  EXPECT_TRUE(OverlayCropWindows({{100, 200, 10, 30}}, {640, 480}, never).empty());
  never.margin = 0.5;
  EXPECT_THROW(OverlayCropWindows({{100, 200, 10, 30}}, {640, 480}, never), Error);
}

TEST(OverlayFraming, ContactSheetCoversOnlyTrackedFrames) {
  std::vector<int> tracked;
  for (int f = 40; f < 100; ++f) tracked.push_back(f);
  EXPECT_EQ(ContactSheetFrames(tracked, 4), (std::vector<int>{40, 59, 79, 99}));
  EXPECT_EQ(ContactSheetFrames(tracked, 1), (std::vector<int>{40}));
  EXPECT_EQ(ContactSheetFrames({7, 9}, 5), (std::vector<int>{7, 9}));
  EXPECT_TRUE(ContactSheetFrames(tracked, 0).empty());
  EXPECT_TRUE(ContactSheetFrames({}, 3).empty());
}

}  // namespace
}  // namespace llctrack
