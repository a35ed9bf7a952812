// What a tracker reports about its posterior for one frame, typed: the
// MHT's modes or a particle set's statistics. Serialised only by
// track/track_writer.h (docs/formats/track.md).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <variant>
#include <vector>

namespace llctrack {

// One MHT mode after a frame (track/mht.h's MhtMode, without its local
// statistics).
struct MhtModeSummary {
  int id = 0;                  // stable across frames
  int cluster = 0;             // most responsible LLC cluster of `latent`
  double weight = 0.0;         // posterior weight; a frame's modes sum to one
  std::optional<double> cost;  // cost at the mode's maximum; none when not evaluated
  Eigen::VectorXd latent;      // g, the LLC latent point
  Eigen::Vector3d pelvis_mm = Eigen::Vector3d::Zero();  // world mm
  double heading_rad = 0.0;                             // unwrapped yaw
};

struct MhtSummary {
  int best_mode = 0;  // id of the heaviest mode, whose maximum is the estimate
  std::vector<MhtModeSummary> modes;
  // The re-detection ran the frame-0 search on this frame because the track
  // looked lost (track/mht_redetection.h).
  bool lost_search = false;
  // With the walker's pace measured from placements (WalkerPaceOptions::
  // from_placement): the factor the frame's prediction used, and whether
  // placements measured it (else the estimates' steps); none otherwise.
  std::optional<double> pace_factor;
  bool pace_from_placement = false;
  // The depth prior the frame was measured with (distance from the camera
  // centre, its sd; mm; track/placement_depth_prior.h), if any.
  std::optional<Eigen::Vector2d> depth_prior_mm;
  // With SilhouettePlacementOptions::record, on a frame the re-detection
  // placed modes: its height placement (times the depth scale) and its
  // ground placement (none where it gave none), world mm
  // (track/ground_placement.h).
  std::optional<Eigen::Vector3d> placement_height_mm;
  std::optional<Eigen::Vector3d> placement_ground_mm;
};

// A weighted particle set (PF, APF, GPLVM-PF).
struct ParticleStats {
  int particles = 0;
  double effective_sample_size = 0.0;  // 1 / sum w^2, in [1, particles]
  // Lowest and weight-averaged cost of the scored particles; none when
  // nothing was scored (a predicted frame).
  std::optional<double> best_cost;
  std::optional<double> weighted_cost;
  double pelvis_sd_mm = 0.0;    // sqrt of the mean pelvis-axis variance, mm
  double heading_sd_rad = 0.0;  // heading sd, radians
  // APF: each layer's annealing exponent beta_m on a measured frame; empty
  // otherwise.
  std::vector<double> annealing_exponents;
};

// monostate: nothing to report (the initial frame, or a tracker without a
// summary).
using TrackerSummary = std::variant<std::monostate, MhtSummary, ParticleStats>;

}  // namespace llctrack
