#include "llctrack/likelihood/background_source.h"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "llctrack/util/error.h"
#include "llctrack/util/video_io.h"

namespace llctrack {
namespace {

// cv::imread lets libpng print "libpng error: ..." on stderr for a damaged
// file; the caller's one-line error says it instead, so stderr is closed
// while the image is decoded.
cv::Mat ReadImageQuietly(const std::string& path) {
  std::fflush(stderr);
  const int saved = dup(STDERR_FILENO);
  const int null = open("/dev/null", O_WRONLY);
  if (saved >= 0 && null >= 0) dup2(null, STDERR_FILENO);
  cv::Mat image = cv::imread(path, cv::IMREAD_COLOR);
  if (saved >= 0) {
    dup2(saved, STDERR_FILENO);
    close(saved);
  }
  if (null >= 0) close(null);
  return image;
}

}  // namespace

SilhouetteExtractor MakeSilhouetteExtractor(const std::string& video_path,
                                            const BackgroundSource& background,
                                            const SilhouetteOptions& options) {
  if (background.image_path.empty()) {
    return SilhouetteExtractor::LearnedFromVideo(video_path, background.learned, options);
  }
  // Checked first: cv::imread prints its own warning for a missing file.
  if (!std::filesystem::exists(background.image_path)) {
    ThrowFileError(background.image_path, "no such background image");
  }
  const cv::Mat image = ReadImageQuietly(background.image_path);
  if (image.empty()) ThrowFileError(background.image_path, "cannot read the background image");
  // Checked now, not at the first frame, so the error names the image.
  cv::VideoCapture video = OpenVideo(video_path);
  const cv::Size frame_size(static_cast<int>(video.get(cv::CAP_PROP_FRAME_WIDTH)),
                            static_cast<int>(video.get(cv::CAP_PROP_FRAME_HEIGHT)));
  if (frame_size.area() > 0 && frame_size != image.size()) {
    ThrowFileError(background.image_path,
                   "the background image is " + std::to_string(image.cols) + "x" +
                       std::to_string(image.rows) + " but the frames of " + video_path + " are " +
                       std::to_string(frame_size.width) + "x" + std::to_string(frame_size.height));
  }
  return SilhouetteExtractor::FromBackgroundImage(image, options);
}

}  // namespace llctrack
