// A causal prior on the MHT's depth along the viewing ray from the
// silhouette placements (beyond the paper). The silhouette barely constrains
// a hypothesis's distance from the camera, so the tracked depth follows the
// prediction and keeps whatever error it gathers; the re-detection's
// placements (PelvisFromSilhouette times the depth scale,
// track/mht_redetection.h) measure that distance on every frame, each
// noisily but independently of the prediction.
//
// Fit. The samples are the placements q_k of the frames k in the last
// window_s seconds (with the known initial pelvis as frame 0's sample while
// it is in the window). Each horizontal and the vertical coordinate is
// fitted by least squares as a line over the frame index, and the fit's
// value at frame t, q(t), gives the prior distance d(t) = |q(t) - c| from
// the camera centre c. Its sd is
//   sd(t) = sqrt(floor_sd_mm^2 + placement_sd_mm^2 (1/n + (t - mean k)^2 / S))
// with n samples and S = sum_k (k - mean k)^2: the line's prediction sd for
// independent placements of sd placement_sd_mm, plus a floor for their
// common bias. None with fewer than two samples.
//
// The MHT adds 0.5 ((|p - c| - d(t)) / sd(t))^2 to every sample's energy
// (MhtTracker::SetDepthPrior). Defaults: docs/decisions/track_depth_prior.md.
#pragma once

#include <Eigen/Core>
#include <deque>
#include <optional>
#include <string>
#include <utility>

namespace llctrack {

struct PlacementDepthPriorOptions {
  bool enabled = false;  // true: the prior is on; false: the tracker's own depth
  // One placement's sd along the viewing ray, mm, > 0.
  double placement_sd_mm = 150.0;
  // The sd floor (the placements' common bias), mm, >= 0.
  double floor_sd_mm = 50.0;
  // Seconds of placements the fit spans, > 0.
  double window_s = 2.0;

  bool Check(std::string* error) const;
};

// A prior on the distance of the pelvis from a camera centre.
struct DepthPrior {
  Eigen::Vector3d camera_center_mm = Eigen::Vector3d::Zero();  // world
  double distance_mm = 0.0;                                    // > 0
  double sd_mm = 1.0;                                          // > 0
};

class PlacementDepthPrior {
 public:
  // Frames are `frame_interval_s` > 0 apart. Throws llctrack::Error when
  // the options fail Check().
  PlacementDepthPrior(const PlacementDepthPriorOptions& options, double frame_interval_s);

  // Forgets the samples; `known_pelvis_mm` (world) is frame `frame`'s.
  void Reset(int frame, const Eigen::Vector3d& known_pelvis_mm);
  // Frame `frame`'s placement (frames increasing).
  void Add(int frame, const Eigen::Vector3d& placed_mm);
  // The prior for `frame` (>= the last sample's) seen from `camera_center_mm`;
  // none when off or with fewer than two samples in the window.
  std::optional<DepthPrior> At(int frame, const Eigen::Vector3d& camera_center_mm) const;

  bool enabled() const { return options_.enabled; }

 private:
  PlacementDepthPriorOptions options_;
  int window_frames_ = 1;
  std::deque<std::pair<int, Eigen::Vector3d>> samples_;  // oldest first
};

}  // namespace llctrack
