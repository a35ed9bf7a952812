// Smoothing the tracked pelvis trajectory over the whole video, after the
// tracker has run (beyond the paper, whose trackers are online).
//
// Why. From one camera the pelvis's distance along the viewing ray is the
// coordinate the silhouette barely shows, while its bearing (the position
// across the ray) is seen well. A walker moves on a nearly straight line at a
// nearly constant speed, so the bearings of all frames, with a known first
// position (init.json), fix the line and with it every frame's depth; the
// per-frame depths only steer it weakly (docs/decisions/track_smoothing.md).
//
// Model. The horizontal pelvis position and velocity (x, z, v_x, v_z; world
// mm and mm/s, y up) under white acceleration noise (a constant-velocity
// model). Each measured frame's tracked pelvis is a measurement of the
// horizontal position with anisotropic noise: along_ray_sd_mm along the
// horizontal ray from the camera centre through it, across_ray_sd_mm across.
// A Kalman filter runs forward, the Rauch-Tung-Striebel smoother backward;
// each frame's result is the mean given every frame. The height (y) is left
// as tracked: ground contact already ties it to the feet.
//
// Turns. A stiff constant-velocity model cuts corners. After each pass, frames whose residual
// stays large mark a manoeuvre: over +-maneuver_window frames, the RMS of
// the across-ray residuals (the well-seen coordinate) above
// maneuver_threshold x across_ray_sd_mm, or that of the along-ray residuals
// above maneuver_along_threshold x along_ray_sd_mm. The frames within
// +-maneuver_spread of them get maneuver_acceleration_sd_mm_s2 and the
// smoother runs again, until no new frame is marked (at most max_passes
// passes). The along-ray test catches the turns the bearings cannot show:
// a walker going away from the camera and to its right who turns to come
// back, still to the right, keeps its across-ray velocity and reverses only
// the along-ray one.
//
// Pace. Through a turn a walker changes direction, not speed, while the
// along-ray velocity may reverse. The state carries the walk's pace (the speed it
// keeps, a slow random walk), and every frame where the last solution
// moves at least pace_min_speed_mm_s adds the pseudo-measurement "speed
// along the last solution's direction of travel = pace" with sd
// speed_sd_mm_s. Where the ray hides the along-ray motion the bearings give
// the across-ray velocity and the pace gives the rest. The direction comes
// from the previous solution, so each pass runs the smoother
// pace_iterations times (Gauss-Newton on the nonlinear |v| = pace); the
// very first run has no direction and no pace measurement.
//
// Pace changes. A walker who starts from standing changes the
// pace the default dynamics hold nearly constant, and the smoothed depth
// runs ahead of the walker. When pace_change_min_gain is finite the smoother
// therefore also runs under changing dynamics over the video's first
// pace_change_s seconds (acceleration sd at least
// pace_change_acceleration_sd_mm_s2, pace drift at least
// pace_change_drift_mm_s, and the start's velocity and pace sd at least the
// start's speed, so standing is within one sd; the default dynamics after)
// and keeps their result when the forward Kalman pass's
// log-likelihood of the position measurements (tracked pelvises,
// placements, boxes: the product of their predictive densities) exceeds the
// default dynamics' by more than pace_change_min_gain nats: a model choice
// by the measurements' evidence, per video.
//
// Placements. A frame's silhouette placement (the MHT re-detection's
// PelvisFromSilhouette times the depth scale, track/mht_redetection.h),
// when given and placement_along_ray_sd_mm is finite, is a second
// measurement of the horizontal position with sd placement_along_ray_sd_mm
// along its own horizontal ray and placement_across_ray_sd_mm across, as
// in the online filter (track/online_trajectory_filter.h). The tracked
// pelvis follows the tracker's prediction along the ray, so its depth
// error drifts; a placement's does not. Only the tracked pelvis's
// residuals mark manoeuvres.
//
// Followed boxes. A frame's followed person box (`track --person-box`,
// track/person_follower.h), given as its foot point (the bottom centre) on
// the calibrated ground, is a measurement of the horizontal position when
// box_along_ray_sd_mm is finite: sd box_along_ray_sd_mm along its own
// horizontal ray, box_across_ray_sd_mm across. The tracked pelvis can leave
// the person the follower still holds (slide along the ray, or run ahead of
// a turn); a frame whose tracked pelvis lies more than box_gate_sd from its
// box's point (the Mahalanobis distance under the sum of the two
// measurements' covariances) leaves its tracked pelvis out, and neither
// measures it nor marks manoeuvres: the box places it. On a frame whose box
// is a measurement the placement is not (both place the pelvis on the
// person's silhouette; the box is the follower's, which holds the person).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace llctrack {

struct TrajectorySmootherOptions {
  // Measurement noise of a tracked pelvis along and across the horizontal
  // viewing ray, mm, > 0. Defaults: docs/decisions/track_smoothing.md.
  double along_ray_sd_mm = 200.0;
  double across_ray_sd_mm = 15.0;
  // White acceleration noise of the walker's mean horizontal velocity,
  // mm/s^2, > 0: how fast speed and direction may change.
  double acceleration_sd_mm_s2 = 100.0;
  // Manoeuvre detection (see above): the windowed RMS of the across-ray
  // residuals over maneuver_threshold x across_ray_sd_mm, or of the
  // along-ray ones over maneuver_along_threshold x along_ray_sd_mm
  // (infinity: off), over +-maneuver_window frames; the marked frames and
  // +-maneuver_spread around them get maneuver_acceleration_sd_mm_s2; at
  // most max_passes passes.
  double maneuver_threshold = 2.5;
  double maneuver_along_threshold = 2.0;
  int maneuver_window = 5;
  int maneuver_spread = 10;
  double maneuver_acceleration_sd_mm_s2 = 3000.0;
  int max_passes = 4;
  // Pace (see above): the sd of each frame's speed about the pace, mm/s
  // (infinity: the pace is off); the pace's random-walk sd, mm/s per
  // sqrt(s); the speed below which a frame has no direction, mm/s; and the
  // Gauss-Newton runs per pass. Defaults: docs/decisions/track_smoothing.md.
  double speed_sd_mm_s = 200.0;
  double pace_drift_mm_s = 30.0;
  double pace_min_speed_mm_s = 300.0;
  int pace_iterations = 3;
  // Pace changes (see above): the gain in nats (>= 0; infinity, the
  // default: the changing dynamics are not tried) by which their
  // log-likelihood must exceed the default dynamics'; their white
  // acceleration noise, mm/s^2, > 0, and pace random-walk sd, mm/s per
  // sqrt(s), >= 0. Defaults: docs/decisions/track_smoothing.md.
  double pace_change_min_gain = std::numeric_limits<double>::infinity();
  double pace_change_acceleration_sd_mm_s2 = 1000.0;
  double pace_change_drift_mm_s = 1000.0;
  // The start-up the changing dynamics cover: the first pace_change_s
  // seconds of the video, >= 0.
  double pace_change_s = 3.0;
  // The placements' sd along and across their horizontal viewing ray, mm, >
  // 0 (along infinite: placements are not used). Defaults:
  // docs/decisions/track_smoothing.md.
  double placement_along_ray_sd_mm = 250.0;
  double placement_across_ray_sd_mm = 60.0;

  // The followed boxes' foot points' sd along and across their horizontal
  // viewing ray, mm, > 0 (along infinite: boxes are not used), and the
  // gate (sds, > 0; infinity: the tracked pelvis is never left out).
  // Defaults: docs/decisions/track_smoothing_person_box.md.
  double box_along_ray_sd_mm = 300.0;
  double box_across_ray_sd_mm = 60.0;
  double box_gate_sd = 3.0;

  bool uses_placements() const { return std::isfinite(placement_along_ray_sd_mm); }
  bool uses_boxes() const { return std::isfinite(box_along_ray_sd_mm); }
  bool Check(std::string* error) const;
};

// What is known of the first frame before its measurement.
struct TrajectoryStart {
  // Horizontal position (x, z; world mm) and its sd per axis. A known
  // frame-0 pose (init.json): its pelvis with ~1 mm; unknown: any position
  // with a large sd, and the first frame's measurement decides.
  Eigen::Vector2d position_mm = Eigen::Vector2d::Zero();
  double position_sd_mm = 1e4;
  // Horizontal velocity (v_x, v_z; mm/s) and its sd per axis: e.g. the
  // global dynamics' mean walking speed along the initial heading, with the
  // speed's stationary sd. The pace starts at this velocity's speed, with
  // the same sd.
  Eigen::Vector2d velocity_mm_s = Eigen::Vector2d::Zero();
  double velocity_sd_mm_s = 1e4;
};

// One frame's input: the tracked pelvis (world mm) and whether the frame was
// measured (false: the person was absent, the tracker only predicted; the
// smoother then only propagates through the frame).
struct TrackedPelvis {
  Eigen::Vector3d pelvis_mm = Eigen::Vector3d::Zero();
  bool measured = true;
  // The frame's silhouette placement (world mm), read on a measured frame
  // when the options use placements; a non-finite one is not read.
  std::optional<Eigen::Vector3d> placement_mm;
  // The followed person box's foot point on the ground (world mm), read on
  // a measured frame when the options use boxes; a non-finite one is not
  // read.
  std::optional<Eigen::Vector3d> box_ground_mm;
};

struct SmoothedTrajectory {
  // The smoothed pelvis of every frame (same order and count as the input;
  // y as tracked).
  std::vector<Eigen::Vector3d> pelvis_mm;
  int passes = 0;            // smoother passes run
  int maneuver_frames = 0;   // frames smoothed with the manoeuvre's acceleration
  int placement_frames = 0;  // measured frames whose placement was a measurement
  int box_frames = 0;        // measured frames whose box was a measurement
  int gated_frames = 0;      // of them, frames whose tracked pelvis was left out
  // Whether the changing dynamics were kept (see "Pace changes"), and their
  // log-likelihood gain over the default ones, nats (0 when not tried).
  bool pace_change = false;
  double pace_change_gain = 0;
  // The smoothed pace (mm/s) of every frame; empty when the pace is off.
  std::vector<double> pace_mm_s;
};

// `camera_center_mm` is the camera centre in world mm; `frame_interval_s` >
// 0. Throws llctrack::Error when the options fail Check(); a non-finite
// input is a bug (CHECK).
SmoothedTrajectory SmoothPelvisTrajectory(const std::vector<TrackedPelvis>& frames,
                                          const Eigen::Vector3d& camera_center_mm,
                                          double frame_interval_s, const TrajectoryStart& start,
                                          const TrajectorySmootherOptions& options);

}  // namespace llctrack
