// Smoothing a track's joint angles and heading over the whole video, after
// the tracker has run (offline; beyond the paper).
//
// Why. A walker's joint angles change smoothly, while a tracker's per-frame
// estimate jitters: the MHT's estimate (the modes' mean pose) moves each
// time the modes' weights shift or a young mode takes over. Averaging each
// frame with its neighbours in time removes jitter that no single frame's
// likelihood can tell from motion; the pelvis has its own smoother
// (track/trajectory_smoother.h).
//
// Model. Each component of y and the heading (unwrapped first, so that a
// turn through +-pi is continuous) is convolved over time with a Gaussian
// kernel of standard deviation sd_s seconds, cut at 3 sd and renormalised
// where it leaves the run. A run is a maximal sequence of consecutive
// measured frames; unmeasured frames (no person, a silhouette over the
// whole image) are neither used nor changed, so a run never borrows poses
// across a gap. The pelvis is left as it is.
#pragma once

#include <string>
#include <vector>

#include "llctrack/body/pose_vector.h"

namespace llctrack {

struct PoseSmootherOptions {
  // The kernel's standard deviation, seconds, in [0, 10]; 0 leaves every
  // pose as tracked. Default: docs/decisions/track_pose_smoothing.md.
  double sd_s = 0.04;
  // Smooth the heading too (else only y).
  bool heading = true;

  bool Check(std::string* error) const;
};

// Smooths `poses` (one per video frame, at `fps` frames/s, > 0) in place:
// every pose with measured[f] true, as the header says. `measured` has one
// entry per pose; every measured pose's y has the same size. Throws
// llctrack::Error when the options fail Check() or the sizes disagree.
void SmoothPoses(const PoseSmootherOptions& options, double fps, const std::vector<bool>& measured,
                 std::vector<PoseState>* poses);

}  // namespace llctrack
