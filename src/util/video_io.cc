#include "llctrack/util/video_io.h"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <string_view>

#include "llctrack/util/error.h"

namespace llctrack {

namespace {

// The image format whose signature starts `head`; empty for none.
std::string ImageSignature(const std::string& head) {
  const auto starts = [&head](std::string_view magic, size_t at = 0) {
    return head.size() >= at + magic.size() && head.compare(at, magic.size(), magic) == 0;
  };
  using namespace std::string_view_literals;
  if (starts("\x89PNG\r\n\x1a\n"sv)) return "PNG";
  if (starts("\xff\xd8\xff"sv)) return "JPEG";
  if (starts("BM"sv)) return "BMP";
  if (starts("II*\0"sv) || starts("MM\0*"sv)) return "TIFF";
  if (starts("RIFF"sv) && starts("WEBP"sv, 8)) return "WebP";
  if (starts("GIF87a"sv) || starts("GIF89a"sv)) return "GIF";
  if (starts("\0\0\0\x0cjP  "sv) || starts("\xff\x4f\xff\x51"sv)) return "JPEG 2000";
  if (starts("\x76\x2f\x31\x01"sv)) return "OpenEXR";
  if (head.size() >= 3 && head[0] == 'P' && head[1] >= '1' && head[1] <= '7' &&
      std::isspace(static_cast<unsigned char>(head[2]))) {
    return "PNM";
  }
  return "";
}

}  // namespace

void QuietFfmpegLogging() {
  ::setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", /*overwrite=*/0);  // -8: AV_LOG_QUIET
}

std::string StillImageFormat(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return "";
  std::string head(16, '\0');
  std::ifstream file(path, std::ios::binary);
  file.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<size_t>(std::max<std::streamsize>(0, file.gcount())));
  const std::string format = ImageSignature(head);
  if (format.empty()) return "";
  cv::VideoCapture video(path, cv::CAP_FFMPEG);
  cv::Mat frame;
  if (!video.isOpened() || !video.read(frame)) return "";  // OpenVideo's error to report
  return video.read(frame) ? "" : format;                  // a second frame: a video
}

cv::VideoCapture OpenVideo(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) ThrowFileError(path, "no such video file");
  if (!std::filesystem::is_regular_file(path, ec)) ThrowFileError(path, "not a video file");
  if (std::filesystem::file_size(path, ec) == 0) ThrowFileError(path, "empty video file");
  cv::VideoCapture video(path, cv::CAP_FFMPEG);
  if (!video.isOpened()) {
    ThrowFileError(path, "cannot decode the video (not a video FFmpeg reads, or truncated)");
  }
  return video;
}

VideoReader::VideoReader(const std::string& path, bool hold_to_declared_count)
    : path_(path), capture_(OpenVideo(path)), hold_to_declared_count_(hold_to_declared_count) {
  const double count = capture_.get(cv::CAP_PROP_FRAME_COUNT);
  declared_frames_ = std::isfinite(count) && count > 0 && count < 1e9 ? static_cast<int>(count) : 0;
  const double fps = capture_.get(cv::CAP_PROP_FPS);
  fps_ = std::isfinite(fps) && fps > 0 ? fps : 0.0;
}

bool VideoReader::Read(cv::Mat* frame) {
  if (capture_.read(*frame) && !frame->empty()) {
    if (frame->type() == CV_8UC1) cv::cvtColor(*frame, *frame, cv::COLOR_GRAY2BGR);
    if (frame->type() != CV_8UC3) {
      ThrowFileError(path_, "frame " + std::to_string(frames_read_) +
                                " is not 8-bit colour or greyscale (OpenCV type " +
                                std::to_string(frame->type()) + ")");
    }
    ++frames_read_;
    return true;
  }
  // One frame short is tolerated: a count estimated from the duration rounds.
  if (hold_to_declared_count_ && frames_read_ + 1 < declared_frames_) {
    ThrowFileError(path_, "decoding stopped at frame " + std::to_string(frames_read_) +
                              " but the container declares " + std::to_string(declared_frames_) +
                              " frames: the video is truncated or corrupt");
  }
  return false;
}

int CheckVideoDecodes(const std::string& path, int max_frames) {
  VideoReader reader(path);
  cv::Mat frame;
  while ((max_frames <= 0 || reader.frames_read() < max_frames) && reader.Read(&frame)) {
  }
  return reader.frames_read();
}

}  // namespace llctrack
