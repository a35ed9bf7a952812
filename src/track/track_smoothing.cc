// SmoothTrajectory (track/track_pipeline.h): the offline pass that smooths
// a whole track's pelvis trajectory after tracking; SmoothTrackPoses, its
// joint angles and heading.
#include <numeric>
#include <optional>
#include <vector>

#include "llctrack/camera/camera.h"
#include "llctrack/track/online_trajectory_filter.h"
#include "llctrack/track/track_pipeline.h"

namespace llctrack {
namespace {

// The followed person box's foot point (its bottom centre) on the
// calibrated ground, on a frame whose follower found the person and whose
// region held it; none otherwise or without a calibrated ground.
std::optional<Eigen::Vector3d> BoxGroundPoint(const FrameResult& frame, const Camera& camera,
                                              const std::optional<double>& ground_y_mm) {
  if (!ground_y_mm || !frame.person_box_px || !frame.person_found || !frame.person_present) {
    return std::nullopt;
  }
  const cv::Rect2d& box = *frame.person_box_px;
  return PlanePointAtPixel(camera, Eigen::Vector4d(0, 1, 0, -*ground_y_mm),
                           Eigen::Vector2d(box.x + 0.5 * box.width, box.y + box.height));
}

}  // namespace

void SmoothTrajectory(const TrajectorySmootherOptions& options, const GlobalDynamics& dynamics,
                      const Camera& camera, bool start_known, const BodyModel& body,
                      TrackResult* result) {
  if (result->frames.empty()) return;
  std::vector<TrackedPelvis> tracked;
  for (const FrameResult& frame : result->frames) {
    tracked.push_back({frame.tracked_pelvis_mm, frame.Measured(), frame.placement_mm,
                       options.uses_boxes()
                           ? BoxGroundPoint(frame, camera, result->calibrated_ground_y_mm)
                           : std::nullopt});
  }
  // The walk starts at the first frame's pelvis, known when init.json gave
  // it (WalkStart, track/online_trajectory_filter.h).
  const FrameResult& first = result->frames.front();
  const TrajectoryStart start =
      WalkStart(first.tracked_pelvis_mm, first.pose.heading_rad, dynamics, start_known);
  const SmoothedTrajectory smoothed =
      SmoothPelvisTrajectory(tracked, camera.CenterInWorld(), 1.0 / result->fps, start, options);
  for (size_t f = 0; f < smoothed.pelvis_mm.size(); ++f) {
    FrameResult& frame = result->frames[f];
    frame.pose.pelvis_mm = smoothed.pelvis_mm[f];
    body.Pose(frame.pose, nullptr, &frame.markers);
  }
  std::optional<double> mean_pace;
  if (!smoothed.pace_mm_s.empty()) {
    mean_pace = std::accumulate(smoothed.pace_mm_s.begin(), smoothed.pace_mm_s.end(), 0.0) /
                smoothed.pace_mm_s.size();
  }
  result->smoothing = TrackResult::Smoothing{options,
                                             smoothed.passes,
                                             smoothed.maneuver_frames,
                                             mean_pace,
                                             smoothed.placement_frames,
                                             smoothed.box_frames,
                                             smoothed.gated_frames,
                                             smoothed.pace_change,
                                             smoothed.pace_change_gain};
}

void SmoothTrackPoses(const PoseSmootherOptions& options, const BodyModel& body,
                      TrackResult* result) {
  if (options.sd_s <= 0 || result->frames.empty()) return;
  std::vector<PoseState> poses;
  std::vector<bool> measured;
  for (const FrameResult& frame : result->frames) {
    poses.push_back(frame.pose);
    measured.push_back(frame.Measured());
  }
  SmoothPoses(options, result->fps, measured, &poses);
  for (size_t f = 0; f < poses.size(); ++f) {
    if (!measured[f]) continue;
    FrameResult& frame = result->frames[f];
    frame.pose = poses[f];
    body.Pose(frame.pose, nullptr, &frame.markers);
  }
  result->pose_smoothing = options;
}

}  // namespace llctrack
