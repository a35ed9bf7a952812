// The heading guide's causal counterpart (track/heading_guide.h), for online
// MHT tracking (TrackOptions::online): the travel heading from the pelvis
// trajectory filtered so far (track/online_trajectory_filter.h) as the MHT's
// heading prior on the frames after the guide triggers.
//
// After frame t its travel heading is the heading the global dynamics' mean
// motion gives to the filtered pelvis displacement from frame
// t - 2 half_window to t (GlobalDynamics::HeadingAlong): the offline
// guide's window, ending at t instead of centred on it. None before frame
// 2 half_window or where that displacement is slower than min_speed_mm_s.
// The guide triggers, and stays triggered, once the mean of |tracked -
// travel| over the last trigger_window consecutive frames with a travel
// heading exceeds trigger_deg; from then on every next frame is guided by
// the last travel heading, with sd sd_rad (HeadingGuideOptions' meanings;
// guided_passes is not used). Defaults:
// docs/decisions/track_online_filter.md.
#pragma once

#include <Eigen/Core>
#include <deque>
#include <optional>
#include <vector>

#include "llctrack/track/global_dynamics.h"
#include "llctrack/track/heading_guide.h"

namespace llctrack {

class OnlineHeadingGuide {
 public:
  // `dynamics` at the video's frame interval `frame_interval_s` > 0. Throws
  // llctrack::Error when `options` fail Check().
  OnlineHeadingGuide(const HeadingGuideOptions& options, GlobalDynamics dynamics,
                     double frame_interval_s);

  // Frame t's filtered pelvis (world mm) and tracked heading (radians), in
  // frame order.
  void Add(const Eigen::Vector3d& filtered_pelvis_mm, double tracked_heading_rad);

  // The heading prior for the next frame: the last travel heading once
  // triggered; none before, or while the last frame has no travel heading.
  std::optional<double> NextHeading() const;

  bool triggered() const { return triggered_; }
  // The largest trigger-window mean so far, radians.
  double max_disagreement_rad() const { return max_disagreement_rad_; }

 private:
  HeadingGuideOptions options_;
  GlobalDynamics dynamics_;
  double frame_interval_s_;
  std::deque<Eigen::Vector3d> pelvis_;  // the last 2 half_window + 1 frames'
  std::deque<double> gaps_;             // the current run's last |tracked - travel|
  std::optional<double> travel_rad_;    // the last frame's travel heading
  bool triggered_ = false;
  double max_disagreement_rad_ = 0.0;
};

}  // namespace llctrack
