// The person region (track/person_region.h): grown and clipped boxes, a
// silhouette cut to one person's region (another blob dropped, an almost
// empty region emptied), a box mapped to the likelihood's camera against
// cv::undistortPoints, the filled body silhouette's area against a
// side-on cylinder's projected rectangle, and the IoU of masks.
#include "llctrack/track/person_region.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace llctrack {
namespace {

Camera TestCamera() {
  // 4 m in front of the world origin, looking along +z, slight distortion.
  Camera camera;
  camera.width = 640;
  camera.height = 480;
  camera.K << 500, 0, 320, 0, 500, 240, 0, 0, 1;
  camera.t = Eigen::Vector3d(0, 0, 4000);
  camera.distortion << -0.05, 0.01, 0, 0, 0;
  return camera;
}

TEST(PersonRegionTest, GrowRegionAddsTheMarginTimesTheHeightAndClipsToTheImage) {
  const cv::Size image(100, 80);
  EXPECT_EQ(GrowRegion(cv::Rect2d(20, 10, 10, 40), 0.25, image), cv::Rect(10, 0, 30, 60));
  EXPECT_EQ(GrowRegion(cv::Rect2d(20.5, 10.5, 10, 20), 0.0, image), cv::Rect(20, 10, 11, 21));
  EXPECT_EQ(GrowRegion(cv::Rect2d(90, 70, 20, 20), 0.5, image), cv::Rect(80, 60, 20, 20));
  EXPECT_TRUE(GrowRegion(cv::Rect2d(200, 10, 10, 10), 0.1, image).empty());
}

TEST(PersonRegionTest, TheRegionKeepsItsPersonAndDropsAnother) {
  cv::Mat silhouette = cv::Mat::zeros(80, 100, CV_8UC1);
  cv::rectangle(silhouette, cv::Rect(10, 10, 10, 40), cv::Scalar(255), cv::FILLED);  // the person
  cv::rectangle(silhouette, cv::Rect(60, 20, 15, 50), cv::Scalar(255), cv::FILLED);  // another
  const PersonView view = RestrictToRegion(silhouette, cv::Rect(5, 5, 30, 50), 0.05);
  EXPECT_TRUE(view.present);
  EXPECT_EQ(cv::countNonZero(view.silhouette), 10 * 40);
  EXPECT_EQ(cv::countNonZero(view.silhouette(cv::Rect(10, 10, 10, 40))), 10 * 40);
  // 400 px of a 30 x 50 region is 27 %: below a 30 % threshold the region is emptied.
  const PersonView absent = RestrictToRegion(silhouette, cv::Rect(5, 5, 30, 50), 0.3);
  EXPECT_FALSE(absent.present);
  EXPECT_EQ(cv::countNonZero(absent.silhouette), 0);
  EXPECT_FALSE(RestrictToRegion(silhouette, cv::Rect(40, 0, 15, 80), 0.0).present);  // empty
  EXPECT_FALSE(RestrictToRegion(silhouette, cv::Rect(), 0.0).present);
}

TEST(PersonRegionTest, ABoxMapsToTheUndistortedPixelsOfTheScaledCamera) {
  const Camera frame = TestCamera();
  Camera small = ScaleCamera(frame, 320, 240);
  small.distortion.setZero();
  const cv::Rect2d box(500, 60, 40, 120);  // near the corner, where the distortion shows
  // cv::undistortPoints with the scaled camera's matrix as P: the edge
  // midpoints in the small camera's ideal pixels.
  cv::Mat K, dist, P;
  cv::eigen2cv(frame.K, K);
  cv::eigen2cv(Eigen::Matrix<double, 5, 1>(frame.distortion), dist);
  cv::eigen2cv(small.K, P);
  const std::vector<cv::Point2d> midpoints = {
      {500, 120}, {540, 120}, {520, 60}, {520, 180}};  // left, right, top, bottom
  std::vector<cv::Point2d> ideal;
  cv::undistortPoints(
      midpoints, ideal, K, dist, cv::noArray(), P,
      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-12));
  const cv::Rect2d mapped = BoxInCamera(box, frame, small);
  EXPECT_NEAR(mapped.x, ideal[0].x, 1e-3);
  EXPECT_NEAR(mapped.x + mapped.width, ideal[1].x, 1e-3);
  EXPECT_NEAR(mapped.y, ideal[2].y, 1e-3);
  EXPECT_NEAR(mapped.y + mapped.height, ideal[3].y, 1e-3);
  // Without distortion it is the scaling alone: u' = (u + 0.5) s - 0.5.
  Camera pinhole = frame;
  pinhole.distortion.setZero();
  const cv::Rect2d scaled = BoxInCamera(box, pinhole, small);
  EXPECT_NEAR(scaled.x, (500 + 0.5) * 0.5 - 0.5, 1e-9);
  EXPECT_NEAR(scaled.y, (60 + 0.5) * 0.5 - 0.5, 1e-9);
  EXPECT_NEAR(scaled.width, 20, 1e-9);
  EXPECT_NEAR(scaled.height, 60, 1e-9);
}

TEST(PersonRegionTest, ASideOnCylinderFillsItsProjectedRectangle) {
  Camera camera = TestCamera();
  camera.distortion.setZero();
  // A vertical cylinder of radius 100 mm and length 1600 mm, 4 m away:
  // 2 * 100 * 500 / 4000 = 25 px wide and 1600 * 500 / 4000 = 200 px tall,
  // plus the caps seen from 11.3 degrees above and below: half an ellipse of
  // 12.5 x 2.45 px at each end (pi * 12.5 * 2.45 = 96 px together).
  BodyGeometry body;
  body.parts.push_back(
      TaperedCylinder::Between(BodyPart::kTorso, {0, -800, 0}, {0, 800, 0}, 100, 100));
  const cv::Mat mask = BodySilhouette(body, camera, 640, 480);
  EXPECT_NEAR(cv::countNonZero(mask), 5096.0, 0.02 * 5096);
  EXPECT_EQ(mask.at<uchar>(240, 320), 255);
  EXPECT_EQ(mask.at<uchar>(240, 334), 0);
  EXPECT_EQ(mask.at<uchar>(100, 320), 0);
  // At half the resolution, a quarter of the pixels.
  EXPECT_NEAR(cv::countNonZero(BodySilhouette(body, camera, 320, 240)), 5096.0 / 4,
              0.04 * 5096 / 4);
}

TEST(PersonRegionTest, IouOfMasks) {
  cv::Mat a = cv::Mat::zeros(40, 40, CV_8UC1), b = a.clone();
  cv::rectangle(a, cv::Rect(0, 0, 20, 10), cv::Scalar(255), cv::FILLED);
  EXPECT_EQ(SilhouetteIou(a, a), 1.0);
  EXPECT_EQ(SilhouetteIou(a, b), 0.0);
  cv::rectangle(b, cv::Rect(10, 0, 20, 10), cv::Scalar(1), cv::FILLED);  // any non-zero value
  EXPECT_DOUBLE_EQ(*SilhouetteIou(a, b), 100.0 / 300.0);
  EXPECT_FALSE(SilhouetteIou(cv::Mat::zeros(4, 4, CV_8UC1), cv::Mat::zeros(4, 4, CV_8UC1)));
}

}  // namespace
}  // namespace llctrack
