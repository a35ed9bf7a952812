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
// height (y) is left as tracked.
//
// Silhouette placements (beyond the smoother). A frame's placement (the
// MHT re-detection's placement, MhtRedetection::PlacementAt: by default PelvisFromSilhouette times
// the depth scale, track/mht_redetection.h), when given and placement_along_ray_sd_mm is finite, is
// a second measurement of the horizontal position, with sd placement_along_ray_sd_mm along its own
// horizontal ray and placement_across_ray_sd_mm across. The tracked pelvis follows the prediction
// along the ray, so its depth error drifts rather than being white; with track_depth_drift_mm > 0
// the state gains that error, b (mm,
// + farther from the camera; 0 at the start), a random walk of sd
// track_depth_drift_mm per sqrt(s), and the tracked pelvis measures
// position + b x its ray: the placements, which do not drift, tell b.
//
// Prediction. Predict() is the next frame's position before its
// measurements: what frames 0..t tell of frame t + 1 (TrackOptions::online
// gives it to the MHT as a depth prior, feedback_floor_sd_mm).
// Defaults: docs/decisions/track_online_filter.md.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "llctrack/track/global_dynamics.h"
#include "llctrack/track/placement_depth_prior.h"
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
  // The placements' sd along and across their horizontal viewing ray, mm, >
  // 0 (along infinite: placements are not used).
  double placement_along_ray_sd_mm = 150.0;
  double placement_across_ray_sd_mm = 60.0;
  // The tracked pelvis's depth error as a random walk, mm per sqrt(s),
  // finite and >= 0 (0: no such state, the tracked pelvis's error white);
  // used with placements only.
  double track_depth_drift_mm = 0.0;
  // Online MHT: each frame after the first gets the filter's prediction of
  // its pelvis's distance from the camera as a depth prior
  // (MhtTracker::SetDepthPrior), of sd the prediction's along the ray
  // combined with this floor, mm, > 0 (infinite: no depth prior).
  double feedback_floor_sd_mm = std::numeric_limits<double>::infinity();

  bool uses_placements() const { return std::isfinite(placement_along_ray_sd_mm); }
  bool feeds_back() const { return std::isfinite(feedback_floor_sd_mm); }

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
  // given this frame and every earlier one, y as tracked. The frame's
  // placement (TrackedPelvis::placement_mm) is read on a measured frame with
  // uses_placements() only. A non-finite pelvis is a bug (CHECK); a
  // non-finite placement is not read.
  Eigen::Vector3d Filter(const TrackedPelvis& frame);

  // The next frame's horizontal position (x, z, world mm) given the frames
  // so far, and its 2 x 2 covariance, mm^2; the start before any frame.
  struct Prediction {
    Eigen::Vector2d position_mm;
    Eigen::Matrix2d covariance_mm2;
  };
  Prediction Predict() const;

  // The current pace estimate, mm/s (the start speed until measured).
  double pace_mm_s() const { return mean_[4]; }
  // The current estimate of the tracked pelvis's depth error b, mm (0
  // without track_depth_drift_mm).
  double track_depth_error_mm() const { return mean_[5]; }

 private:
  using Vector6 = Eigen::Matrix<double, 6, 1>;
  using Matrix6 = Eigen::Matrix<double, 6, 6>;

  // The transition over one frame interval and its noise.
  void Transition(Matrix6* transition, Matrix6* noise) const;

  OnlineFilterOptions options_;
  Eigen::Vector2d camera_;
  double dt_;
  int frames_ = 0;
  Vector6 mean_;  // x, z, v_x, v_z, pace, b
  Matrix6 covariance_;
};

// The depth prior (track/placement_depth_prior.h) of a predicted pelvis at
// height `height_mm` (world y) seen from `camera_center_mm`: its distance
// from the camera, and sd sqrt(g^T C g + floor_sd_mm^2) with g the distance's
// gradient in the horizontal position and C the prediction's covariance.
// floor_sd_mm > 0 and finite (CHECK).
DepthPrior PredictedDepthPrior(const OnlineTrajectoryFilter::Prediction& prediction,
                               const Eigen::Vector3d& camera_center_mm, double height_mm,
                               double floor_sd_mm);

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
