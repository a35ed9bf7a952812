#include "llctrack/util/video_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

namespace llctrack {
namespace {

namespace fs = std::filesystem;

class StillImageFormatTest : public ::testing::Test {
 protected:
  fs::path dir_ =
      fs::temp_directory_path() / ("llctrack_video_io_" + std::to_string(::getpid()) + "_" +
                                   ::testing::UnitTest::GetInstance()->current_test_info()->name());
  void SetUp() override { fs::create_directories(dir_); }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Image(const std::string& name) {
    const std::string path = (dir_ / name).string();
    cv::Mat image(48, 64, CV_8UC3, cv::Scalar(40, 90, 160));
    EXPECT_TRUE(cv::imwrite(path, image));
    return path;
  }
};

TEST_F(StillImageFormatTest, StillImagesAreNamedByTheirSignature) {
  EXPECT_EQ(StillImageFormat(Image("a.png")), "PNG");
  EXPECT_EQ(StillImageFormat(Image("a.jpg")), "JPEG");
  EXPECT_EQ(StillImageFormat(Image("a.bmp")), "BMP");
  EXPECT_EQ(StillImageFormat(Image("a.ppm")), "PNM");
  // The signature decides, not the name.
  const std::string renamed = (dir_ / "walk.mp4").string();
  fs::copy_file(Image("b.png"), renamed);
  EXPECT_EQ(StillImageFormat(renamed), "PNG");
}

TEST_F(StillImageFormatTest, VideosAndOtherFilesAreNotStills) {
  const std::string video = (dir_ / "walk.avi").string();
  {
    cv::VideoWriter writer(video, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25,
                           cv::Size(64, 48));
    ASSERT_TRUE(writer.isOpened());
    for (int i = 0; i < 3; ++i) writer.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(i * 50, 0, 0)));
  }
  EXPECT_EQ(StillImageFormat(video), "");
  std::ofstream(dir_ / "notes.txt") << "BMW is not a bitmap\n";
  EXPECT_EQ(StillImageFormat((dir_ / "notes.txt").string()), "");
  EXPECT_EQ(StillImageFormat((dir_ / "missing.png").string()), "");
  EXPECT_EQ(StillImageFormat(dir_.string()), "");
}

}  // namespace
}  // namespace llctrack
