#include "llctrack/util/video_io.h"

#include <cstdlib>
#include <filesystem>

#include "llctrack/util/error.h"

namespace llctrack {

cv::VideoCapture OpenVideo(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) ThrowFileError(path, "no such video file");
  if (!std::filesystem::is_regular_file(path, ec)) ThrowFileError(path, "not a video file");
  if (std::filesystem::file_size(path, ec) == 0) ThrowFileError(path, "empty video file");
  ::setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", /*overwrite=*/0);  // -8: AV_LOG_QUIET
  cv::VideoCapture video(path, cv::CAP_FFMPEG);
  if (!video.isOpened()) {
    ThrowFileError(path, "cannot decode the video (not a video FFmpeg reads, or truncated)");
  }
  return video;
}

}  // namespace llctrack
