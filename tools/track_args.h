// The track command's inputs and flags, shared by the command
// (track_command.cc) and the flag binding (track_flags.cc).
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "llctrack/track/auto_camera.h"
#include "llctrack/track/track_options.h"

namespace llctrack::tools {

// The inputs; every tracking setting is a TrackOptions field.
struct TrackArgs {
  std::string model, video, camera, subject, init, background, out, skeleton, gplvm, priors;
  int threads = 0;
  std::string person_box, boxes, write_masks;  // --person-box, --boxes, --write-masks
  std::optional<int> person, start_frame;      // --person, --start-frame
  TrackOptions options;
  AutoCameraOptions auto_camera;  // with --camera auto
  // Whether these were given: each is refused where it would be ignored.
  bool fov_given = false, person_height_given = false, person_margin_given = false,
       person_box_weight_given = false;
  // The first body-estimation flag given (--body-radius-margin,
  // --body-fit-lengths, --body-fit-hips); "" for none.
  std::string body_estimation_flag;
  // --suppress-shadows / --keep-shadows; neither: suppressed with --camera
  // auto only (docs/decisions/likelihood_shadow_suppression.md).
  bool suppress_shadows = false, keep_shadows = false;
  std::optional<double> noise_scale;  // --noise-scale: the chosen filter's
};

// track's flags, bound to `args` (so CheckTrackArguments parses them as
// track itself does).
void AddTrackOptions(CLI::App* cmd, TrackArgs* args);

}  // namespace llctrack::tools
