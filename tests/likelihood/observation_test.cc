#include "llctrack/likelihood/observation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "llctrack/likelihood/distance_transform.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

Camera TestCamera(int width, int height) {
  return LookAtCamera(Eigen::Vector3d(0, 1000, -4000), Eigen::Vector3d(0, 900, 0), width, height,
                      60.0);
}

TEST(SilhouetteEdges, RectangleGivesItsBorderPixels) {
  cv::Mat mask(20, 30, CV_8UC1, cv::Scalar(0));
  mask(cv::Rect(5, 4, 10, 6)).setTo(255);
  const cv::Mat edges = SilhouetteEdges(mask);
  cv::Mat expected(20, 30, CV_8UC1, cv::Scalar(0));
  cv::rectangle(expected, cv::Rect(5, 4, 10, 6), cv::Scalar(255), 1);
  EXPECT_EQ(cv::countNonZero(edges != expected), 0);
  EXPECT_EQ(cv::countNonZero(edges), 2 * 10 + 2 * 6 - 4);
}

TEST(SilhouetteEdges, ImageBorderIsNotAnEdge) {
  cv::Mat mask(10, 10, CV_8UC1, cv::Scalar(0));
  mask(cv::Rect(0, 0, 4, 10)).setTo(255);  // touches left, top and bottom borders
  const cv::Mat edges = SilhouetteEdges(mask);
  EXPECT_EQ(cv::countNonZero(edges), 10);  // only column 3
  EXPECT_EQ(cv::countNonZero(edges.col(3)), 10);
  const cv::Mat full(10, 10, CV_8UC1, cv::Scalar(255));
  EXPECT_EQ(cv::countNonZero(SilhouetteEdges(full)), 0);
}

TEST(MakeObservation, DownsamplesAndBuildsDistances) {
  const Camera camera = TestCamera(640, 480);
  cv::Mat silhouette(480, 640, CV_8UC1, cv::Scalar(0));
  silhouette(cv::Rect(200, 100, 80, 240)).setTo(255);  // exactly 50x60 .. at 1/4 scale
  ObservationOptions options;
  options.truncation_px = 6;
  const Observation obs = MakeObservation(silhouette, camera, options);
  ASSERT_EQ(obs.width(), 160);
  ASSERT_EQ(obs.height(), 120);
  EXPECT_EQ(obs.camera.width, 160);
  EXPECT_NEAR(obs.camera.K(0, 0), camera.K(0, 0) / 4, 1e-9);
  EXPECT_EQ(obs.silhouette_area_px, 20 * 60);
  EXPECT_EQ(cv::countNonZero(obs.silhouette(cv::Rect(50, 25, 20, 60))), 20 * 60);
  EXPECT_EQ(obs.edge_points.size(), static_cast<size_t>(2 * 20 + 2 * 60 - 4));
  cv::Mat brute;
  BruteForceDistanceTransform(obs.edges, 6.0f, &brute);
  EXPECT_LT(cv::norm(brute, obs.edge_distance, cv::NORM_INF), 1e-5);
  EXPECT_EQ(obs.silhouette_distance.at<float>(50, 60), 0.0f);
  EXPECT_FLOAT_EQ(obs.silhouette_distance.at<float>(50, 73), 4.0f);  // 4 px right of x = 69
  EXPECT_EQ(obs.SilhouetteAreaIn(cv::Rect(0, 0, 160, 120)), 1200);
  EXPECT_EQ(obs.SilhouetteAreaIn(cv::Rect(60, 0, 100, 50)), 10 * 25);
  EXPECT_EQ(obs.SilhouetteAreaIn(cv::Rect(-10, -10, 5, 5)), 0);
}

// Edges through the middle of likelihood pixels (odd frame coordinates at
// 2 x 2): the half-covered pixels alternate, so the downsampled area is the
// frame's area / 4 and the outline does not grow.
TEST(MakeObservation, SplitsHalfCoveredPixelsOnACheckerboard) {
  const Camera camera = TestCamera(640, 480);
  cv::Mat silhouette(480, 640, CV_8UC1, cv::Scalar(0));
  silhouette(cv::Rect(201, 101, 80, 240)).setTo(255);  // every edge halves a pixel
  ObservationOptions options;
  options.width = 320;
  options.height = 240;
  const Observation obs = MakeObservation(silhouette, camera, options);
  // Inside: 39 x 119 full pixels; of the 2 x (39 + 119) half-covered edge
  // pixels those with x + y even (19, 19, 59 and 59); the 4 quarter-covered
  // corners are out. (Counting every half-covered pixel in gave 316 more.)
  EXPECT_EQ(obs.silhouette_area_px, 39 * 119 + 2 * 19 + 2 * 59);
  for (int x = 101; x <= 139; ++x) {  // the top edge row alternates
    EXPECT_EQ(obs.silhouette.at<uchar>(50, x), (x + 50) % 2 == 0 ? 255 : 0) << x;
  }
  EXPECT_EQ(obs.silhouette.at<uchar>(50, 100), 0);  // a quarter-covered corner
  EXPECT_EQ(obs.silhouette.at<uchar>(51, 101), 255);
}

TEST(MakeObservation, EmptyAndFullSilhouettesHaveNoEdgesAndFiniteDistances) {
  const Camera camera = TestCamera(320, 240);
  ObservationOptions options;
  for (int value : {0, 255}) {
    const cv::Mat silhouette(240, 320, CV_8UC1, cv::Scalar(value));
    const Observation obs = MakeObservation(silhouette, camera, options);
    EXPECT_TRUE(obs.edge_points.empty());
    double lo, hi;
    cv::minMaxLoc(obs.edge_distance, &lo, &hi);
    EXPECT_EQ(lo, options.truncation_px);
    EXPECT_EQ(hi, options.truncation_px);
    EXPECT_EQ(obs.silhouette_area_px, value ? 160 * 120 : 0);
  }
}

TEST(MakeObservation, RemovesLensDistortion) {
  // A disc drawn where the distorted camera sees a world point must land,
  // in the observation, where the pinhole camera projects that point.
  Camera camera = TestCamera(640, 480);
  camera.distortion << -0.25, 0.05, 0.0, 0.0, 0.0;
  const Eigen::Vector3d point(1800, 300, 0);  // off-centre, where distortion is strong
  const Eigen::Vector2d distorted = camera.Project(point);
  const Eigen::Vector2d pinhole = camera.ProjectPinhole(point);
  ASSERT_GT((distorted - pinhole).norm(), 8.0);
  cv::Mat silhouette(480, 640, CV_8UC1, cv::Scalar(0));
  cv::circle(silhouette,
             cv::Point(int(std::lround(distorted.x())), int(std::lround(distorted.y()))), 12,
             cv::Scalar(255), cv::FILLED);
  ObservationOptions options;
  options.width = 640;
  options.height = 480;
  const Observation obs = MakeObservation(silhouette, camera, options);
  EXPECT_EQ(obs.camera.distortion.norm(), 0.0);
  const cv::Moments m = cv::moments(obs.silhouette, true);
  EXPECT_NEAR(m.m10 / m.m00, pinhole.x(), 1.0);
  EXPECT_NEAR(m.m01 / m.m00, pinhole.y(), 1.0);
}

TEST(MakeObservation, InTwoStepsIsTheSameBitForBit) {
  Camera camera = TestCamera(640, 480);
  camera.distortion << -0.2, 0.04, 0.001, -0.002, 0.0;
  cv::Mat silhouette(480, 640, CV_8UC1, cv::Scalar(0));
  cv::ellipse(silhouette, cv::Point(300, 250), cv::Size(61, 173), 17, 0, 360, cv::Scalar(7),
              cv::FILLED);  // any non-zero value is the person
  cv::circle(silhouette, cv::Point(420, 120), 23, cv::Scalar(255), cv::FILLED);
  ObservationOptions options;
  options.width = 320;
  options.height = 240;
  options.truncation_px = 7;
  const Observation one = MakeObservation(silhouette, camera, options);
  const cv::Mat small = LikelihoodSilhouette(silhouette, camera, options);
  ASSERT_EQ(small.size(), cv::Size(320, 240));
  EXPECT_EQ(cv::countNonZero((small != 0) & (small != 255)), 0);  // 0/255 only
  const Observation two = ObservationFromSilhouette(small.clone(), camera, options);
  auto same = [](const cv::Mat& a, const cv::Mat& b) {
    return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
  };
  EXPECT_TRUE(same(one.silhouette, two.silhouette));
  EXPECT_TRUE(same(one.edges, two.edges));
  EXPECT_TRUE(same(one.edge_distance, two.edge_distance));
  EXPECT_TRUE(same(one.silhouette_distance, two.silhouette_distance));
  EXPECT_TRUE(same(one.silhouette_integral, two.silhouette_integral));
  EXPECT_EQ(one.edge_points, two.edge_points);
  EXPECT_GT(one.silhouette_area_px, 0);
  EXPECT_EQ(one.silhouette_area_px, two.silhouette_area_px);
  EXPECT_EQ(one.truncation_px, two.truncation_px);
  EXPECT_EQ(one.camera.K, two.camera.K);
  EXPECT_EQ(two.camera.distortion.norm(), 0.0);
  EXPECT_THROW(ObservationFromSilhouette(small(cv::Rect(0, 0, 160, 120)), camera, options), Error);
  EXPECT_THROW(ObservationFromSilhouette(cv::Mat(240, 320, CV_32F), camera, options), Error);
}

TEST(MakeObservation, RejectsMismatchedInput) {
  const Camera camera = TestCamera(640, 480);
  ObservationOptions options;
  EXPECT_THROW(MakeObservation(cv::Mat(240, 320, CV_8UC1, cv::Scalar(0)), camera, options), Error);
  EXPECT_THROW(MakeObservation(cv::Mat(480, 640, CV_8UC3, cv::Scalar(0)), camera, options), Error);
  options.width = 160;
  options.height = 160;  // not 4:3
  EXPECT_THROW(MakeObservation(cv::Mat(480, 640, CV_8UC1, cv::Scalar(0)), camera, options), Error);
  options.height = 120;
  options.truncation_px = 0;
  EXPECT_THROW(MakeObservation(cv::Mat(480, 640, CV_8UC1, cv::Scalar(0)), camera, options), Error);
}

TEST(ParseResolution, AcceptsWidthXHeightOnly) {
  EXPECT_EQ(ParseResolution("160x120", "--resolution"), cv::Size(160, 120));
  EXPECT_EQ(ParseResolution("320x240", "--resolution"), cv::Size(320, 240));
  for (const char* bad :
       {"", "160", "x120", "160x", "160x-1", "0x120", "16ax120", "160x120x2", "1e3x120"}) {
    EXPECT_THROW(ParseResolution(bad, "--resolution"), Error) << bad;
  }
  try {
    ParseResolution("abc", "--resolution");
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--resolution"), std::string::npos);
  }
}

}  // namespace
}  // namespace llctrack
