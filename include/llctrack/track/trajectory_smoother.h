// Smoothing the tracked pelvis trajectory over the whole video, after the
// tracker has run (beyond the paper, whose trackers are online).
//
// Why. From one camera the pelvis's distance along the viewing ray is the
// coordinate the silhouette barely shows: at 8 m and 320 x 240 a person's
// height changes by one pixel per ~110 mm of depth, while the bearing (the
// position across the ray) is seen to ~15 mm. A walker moves on a nearly
// straight line at a nearly constant speed, so the bearings of all frames,
// with a known first position (init.json), fix the line and with it the
// depth of every frame; the per-frame depths, noisy and biased by how the
// body model's outline differs from the person's, only steer it weakly.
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
// Turns. A stiff constant-velocity model cuts corners (the chained long
// walk turns 90 degrees in 0.4 s). After each pass, frames whose across-ray
// residual (the well-seen coordinate) stays large, an RMS over
// +-maneuver_window frames above maneuver_threshold x across_ray_sd_mm, mark
// a manoeuvre: the frames within +-maneuver_spread of them get
// maneuver_acceleration_sd_mm_s2 and the smoother runs again, until no new
// frame is marked (at most max_passes passes).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace llctrack {

struct TrajectorySmootherOptions {
  // Measurement noise of a tracked pelvis along and across the horizontal
  // viewing ray (mm). Along: the per-frame depth's spread within a track
  // and its bias (PERFORMANCE.md: sd 49 mm, mean |error| 57 mm over the 52
  // CMU 39 clip runs) are both treated as noise, so the smoother can average
  // across a whole walk. Across: the MHT's error there, 15 mm. These and
  // the acceleration were chosen over synthetic clips of CMU 07 and 39 and
  // the chained long walk (PERFORMANCE.md, "Smoothing the trajectory").
  double along_ray_sd_mm = 200.0;
  double across_ray_sd_mm = 15.0;
  // White acceleration noise of the walker's mean horizontal velocity
  // (mm/s^2): how fast speed and direction may change. Gait's within-step
  // speed swing (+-5 %) is left to the measurement noise.
  double acceleration_sd_mm_s2 = 100.0;
  // Manoeuvre detection (see above). A walker turning at 1.4 m/s by 90
  // degrees in 0.4 s accelerates at about 5,500 mm/s^2.
  double maneuver_threshold = 2.5;
  int maneuver_window = 5;
  int maneuver_spread = 10;
  double maneuver_acceleration_sd_mm_s2 = 3000.0;
  int max_passes = 4;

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
  // speed's stationary sd.
  Eigen::Vector2d velocity_mm_s = Eigen::Vector2d::Zero();
  double velocity_sd_mm_s = 1e4;
};

// One frame's input: the tracked pelvis (world mm) and whether the frame was
// measured (false: the person was absent, the tracker only predicted; the
// smoother then only propagates through the frame).
struct TrackedPelvis {
  Eigen::Vector3d pelvis_mm = Eigen::Vector3d::Zero();
  bool measured = true;
};

struct SmoothedTrajectory {
  // The smoothed pelvis of every frame (same order and count as the input;
  // y as tracked).
  std::vector<Eigen::Vector3d> pelvis_mm;
  int passes = 0;           // smoother passes run
  int maneuver_frames = 0;  // frames smoothed with the manoeuvre's acceleration
};

// `camera_center_mm` is the camera centre in world mm; `frame_interval_s` >
// 0. Throws llctrack::Error when the options fail Check(); a non-finite
// input is a bug (CHECK).
SmoothedTrajectory SmoothPelvisTrajectory(const std::vector<TrackedPelvis>& frames,
                                          const Eigen::Vector3d& camera_center_mm,
                                          double frame_interval_s, const TrajectoryStart& start,
                                          const TrajectorySmootherOptions& options);

}  // namespace llctrack
