#include "llctrack/synth/background.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace llctrack {
namespace {

std::vector<Camera> TwoCameras() {
  const Eigen::Vector3d target(0, 900, 0);
  return {LookAtCamera(Eigen::Vector3d(4000, 1350, 4000), target, 160, 120, 55.0),
          LookAtCamera(Eigen::Vector3d(-4000, 1350, 3000), target, 160, 120, 55.0)};
}

TEST(BackgroundTest, CourtyardEnclosesTheCameras) {
  const std::vector<Camera> cameras = TwoCameras();
  const Backdrop b = LayoutBackdrop(cameras, Eigen::Vector3d(0, 900, 0), Eigen::Vector3d::UnitZ(),
                                    -20.0, 3, 1500.0);
  EXPECT_DOUBLE_EQ(b.ground_y_mm, -20.0);
  for (const Camera& camera : cameras) {
    const Eigen::Vector3d c = camera.CenterInWorld() - b.center_mm;
    EXPECT_LE(std::abs(c.z()) + 1500.0, b.half_length_mm + 1e-9);
    EXPECT_LE(std::abs(c.x()) + 1500.0, b.half_width_mm + 1e-9);
  }
}

TEST(BackgroundTest, TextureIsAFunctionOfTheWorldPoint) {
  const Backdrop b =
      LayoutBackdrop(TwoCameras(), Eigen::Vector3d(0, 900, 0), Eigen::Vector3d::UnitZ(), 0.0, 7);
  // The same ground point and the same wall point seen from two places.
  for (const Eigen::Vector3d& point :
       {Eigen::Vector3d(123.0, 0.0, 456.0), Eigen::Vector3d(b.half_width_mm, 1700.0, 800.0)}) {
    const Eigen::Vector3d from_a(3000, 1350, 2000), from_b(-2500, 1600, -1000);
    const Eigen::Vector3f seen_a = BackdropRadiance(b, from_a, (point - from_a).normalized());
    const Eigen::Vector3f seen_b = BackdropRadiance(b, from_b, (point - from_b).normalized());
    EXPECT_LT((seen_a - seen_b).norm(), 1e-4f) << point.transpose();
  }
  // Looking up: sky, bluish (B > R in BGR order).
  const Eigen::Vector3f sky =
      BackdropRadiance(b, Eigen::Vector3d(0, 1350, 0), Eigen::Vector3d(0.1, 1.0, 0.2).normalized());
  EXPECT_GT(sky[0], sky[2]);
}

TEST(BackgroundTest, RenderIsDeterministicTexturedAndSeeded) {
  const std::vector<Camera> cameras = TwoCameras();
  const Backdrop b1 =
      LayoutBackdrop(cameras, Eigen::Vector3d(0, 900, 0), Eigen::Vector3d::UnitZ(), 0.0, 1);
  Backdrop b2 = b1;
  b2.seed = 2;
  const cv::Mat first = RenderBackdrop(cameras[0], b1);
  const cv::Mat again = RenderBackdrop(cameras[0], b1);
  const cv::Mat other = RenderBackdrop(cameras[0], b2);
  ASSERT_EQ(first.type(), CV_32FC3);
  ASSERT_EQ(first.size(), cv::Size(160, 120));
  EXPECT_EQ(cv::norm(first, again, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(first, other, cv::NORM_L1) / first.total(), 0.01);
  double low = 0, high = 0;
  cv::minMaxLoc(first.reshape(1), &low, &high);
  EXPECT_GE(low, 0.0);
  EXPECT_LE(high, 1.0);
  // Textured: neighbouring pixels differ (not a flat fill) in the lower half (ground).
  cv::Mat gray;
  cv::cvtColor(first, gray, cv::COLOR_BGR2GRAY);
  cv::Mat dx;
  cv::absdiff(gray(cv::Rect(0, 60, 159, 60)), gray(cv::Rect(1, 60, 159, 60)), dx);
  EXPECT_GT(cv::mean(dx)[0], 0.003);
}

TEST(BackgroundTest, FractalNoiseIsBoundedAndSmooth) {
  for (int i = 0; i < 200; ++i) {
    const double x = 0.37 * i, y = -0.21 * i;
    const float n = FractalNoise(9, x, y, 3);
    EXPECT_GE(n, 0.0f);
    EXPECT_LE(n, 1.0f);
    EXPECT_LT(std::abs(FractalNoise(9, x + 1e-4, y, 3) - n), 1e-2f);
    EXPECT_EQ(n, FractalNoise(9, x, y, 3));
  }
}

}  // namespace
}  // namespace llctrack
