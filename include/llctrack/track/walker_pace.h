// The walker's own pace, estimated causally from the track so far (beyond
// the paper): the MHT's prediction walks at the walker's speed and steps
// through the gait cycle at the walker's rate, instead of at the training
// persons' mean.
//
// Pace factor. s = (the walker's forward speed) / (the global dynamics' mean
// forward speed, mu). Each estimate (pelvis P_t, heading h_t) after the first
// adds the forward part of its horizontal step, (P_t - P_{t-1}) . f(h_t)
// with f(h) = Ry(h) times the mean motion's horizontal direction; over the
// last window_s seconds of steps (T seconds, D mm forward) the measured ratio
// is r = D / (T mu), and with E seconds tracked since the start
//   s = clamp((prior_s x s0 + E x r) / (prior_s + E), min_factor, max_factor)
// where s0 is the prior factor (1: the training pace, or SetPrior's, e.g. a
// guided pass's from the pass before, guided_prior_s). The
// prior fades as the track grows; the window forgets a pace the walker left.
// Only the estimates' positions enter: the factor at frame t depends on
// frames 0..t alone, so an online track may use it.
//
// Placement source (from_placement). The estimates follow the prediction
// along the viewing ray, where the silhouette barely constrains them, so a
// ratio measured from them confirms the pace the prediction already has.
// With from_placement, the MHT's silhouette placements (the re-detection's
// PelvisFromSilhouette times the depth scale, track/mht_redetection.h), which
// do not depend on the prediction, measure it instead: with the placements
// q_k of the frames k in the window (and the Reset position at frame 0),
// D/T is the least-squares slope over time of q_k . f(h_t), the heading
// being the estimate's at frame t; until the window's placements span
// placement_min_span_s seconds the estimates' steps measure it, as above.
//
// What it scales (MhtTracker). The global dynamics' mean forward velocity
// (the AR(1) means of v_x, v_z, GlobalDynamics) by s, and the latent flow's
// step (track/latent_flow.h) by s^latent_exponent (1: the gait cycle at s
// times the training rate, at the training stride).
// Default: docs/decisions/track_walker_pace.md.
#pragma once

#include <Eigen/Core>
#include <deque>
#include <optional>
#include <string>
#include <utility>

#include "llctrack/track/global_dynamics.h"

namespace llctrack {

struct WalkerPaceOptions {
  bool enabled = true;  // false: the factor stays 1 (the training pace)
  // Seconds of steps the measured ratio r averages, > 0.
  double window_s = 2.0;
  // The prior's weight in seconds of track, >= 0 (0: r alone from the
  // second estimate on).
  double prior_s = 0.5;
  // Bounds of the factor, 0 < min_factor <= 1 <= max_factor.
  double min_factor = 0.7;
  double max_factor = 1.4;
  // The latent flow's step is scaled by s^latent_exponent, in [0, 1] (0:
  // the training gait rate whatever the speed; 1: the training stride).
  double latent_exponent = 1.0;
  // Offline, a heading-guided pass (TrackPassOptions::guide_heading) starts
  // from the pace the pass before it measured (its smoothed trajectory's
  // mean pace / mu) as the prior, with this weight in seconds, >= 0 (0: the
  // training pace, as the first pass).
  double guided_prior_s = 0.0;
  // Measure the ratio from the silhouette placements where the MHT has
  // them (above); false: from the estimates' steps alone.
  // Default: docs/decisions/track_depth_prior.md.
  bool from_placement = false;
  // The placements measure the ratio once they span this many seconds, in
  // (0, window_s] (a slope over a few placements is mostly their noise).
  double placement_min_span_s = 1.0;

  bool Check(std::string* error) const;
};

class WalkerPace {
 public:
  // Below this mean forward speed (mm/s) the dynamics model standing, and
  // the factor stays 1.
  static constexpr double kMinMeanSpeedMmS = 1.0;

  WalkerPace() = default;
  // `dynamics` gives mu and the forward direction; with mu under
  // kMinMeanSpeedMmS the factor stays 1. Throws
  // llctrack::Error when the options fail Check().
  WalkerPace(const WalkerPaceOptions& options, const GlobalDynamics& dynamics);

  // Forgets the track and starts at the prior factor with `pelvis_mm`
  // (world) as the first estimate.
  void Reset(const Eigen::Vector3d& pelvis_mm);
  // The silhouette placement (world, mm) of the frame whose estimate the
  // next Observe gives; used with from_placement only.
  void ObservePlacement(const Eigen::Vector3d& placed_mm);
  // The next estimate, one frame interval (the dynamics') after the last.
  void Observe(const Eigen::Vector3d& pelvis_mm, double heading_rad);
  // The prior factor s0 (clamped to the bounds) and its weight in seconds
  // (>= 0), e.g. from an earlier pass over the same video; kept by Reset.
  void SetPrior(double factor, double weight_s);

  bool enabled() const { return enabled_; }
  double mean_speed_mm_s() const { return mean_speed_; }  // mu
  double factor() const { return factor_; }
  // WalkerPaceOptions::from_placement (and enabled()).
  bool uses_placements() const { return enabled_ && options_.from_placement; }
  // The factor was measured from silhouette placements (from_placement).
  bool measured_from_placement() const { return factor_from_placement_; }
  // The latent flow's multiplier, factor()^latent_exponent.
  double latent_factor() const;
  // The dynamics with their mean horizontal velocity scaled by factor().
  GlobalDynamics Paced(const GlobalDynamics& dynamics) const;

 private:
  void UpdateFactor(double heading_rad);
  // The placements' least-squares forward speed (mm/s) along heading_rad,
  // or none until they span placement_min_span_s.
  std::optional<double> PlacementSpeed(double heading_rad) const;

  WalkerPaceOptions options_;
  bool enabled_ = false;
  double dt_ = 0;                                       // s per frame
  double mean_speed_ = 0;                               // mu, mm/s
  Eigen::Vector3d forward_ = Eigen::Vector3d::UnitZ();  // f(0), unit, horizontal
  double prior_factor_ = 1.0;
  double prior_weight_s_ = 0;
  std::deque<double> steps_;  // forward mm of each step in the window, oldest first
  int elapsed_frames_ = 0;    // steps since Reset
  Eigen::Vector3d last_pelvis_ = Eigen::Vector3d::Zero();
  // Placements in the window (frame since Reset, position), oldest first,
  // and the one given for the next estimate.
  std::deque<std::pair<int, Eigen::Vector3d>> placements_;
  std::optional<Eigen::Vector3d> pending_placement_;
  double factor_ = 1.0;
  bool factor_from_placement_ = false;
};

}  // namespace llctrack
