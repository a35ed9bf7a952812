// The causal counterpart of the trajectory smoother (track/trajectory_smoother.h):
// the pelvis trajectory filtered frame by frame, each frame's estimate given
// that frame and the ones before it only, for online tracking
// (TrackOptions::online).
//
// Model. As the smoother's forward pass: the horizontal pelvis position,
// velocity and the walk's pace (x, z, v_x, v_z, pace; world mm and mm/s, y
// up) under white acceleration noise; each measured frame's tracked pelvis
// is a measurement of the horizontal position with sd along_ray_sd_mm along
// the horizontal ray from the camera centre through it and across_ray_sd_mm
// across. When the pace is on (speed_sd_mm_s finite), every frame whose
// filtered velocity is at least pace_min_speed_mm_s adds the pseudo-
// measurement "speed along that velocity's direction = pace" with sd
// speed_sd_mm_s. No backward pass and no manoeuvre passes (both read later
// frames): Filter(t) is the Kalman filter's mean given frames 0..t. The
// height (y) is left as tracked. Defaults:
// docs/decisions/track_online_filter.md.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>

#include "llctrack/track/global_dynamics.h"
#include "llctrack/track/trajectory_smoother.h"

namespace llctrack {

struct OnlineFilterOptions {
  // Measurement noise of a tracked pelvis along and across the horizontal
  // viewing ray, mm, > 0.
  double along_ray_sd_mm = 150.0;
  double across_ray_sd_mm = 15.0;
  // White acceleration noise of the walker's horizontal velocity, mm/s^2, > 0.
  double acceleration_sd_mm_s2 = 800.0;
  // The pace: the sd of each frame's speed about it, mm/s (infinity: off);
  // its random-walk sd, mm/s per sqrt(s), finite and >= 0; the speed below
  // which a frame has no direction, mm/s, finite and >= 0.
  double speed_sd_mm_s = std::numeric_limits<double>::infinity();
  double pace_drift_mm_s = 30.0;
  double pace_min_speed_mm_s = 300.0;

  bool Check(std::string* error) const;
};

// The filter over one track. Frames are given in order, once each.
class OnlineTrajectoryFilter {
 public:
  // `camera_center_mm`: the camera centre, world mm; `frame_interval_s` > 0;
  // `start`: what is known of the first frame before its measurement (as for
  // the smoother). Throws llctrack::Error when `options` fail Check().
  OnlineTrajectoryFilter(const OnlineFilterOptions& options,
                         const Eigen::Vector3d& camera_center_mm, double frame_interval_s,
                         const TrajectoryStart& start);

  // The next frame's filtered pelvis (world mm): x and z the filter's mean
  // given this frame and every earlier one, y as tracked. A non-finite
  // pelvis is a bug (CHECK).
  Eigen::Vector3d Filter(const TrackedPelvis& frame);

  // The current pace estimate, mm/s (the start speed until measured).
  double pace_mm_s() const { return mean_[4]; }

 private:
  using Vector5 = Eigen::Matrix<double, 5, 1>;
  using Matrix5 = Eigen::Matrix<double, 5, 5>;

  OnlineFilterOptions options_;
  Eigen::Vector2d camera_;
  double dt_;
  int frames_ = 0;
  Vector5 mean_;
  Matrix5 covariance_;
};

// Position sd (mm) of a walk's start: known (a given initial pose), or left
// to the first measurement.
inline constexpr double kKnownStartSdMm = 1.0;
inline constexpr double kUnknownStartSdMm = 1e4;

// The start of a walk whose first frame's pelvis is `pelvis_mm` (world mm)
// facing `heading_rad`: there, with sd kKnownStartSdMm when `known`, else
// kUnknownStartSdMm (the first measurement decides), at the dynamics' mean
// speed along the heading, give or take the larger horizontal stationary sd
// (GlobalDynamics::MeanMotion, Ar1Component::StationarySd).
TrajectoryStart WalkStart(const Eigen::Vector3d& pelvis_mm, double heading_rad,
                          const GlobalDynamics& dynamics, bool known);

}  // namespace llctrack
