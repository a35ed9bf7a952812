// SmoothTrajectory (track/track_pipeline.h): the offline pass that smooths
// a whole track's pelvis trajectory after tracking; SmoothTrackPoses, its
// joint angles and heading.
#include <numeric>
#include <optional>
#include <vector>

#include "llctrack/track/online_trajectory_filter.h"
#include "llctrack/track/track_pipeline.h"

namespace llctrack {

void SmoothTrajectory(const TrajectorySmootherOptions& options, const GlobalDynamics& dynamics,
                      const Camera& camera, bool start_known, const BodyModel& body,
                      TrackResult* result) {
  if (result->frames.empty()) return;
  std::vector<TrackedPelvis> tracked;
  for (const FrameResult& frame : result->frames) {
    tracked.push_back({frame.tracked_pelvis_mm, frame.Measured(), frame.placement_mm});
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
  result->smoothing = TrackResult::Smoothing{options, smoothed.passes, smoothed.maneuver_frames,
                                             mean_pace, smoothed.placement_frames};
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
