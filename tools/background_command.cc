// llctrack background: the empty scene of a static camera's video.
#include <cstdio>
#include <opencv2/imgcodecs.hpp>

#include "commands.h"
#include "llctrack/likelihood/background_subtraction.h"
#include "llctrack/util/atomic_file.h"
#include "llctrack/util/error.h"
#include "llctrack/util/output_guard.h"
#include "llctrack/util/video_io.h"

namespace llctrack::tools {

void AddBackgroundCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "background",
      "Estimate the empty scene of a static camera's video (per-pixel temporal median of frames "
      "spread over the video), for track --background");
  struct Args {
    std::string video, out;
    int frames = 63;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("--video", args->video, "the video")->required();
  cmd->add_option("--out", args->out, "background image to write (.png, .jpg, ...)")->required();
  cmd->add_option("--frames", args->frames,
                  "how many frames, spread evenly over the video, the median takes (1-255)")
      ->capture_default_str();
  cmd->callback([args] {
    if (args->frames < 1 || args->frames > kMaxMedianBackgroundFrames) {
      throw Error("--frames must be in [1, " + std::to_string(kMaxMedianBackgroundFrames) + "]");
    }
    OutputGuard guard("background", {{"--video", args->video}});
    guard.AddFile("--out", args->out);
    if (!cv::haveImageWriter(args->out)) {
      throw Error("--out " + args->out + ": cannot write an image of this type (use .png or .jpg)");
    }
    if (const std::string format = StillImageFormat(args->video); !format.empty()) {
      throw Error("--video " + args->video + ": is a still image (" + format +
                  "), not a video; the background is the median of a video's frames (a still "
                  "of the empty scene is one already: give it to track --background)");
    }
    // The median samples frames spread over the video: a video cut short
    // would give a background of its first part with no word.
    CheckVideoDecodes(args->video);
    const cv::Mat background = MedianBackgroundFromVideo(args->video, args->frames);
    WriteAtomicallyWith(args->out, [&](const std::filesystem::path& temporary) {
      if (!cv::imwrite(temporary.string(), background)) {
        ThrowFileError(args->out, "cannot write the background image");
      }
    });
    std::printf("%s: %dx%d, median of up to %d frames of %s\n", args->out.c_str(), background.cols,
                background.rows, args->frames, args->video.c_str());
  });
}

}  // namespace llctrack::tools
