// The person region (track/person_region.h): grown and clipped boxes, a
// silhouette cut to one person's region (another blob dropped, an almost
// empty region emptied), the body's image box against cv::projectPoints of
// its cylinders' end points, the filled body silhouette's area against a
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

TEST(PersonRegionTest, TheBodyBoxBoundsTheProjectedEndPoints) {
  const Camera camera = TestCamera();
  BodyGeometry body;
  body.parts.push_back(
      TaperedCylinder::Between(BodyPart::kTorso, {-300, -800, 0}, {200, 700, 300}, 100, 80));
  body.parts.push_back(
      TaperedCylinder::Between(BodyPart::kHead, {400, 100, -200}, {500, 300, 0}, 60, 60));
  std::vector<cv::Point3d> points;
  for (const TaperedCylinder& part : body.parts) {
    for (const Eigen::Vector3d& p : {part.start_mm, part.end_mm})
      points.emplace_back(p.x(), p.y(), p.z());
  }
  cv::Mat K, dist, R;
  cv::eigen2cv(camera.K, K);
  cv::eigen2cv(Eigen::Matrix<double, 5, 1>(camera.distortion), dist);
  cv::eigen2cv(camera.R, R);
  cv::Mat rvec, tvec = (cv::Mat_<double>(3, 1) << camera.t.x(), camera.t.y(), camera.t.z());
  cv::Rodrigues(R, rvec);
  std::vector<cv::Point2d> projected;
  cv::projectPoints(points, rvec, tvec, K, dist, projected);
  double min_x = 1e9, min_y = 1e9, max_x = -1e9, max_y = -1e9;
  for (const cv::Point2d& p : projected) {
    min_x = std::min(min_x, p.x);
    min_y = std::min(min_y, p.y);
    max_x = std::max(max_x, p.x);
    max_y = std::max(max_y, p.y);
  }
  const cv::Rect2d box = BodyImageBox(body, camera);
  EXPECT_NEAR(box.x, min_x, 1e-3);
  EXPECT_NEAR(box.y, min_y, 1e-3);
  EXPECT_NEAR(box.x + box.width, max_x, 1e-3);
  EXPECT_NEAR(box.y + box.height, max_y, 1e-3);

  BodyGeometry behind;
  behind.parts.push_back(
      TaperedCylinder::Between(BodyPart::kTorso, {0, 0, -5000}, {0, 100, -5000}, 50, 50));
  EXPECT_EQ(BodyImageBox(behind, camera).area(), 0.0);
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
