// A heading guide from the whole video's trajectory, for guided MHT passes
// (beyond the paper, whose trackers are online).
//
// Why. A walker faces where it walks, and after the whole video is tracked
// the smoothed pelvis trajectory (track/trajectory_smoother.h) says where
// that is far better than the tracker could online: at the chained long
// walk's corners (90 degrees in 0.4 s) every MHT mode kept facing 40-75
// degrees off for 50+ frames, with modes at the right heading present but
// outweighed by the wrong ones' continuity (the silhouette barely tells
// +-40 degrees apart). The direction of the smoothed travel over +-0.27 s
// was off by 8-11 degrees on average there, the tracked heading by 15-28.
//
// What. Each frame's travel heading is the heading the global dynamics'
// mean motion gives to the smoothed pelvis displacement from frame
// t - half_window to t + half_window (GlobalDynamics::HeadingAlong), none
// where that displacement is slower than min_speed_mm_s (standing, or the
// clip's ends). The guide is *triggered* when the tracked heading disagrees
// with it: the mean of |tracked - travel| over some trigger_window
// consecutive frames with a travel heading exceeds trigger_deg. A straight
// walk then keeps its first pass (on the 52 CMU 39 clip runs the largest
// such mean was 10 degrees; on the long walk's 4 runs 79-156).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "llctrack/track/global_dynamics.h"

namespace llctrack {

struct HeadingGuideOptions {
  // Travel measured between frames t -+ half_window (8: +-0.27 s at 30
  // frames/s, half a gait cycle each way, which cancels the pelvis's
  // side-to-side sway).
  int half_window = 8;
  double min_speed_mm_s = 300.0;  // a walk is 1,000-1,800 mm/s
  int trigger_window = 10;
  double trigger_deg = 20.0;
  // The prior's sd on a guided frame's heading (MhtTracker::HeadingPrior),
  // chosen on the training subject's chained walk (CMU 07, 600 frames, 4
  // cameras, seed 1; mean error per camera, first pass 165 / 189 / 147 /
  // 208 mm): 0.1 152 / 166 / 139 / 164, 0.2 159 / 186 / 138 / 177, 0.3 181 /
  // 171 / 162 / 181 (docs/PERFORMANCE.md, "The heading guide").
  double sd_rad = 0.1;
  // Once triggered, the video is tracked this many more times, each pass
  // guided by the previous one's smoothed trajectory: a guided pass follows
  // the corners better, so the guide from it is better. On the long walk
  // (CMU 39, seed 1, 4 cameras; mean mm, % of frames over 200 mm): 1 pass
  // 81.1 / 78.4 / 81.1 / 90.7 (0.2 / 1.7 / 1.7 / 5.2 %), 2 passes 79.7 / 75.6
  // / 78.8 / 89.6 (1.0 / 1.8 / 1.2 / 1.8 %), 3 passes 86.7 / 71.7 / 83.1 /
  // 86.9 (1.8 / 3.2 / 1.8 / 1.5 %): the second gains, the third no longer.
  int guided_passes = 2;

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

// The heading at which a re-detection should catch a turn (FrameTracker,
// MhtOptions::redetect_turn_rad): the guide's heading on a guided frame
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
