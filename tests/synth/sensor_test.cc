#include "llctrack/synth/sensor.h"

#include <gtest/gtest.h>

namespace llctrack {
namespace {

cv::Mat Gray(float value) { return cv::Mat(120, 160, CV_32FC3, cv::Scalar::all(value)); }

TEST(SensorTest, NoiseHasTheRequestedSpreadAndGainStaysBounded) {
  SensorOptions options;
  options.noise_sigma = 3.0;
  options.flicker_sigma = 0.02;
  options.max_flicker = 0.03;
  for (int frame = 0; frame < 20; ++frame) {
    const std::uint64_t seed = FrameSeed(5, 1, frame);
    const double gain = ExposureGain(options, seed);
    EXPECT_GE(gain, 0.97);
    EXPECT_LE(gain, 1.03);
    const cv::Mat out = ExposeFrame(Gray(0.5f), options, seed);
    ASSERT_EQ(out.type(), CV_8UC3);
    cv::Scalar mean, stddev;
    cv::meanStdDev(out.reshape(1), mean, stddev);
    EXPECT_NEAR(mean[0], 127.5 * gain, 0.3);
    EXPECT_NEAR(stddev[0], 3.0, 0.25);  // quantisation adds 1/12 to the variance
  }
}

TEST(SensorTest, FlickerVariesBetweenFrames) {
  SensorOptions options;
  double low = 2, high = 0;
  for (int frame = 0; frame < 50; ++frame) {
    const double gain = ExposureGain(options, FrameSeed(1, 0, frame));
    low = std::min(low, gain);
    high = std::max(high, gain);
  }
  EXPECT_GT(high - low, 0.01);
}

TEST(SensorTest, DeterministicPerSeedAndExactWithoutNoise) {
  SensorOptions options;
  const cv::Mat a = ExposeFrame(Gray(0.3f), options, FrameSeed(2, 0, 4));
  const cv::Mat b = ExposeFrame(Gray(0.3f), options, FrameSeed(2, 0, 4));
  const cv::Mat c = ExposeFrame(Gray(0.3f), options, FrameSeed(2, 0, 5));
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_INF), 0.0);
  EXPECT_NE(FrameSeed(2, 0, 4), FrameSeed(2, 1, 4));

  SensorOptions clean;
  clean.noise_sigma = 0;
  clean.flicker_sigma = 0;
  const cv::Mat exact = ExposeFrame(Gray(0.4f), clean, 1);
  EXPECT_EQ(exact.at<cv::Vec3b>(7, 9), cv::Vec3b(102, 102, 102));  // 0.4 * 255 = 102
  // Saturation instead of wrap-around.
  EXPECT_EQ(ExposeFrame(Gray(1.5f), clean, 1).at<cv::Vec3b>(0, 0), cv::Vec3b(255, 255, 255));
}

TEST(SensorTest, BadOptionsAreRejected) {
  SensorOptions options;
  options.noise_sigma = -1;
  std::string why;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_FALSE(why.empty());
  options = SensorOptions();
  options.max_flicker = 0.7;
  EXPECT_FALSE(options.Check(nullptr));
  EXPECT_TRUE(SensorOptions().Check(nullptr));
}

}  // namespace
}  // namespace llctrack
