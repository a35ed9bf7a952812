// Tracking a video end to end (`llctrack track`), as a library: the video
// loop, the subject's calibration and the initialisation on frame 0, the
// trajectory smoothing and the MHT's heading-guided passes. Per frame: the
// silhouette by background subtraction (likelihood/background_source.h),
// the Observation at the likelihood resolution, then one step of the
// per-frame engine (track/frame_tracker.h). Outputs: track/track_writer.h.
#pragma once

#include <optional>
#include <string>

#include "llctrack/body/body_model.h"
#include "llctrack/camera/camera.h"
#include "llctrack/track/auto_camera.h"
#include "llctrack/track/global_dynamics.h"
#include "llctrack/track/track_options.h"
#include "llctrack/track/track_result.h"
#include "llctrack/track/tracking_model.h"
#include "llctrack/track/trajectory_smoother.h"

namespace llctrack {

// The video to track and how to see the person in it.
struct VideoInput {
  std::string video_path;
  Camera camera;  // calibration of the video's frames (scaled when sizes differ)
  // Empty: the background learned from the video itself
  // (TrackOptions::learned_background), from frames spread over all of it:
  // not causal, so TrackOptions::online refuses it, as it does auto_camera.
  std::string background_path;
  // When set, `camera` is ignored: the camera is estimated from the video's
  // silhouettes (track/auto_camera.h) and every hypothesis stands on its
  // ground (with ground contact on); TrackResult::auto_camera records it.
  std::optional<AutoCameraOptions> auto_camera;
};

// Tracks the video from options.start_frame ("frame 0" below: the first
// tracked frame) on, from `init` (frame 0's pose; when absent, the search of
// track/auto_init.h on the first frame whose silhouette shows the whole
// person, the frames before it left out of the result and counted in
// TrackResult::frames_before_person), the subject first measured on frame 0
// when options.init.calibrate_subject and `init` is given (or the body
// estimated, options.init.estimate_body, at `init` or at the searched pose;
// either also measures the MHT's placement depth scale,
// PlacementDepthScale), each frame's
// silhouette cut to the person's region when options.person.start_box_px is
// set (track/person_region.h); then smooths the trajectory and, for the MHT
// at a turn it missed, tracks the video again guided by the heading of
// travel (TrackPassOptions; the first pass's frames replayed,
// track/silhouette_cache.h, unless cut to a person region); with
// options.online, neither (frame t's output then depends on frames 0..t
// only), and with mht_variant kPaper the options as UsePaperMht sets them.
// Every frame's pelvis_px is the projection of its written pelvis. Throws
// llctrack::Error when the options fail Check(), online has no background
// image or an auto camera, a file cannot be read, the camera's aspect ratio
// differs from the video's, the video has no
// frames or ends before the start frame, or no frame shows
// the whole person for the search or the camera estimate.
TrackResult TrackVideo(const TrackOptions& options, const TrackingModel& model,
                       const BodyModel& body, const VideoInput& input,
                       const std::optional<PoseState>& init);

// Smooths *result's pelvis trajectory (track/trajectory_smoother.h; frames
// without a person are propagated, not measured) as seen by `camera`, from
// the first frame's pelvis (known to 1 mm when `start_known`, e.g.
// init.json's) at the dynamics' mean walking speed along the first heading,
// and re-poses `body` for every frame's markers. Each frame's
// tracked_pelvis_mm is kept; result->smoothing records the run.
void SmoothTrajectory(const TrajectorySmootherOptions& options, const GlobalDynamics& dynamics,
                      const Camera& camera, bool start_known, const BodyModel& body,
                      TrackResult* result);

// Smooths *result's poses over time (SmoothPoses, track/pose_smoother.h;
// frames without a person, or with the silhouette over the whole image, are
// left as they are) and re-poses `body` for every frame's markers;
// result->pose_smoothing records the options. Nothing changes when
// options.sd_s is 0.
void SmoothTrackPoses(const PoseSmootherOptions& options, const BodyModel& body,
                      TrackResult* result);

}  // namespace llctrack
