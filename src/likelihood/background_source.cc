#include "llctrack/likelihood/background_source.h"

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "llctrack/util/error.h"

namespace llctrack {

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
  const cv::Mat image = cv::imread(background.image_path, cv::IMREAD_COLOR);
  if (image.empty()) ThrowFileError(background.image_path, "cannot read the background image");
  return SilhouetteExtractor::FromBackgroundImage(image, options);
}

}  // namespace llctrack
