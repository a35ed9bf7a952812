// A camera for a video without calibration (`llctrack track --camera auto`):
// a pinhole of the image size and a field of view, its height above a flat
// ground and its tilt estimated from the walker's silhouettes and the
// person's height.
//
// The camera has no roll and no distortion; the principal point is the
// image centre. Its world: +Y up, the ground y = 0, the optical centre at
// (0, height, 0), looking along +Z tilted down by `tilt`. Each frame whose
// silhouette is whole (clear of the image border) gives its top row (the
// crown) and bottom row (the lowest sole, on the ground). For a tilt and a
// height, the sole's row places the person on the ground and predicts the
// row of a crown person_height_mm above it; the estimate minimises
//     sum_f huber(r_f / pixel_sd_px) + (tilt / tilt_prior_sd_deg)^2
// over the frames' crown-row residuals r_f. A walk that changes its depth
// fixes both; a walk at one depth (side-on) explains its rows equally along a
// curve of (tilt, height) pairs, and the prior picks the levellest of them.
// The lowest sole is taken to be under the crown; walking towards or away
// from the camera, the nearer foot is up to half a stride off, which biases
// the height and tilt (bounds: tests/track/auto_camera_test.cc).
#pragma once

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "llctrack/body/body_proportions.h"
#include "llctrack/camera/camera.h"
#include "llctrack/likelihood/background_subtraction.h"

namespace llctrack {

struct AutoCameraOptions {
  // Horizontal field of view, degrees, in [10, 150]; --fov. The default is a
  // phone's or a consumer camera's main lens at its widest
  // (docs/decisions/track_auto_camera.md).
  double horizontal_fov_deg = 65.0;
  // The walker's standing height, mm, in [500, 2500]; --person-height.
  double person_height_mm = kDefaultPersonHeightMm;
  // The tilt searched, degrees down from level, within [-45, 80], and its
  // step (> 0); the camera height searched, mm, within (0, 1e5].
  double min_tilt_deg = -30.0;
  double max_tilt_deg = 70.0;
  double tilt_step_deg = 0.1;
  double min_height_mm = 100.0;
  double max_height_mm = 30000.0;
  // The crown row's error, pixels (> 0), and where the Huber loss turns
  // linear, in those units (> 0).
  double pixel_sd_px = 2.0;
  double huber_k = 3.0;
  // The prior on the tilt: zero-mean, this sd, degrees (> 0).
  double tilt_prior_sd_deg = 10.0;
  // A silhouette is whole when its bounding box keeps this far (pixels,
  // >= 0) from every image border and it covers at least
  // min_area_fraction of the image, in (0, 1).
  int border_margin_px = 2;
  double min_area_fraction = 0.001;
  // Frames read from the video, spread evenly over it (>= 1), and the whole
  // silhouettes the estimate needs (>= 1).
  int max_frames = 150;
  int min_frames = 3;

  bool Check(std::string* error) const;
};

// One whole silhouette's rows, pixels (top edge of its top pixel, bottom
// edge of its bottom pixel) and its columns' centre.
struct SilhouetteExtent {
  double top_px = 0;
  double bottom_px = 0;
  double center_x_px = 0;
};

// The extent of `mask` (CV_8UC1, 255 = person) when it is whole by
// `options`; absent otherwise.
std::optional<SilhouetteExtent> WholeSilhouetteExtent(const cv::Mat& mask,
                                                      const AutoCameraOptions& options);

// The camera described above at `height_mm` and `tilt_deg` for width x
// height images, with its ground plane (0, 1, 0, 0) and name "auto".
Camera AutoCamera(int width, int height, double horizontal_fov_deg, double height_mm,
                  double tilt_deg);

struct AutoCameraEstimate {
  Camera camera;
  double height_mm = 0;  // the optical centre above the ground
  double tilt_deg = 0;   // down from level
  double horizontal_fov_deg = 0;
  double person_height_mm = 0;  // as given
  int frames_read = 0;          // frames whose silhouettes were examined
  int frames_used = 0;          // whole silhouettes the estimate rests on
  double rms_px = 0;            // crown-row residuals' root mean square

  // {"source": "auto", "height_mm", "tilt_deg", "horizontal_fov_deg",
  //  "person_height_mm", "frames_read", "frames_used", "rms_px"}.
  nlohmann::json ToJson() const;
};

// The estimate from whole silhouettes' extents in width x height images.
// Throws llctrack::Error when the options fail Check() or fewer than
// options.min_frames extents are given ("no frame shows the whole person").
AutoCameraEstimate EstimateAutoCamera(const std::vector<SilhouetteExtent>& extents, int width,
                                      int height, const AutoCameraOptions& options);

// The same from the silhouettes `extractor` finds in up to
// options.max_frames frames spread evenly over the video's first
// `frame_limit` frames (0: all of it). Throws llctrack::Error "path: ..."
// when the video cannot be read, or as EstimateAutoCamera.
AutoCameraEstimate EstimateAutoCameraFromVideo(const std::string& video_path,
                                               SilhouetteExtractor* extractor, int frame_limit,
                                               const AutoCameraOptions& options);

}  // namespace llctrack
