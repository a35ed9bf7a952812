#include "llctrack/render/overlay.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "llctrack/body/markers.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

// A standing figure facing +Z, pelvis at (0, 900, 0), world mm.
MarkerPositions StandingMarkers() {
  MarkerPositions m(kNumMarkers);
  auto set = [&](MarkerId id, double x, double y, double z) {
    m[static_cast<int>(id)] = {x, y, z};
  };
  set(MarkerId::kPelvis, 0, 900, 0);
  set(MarkerId::kThorax, 0, 1400, 0);
  set(MarkerId::kHead, 0, 1650, 0);
  set(MarkerId::kLeftShoulder, 180, 1400, 0);
  set(MarkerId::kLeftElbow, 200, 1120, 0);
  set(MarkerId::kLeftWrist, 210, 880, 0);
  set(MarkerId::kRightShoulder, -180, 1400, 0);
  set(MarkerId::kRightElbow, -200, 1120, 0);
  set(MarkerId::kRightWrist, -210, 880, 0);
  set(MarkerId::kLeftHip, 90, 900, 0);
  set(MarkerId::kLeftKnee, 95, 480, 0);
  set(MarkerId::kLeftAnkle, 100, 80, 0);
  set(MarkerId::kRightHip, -90, 900, 0);
  set(MarkerId::kRightKnee, -95, 480, 0);
  set(MarkerId::kRightAnkle, -100, 80, 0);
  return m;
}

Subject UniformSubject(double radius) {
  Subject s;
  for (auto& r : s.radii) r = {radius, radius};
  return s;
}

TEST(OverlayTest, CylindersFollowTheMarkers) {
  const MarkerPositions m = StandingMarkers();
  const BodyGeometry body = CylindersFromMarkers(m, UniformSubject(50));
  ASSERT_EQ(body.parts.size(), 10u);
  for (const TaperedCylinder& c : body.parts) {
    EXPECT_DOUBLE_EQ(c.start_radius_mm, 50);
    if (c.part == BodyPart::kLeftLowerLeg) {
      EXPECT_EQ(c.start_mm, m[static_cast<int>(MarkerId::kLeftKnee)]);
      EXPECT_EQ(c.end_mm, m[static_cast<int>(MarkerId::kLeftAnkle)]);
    }
  }
  EXPECT_THROW(CylindersFromMarkers(MarkerPositions(3), UniformSubject(50)), Error);
}

TEST(OverlayTest, ModelIsDrawnWhereItProjectsAndOnlyThere) {
  GlContext context;
  Renderer renderer(context);
  const Camera camera = LookAtCamera({0, 1000, 4000}, {0, 900, 0}, 320, 240, 50);
  const cv::Mat frame(240, 320, CV_8UC3, cv::Scalar(20, 20, 20));
  const MarkerPositions m = StandingMarkers();
  const cv::Mat out = DrawOverlayFrame(frame, camera, renderer, m, &m, UniformSubject(60));
  ASSERT_EQ(out.rows, 240);
  ASSERT_EQ(out.cols, 320 + 240);  // frame + square side panel
  // Mid-torso is tinted (not the dark background); a corner is untouched.
  const Eigen::Vector2d torso = camera.ProjectPinhole({0, 1150, 0});
  const cv::Vec3b tinted = out.at<cv::Vec3b>(cvRound(torso.y()), cvRound(torso.x()));
  EXPECT_GT(tinted[1], 60);
  EXPECT_EQ(out.at<cv::Vec3b>(5, 300), cv::Vec3b(20, 20, 20));
  // The panel is light grey with the figure drawn on it.
  const cv::Mat panel = out(cv::Rect(320, 0, 240, 240));
  cv::Mat gray;
  cv::cvtColor(panel, gray, cv::COLOR_BGR2GRAY);
  EXPECT_GT(cv::countNonZero(gray < 200), 50);
}

TEST(OverlayTest, ContactSheetTilesImages) {
  std::vector<cv::Mat> images;
  for (int i = 0; i < 5; ++i) images.emplace_back(10, 20, CV_8UC3, cv::Scalar(i * 40, 0, 0));
  const cv::Mat sheet = ContactSheet(images, 2);
  ASSERT_EQ(sheet.rows, 30);
  ASSERT_EQ(sheet.cols, 40);
  EXPECT_EQ(sheet.at<cv::Vec3b>(25, 5)[0], 160);   // image 4: row 2, column 0
  EXPECT_EQ(sheet.at<cv::Vec3b>(25, 25)[0], 255);  // empty cell stays white
}

}  // namespace
}  // namespace llctrack
