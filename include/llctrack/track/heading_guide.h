// A heading guide from the whole video's trajectory, for guided MHT passes
// (beyond the paper, whose trackers are online): a walker faces where it
// walks, and the smoothed pelvis trajectory (track/trajectory_smoother.h)
// says where that is better than the tracker could online.
//
// Each frame's travel heading is the heading the global dynamics' mean
// motion gives to the smoothed pelvis displacement from frame
// t - half_window to t + half_window (GlobalDynamics::HeadingAlong), none
// where that displacement is slower than min_speed_mm_s (standing, or the
// clip's ends). The guide is *triggered* when the tracked heading disagrees
// with it: the mean of |tracked - travel| over some trigger_window
// consecutive frames with a travel heading exceeds trigger_deg.
// Defaults: docs/decisions/track_heading_guide.md.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "llctrack/track/global_dynamics.h"

namespace llctrack {

struct HeadingGuideOptions {
  // Travel measured between frames t -+ half_window, >= 1 (8: +-0.27 s at
  // 30 frames/s, half a gait cycle each way, cancelling the pelvis's sway).
  int half_window = 8;
  double min_speed_mm_s = 300.0;  // mm/s, >= 0: slower travel gives no heading
  int trigger_window = 10;        // frames, >= 1
  double trigger_deg = 20.0;      // degrees, >= 0
  // The prior's sd on a guided frame's heading (MhtTracker::HeadingPrior),
  // radians, > 0.
  double sd_rad = 0.1;
  // Guided passes once triggered, >= 1, each guided by the previous pass's
  // smoothed trajectory.
  int guided_passes = 2;
  // A guided pass re-tracks only the frames its guide changes
  // (RetrackFrames): those where the heading it is steered to differs from
  // the one the pass before it was steered to by more than retrack_deg,
  // with retrack_margin frames before and after each; elsewhere it keeps
  // the pass before's frames. Degrees, in [0, 180]; 0: every frame.
  // Frames, >= 0. Default: docs/decisions/track_guided_retracking.md.
  double retrack_deg = 20.0;
  int retrack_margin = 15;

  bool Check(std::string* error) const;
};

struct HeadingGuide {
  std::vector<std::optional<double>> heading_rad;  // per frame; none: not guided
  double max_disagreement_rad = 0.0;               // largest trigger-window mean (see above)
  bool triggered = false;
};

// From the smoothed pelvis trajectory and the tracked headings (same length;
// one frame every frame_interval_s > 0). Throws llctrack::Error when the
// options fail Check() or the lengths differ.
HeadingGuide MakeHeadingGuide(const std::vector<Eigen::Vector3d>& smoothed_pelvis_mm,
                              const std::vector<double>& tracked_heading_rad,
                              double frame_interval_s, const GlobalDynamics& dynamics,
                              const HeadingGuideOptions& options);

// Which frames a guided pass re-tracks (HeadingGuideOptions::retrack_deg),
// one flag per frame of `previous_heading_rad`, the pass before's tracked
// headings. A pass is steered on frame t to its guide's heading there, or
// where it has none to previous_heading_rad[t]; frame t is re-tracked when
// `guide` (this pass's) and `previous_guide` (the pass before's; empty for
// an unguided one) steer more than retrack_deg apart there (wrapped), or
// within `margin` frames of such a frame. Guides shorter than the headings
// leave the frames beyond them unguided. retrack_deg 0: every frame.
std::vector<bool> RetrackFrames(const std::vector<std::optional<double>>& previous_guide,
                                const std::vector<std::optional<double>>& guide,
                                const std::vector<double>& previous_heading_rad, double retrack_deg,
                                int margin);

// The heading at which a re-detection should catch a turn
// (MhtRedetection, MhtRedetectionOptions::turn_rad): the guide's heading on a guided frame
// (`guide_heading_rad`); otherwise the direction of `recent_travel_mm`, the
// tracked pelvis's horizontal displacement over the last frames, when it is
// at least min_travel_mm long (none given: no travel known yet). Unwrapped
// next to `last_heading_rad`; none unless it turns away from it by more than
// `turn_rad` (<= 0: never). The online travel lags a corner by half its
// window; the guide's, centred on the frame, does not.
struct TurnHeadingInput {
  double last_heading_rad = 0.0;
  std::optional<double> guide_heading_rad;
  std::optional<Eigen::Vector3d> recent_travel_mm;
  double min_travel_mm = 200.0;
  double turn_rad = 0.44;
};
std::optional<double> TurnHeading(const TurnHeadingInput& input, const GlobalDynamics& dynamics);

}  // namespace llctrack
