// End-to-end: `llctrack background` on a synthetic video of a moving blob.
#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <string>

#include "cli_fixture.h"

namespace llctrack::testing {
namespace {

class BackgroundCli : public CliTest {};

// Stripes and a gradient: a known scene that the blob hides part of in every frame.
cv::Mat KnownScene() {
  cv::Mat scene(96, 128, CV_8UC3);
  for (int y = 0; y < scene.rows; ++y) {
    for (int x = 0; x < scene.cols; ++x) {
      scene.at<cv::Vec3b>(y, x) =
          cv::Vec3b(static_cast<uchar>(60 + x), static_cast<uchar>((x / 16) % 2 ? 180 : 90),
                    static_cast<uchar>(70 + y));
    }
  }
  return scene;
}

TEST_F(BackgroundCli, MedianRecoversTheSceneBehindAMovingBlob) {
  const cv::Mat scene = KnownScene();
  const fs::path video = scratch_ / "blob.avi";
  {
    cv::VideoWriter writer(video.string(), cv::CAP_FFMPEG,
                           cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0, scene.size());
    ASSERT_TRUE(writer.isOpened());
    for (int f = 0; f < 30; ++f) {
      cv::Mat frame = scene.clone();
      cv::circle(frame, cv::Point(5 * f, 48), 14, cv::Scalar(250, 250, 250), cv::FILLED);
      writer.write(frame);
    }
  }
  const fs::path out = scratch_ / "bg.png";
  const CliResult run =
      RunCli("background --video " + video.string() + " --out " + out.string(), scratch_);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const cv::Mat background = cv::imread(out.string(), cv::IMREAD_COLOR);
  ASSERT_EQ(background.size(), scene.size());
  cv::Mat difference;
  cv::absdiff(background, scene, difference);
  double worst = 0.0;
  cv::minMaxLoc(difference.reshape(1), nullptr, &worst);
  // MJPG's loss is a few levels; the blob is 100+ levels brighter than the scene.
  EXPECT_LT(worst, 40.0);
  EXPECT_LT(cv::mean(difference)[0], 4.0);
}

TEST_F(BackgroundCli, BadOutputTypeAndMissingVideoAreOneLine) {
  const fs::path video = scratch_ / "none.avi";
  const CliResult missing =
      RunCli("background --video " + video.string() + " --out " + (scratch_ / "bg.png").string(),
             scratch_);
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_EQ(std::count(missing.err.begin(), missing.err.end(), '\n'), 1) << missing.err;
  EXPECT_NE(missing.err.find("none.avi"), std::string::npos) << missing.err;
  const CliResult bad_type =
      RunCli("background --video " + video.string() + " --out " + (scratch_ / "bg.xyz").string(),
             scratch_);
  EXPECT_EQ(bad_type.exit_code, 2);
  EXPECT_NE(bad_type.err.find("bg.xyz: cannot write an image of this type"), std::string::npos)
      << bad_type.err;
  EXPECT_FALSE(fs::exists(scratch_ / "bg.png"));
}

}  // namespace
}  // namespace llctrack::testing
