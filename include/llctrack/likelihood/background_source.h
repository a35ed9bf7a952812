// Where a video's background comes from, and the silhouette extractor it
// gives (likelihood/background_subtraction.h): the one factory the track
// and likelihood-compare commands share.
#pragma once

#include <string>

#include "llctrack/likelihood/background_subtraction.h"

namespace llctrack {

struct BackgroundSource {
  // An image of the empty scene (any format cv::imread reads); empty: a
  // background model learned from the video itself.
  std::string image_path;
  BackgroundModelKind learned = BackgroundModelKind::kMog2;  // when learned
};

// An extractor for the frames of `video_path`. Throws llctrack::Error
// "path: no such background image" / "path: cannot read the background
// image", or what SilhouetteExtractor::LearnedFromVideo throws.
SilhouetteExtractor MakeSilhouetteExtractor(const std::string& video_path,
                                            const BackgroundSource& background,
                                            const SilhouetteOptions& options);

}  // namespace llctrack
