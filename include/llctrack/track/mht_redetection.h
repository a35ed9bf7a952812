// The MHT's re-detection (beyond the paper): each measured frame, modes
// placed where the silhouette is replace the lightest predicted modes
// (MhtTracker::SetRedetections), so a walker the prediction lost (a depth
// drift along the viewing ray, a turn the heading dynamics did not foresee)
// is caught again:
//   placed  the last estimate's pose at the silhouette's placement
//           (PelvisFromSilhouette, times the placement depth scale, or the
//           ground placement, by options.placement: track/ground_placement.h), at the
//           last heading and, for more than one mode, turned by
//           +-heading_rad, +-2 heading_rad, ...;
//   turn    one more at the heading of travel when it differs from the last
//           heading by more than turn_rad (TurnHeading, track/heading_guide.h);
//   lost    when the track looks lost (cost > lost_ratio x the median of the
//           last 30 measured frames), the frame-0 search (track/auto_init.h)
//           on the frame, at most every 5 frames.
// With depth_prior, the placements also give the MHT a causal prior on the
// pelvis's distance from the camera on every measured frame
// (track/placement_depth_prior.h).
// It also applies a heading guide (track/heading_guide.h) as the MHT's
// heading prior on guided frames (MhtTracker::SetHeadingPrior).
#pragma once

#include <Eigen/Core>
#include <any>
#include <deque>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "llctrack/body/body_model.h"
#include "llctrack/learn/latent_model.h"
#include "llctrack/likelihood/observation.h"
#include "llctrack/track/auto_init.h"
#include "llctrack/track/frame_tracker.h"
#include "llctrack/track/global_dynamics.h"
#include "llctrack/track/ground_placement.h"
#include "llctrack/track/mht.h"
#include "llctrack/track/placement_depth_prior.h"

namespace llctrack {

struct MhtRedetectionOptions {
  // Modes placed from the silhouette per frame, >= 0 (0: none, and no turn
  // or lost-track mode either). Default: docs/decisions/track_redetection.md.
  int modes = 1;
  // Heading step between placed modes, radians, >= 0.
  double heading_rad = 0.4;
  // The turn mode's threshold: |travel heading - last heading| > turn_rad,
  // radians, >= 0 (0: off). Default: docs/decisions/track_redetection.md.
  double turn_rad = 0.44;
  // A track looks lost when the frame's cost > lost_ratio x the median of
  // the measured frames before it, >= 0 (0: off).
  // Default: docs/decisions/track_redetection.md.
  double lost_ratio = 1.6;
  // The placements' causal depth prior on the MHT (needs modes > 0).
  // Default: docs/decisions/track_depth_prior.md.
  PlacementDepthPriorOptions depth_prior;
  // Which silhouette placement the modes, the depth prior, the placement pace
  // and the online filter get, on the ground every hypothesis stands on
  // (HypothesisCost::ground_y_mm).
  SilhouettePlacementOptions placement;

  bool Check(std::string* error) const;
};

// With `pose` known to be `first`'s: the ratio (true / placed) of the
// pelvis's distance from the camera to PelvisFromSilhouette's, clamped to
// [0.8, 1.25] (a person partly out of view); 1 when `first` shows no person.
// The re-detection scales every placement's distance by it
// (docs/decisions/track_placement_depth_scale.md).
double PlacementDepthScale(const Observation& first, const BodyModel& body, const PoseState& pose);

class MhtRedetection : public FrameExtension {
 public:
  // `mht` (not owned) is the tracker the engine steps; `latent`, `search`
  // and `search_mht` configure the lost-track search; `dynamics` (at the
  // video's frame interval) gives a travel direction its heading. Throws
  // llctrack::Error when the options fail Check().
  MhtRedetection(const MhtRedetectionOptions& options, MhtTracker* mht, const BodyModel& body,
                 const LatentModel& latent, const AutoInitOptions& search,
                 const MhtOptions& search_mht, GlobalDynamics dynamics);

  // Multiplies every placement's distance from the camera (PlacementDepthScale).
  void SetPlacementDepthScale(double scale) { placement_depth_scale_ = scale; }
  // A heading prior per frame (by Track()'s frame index) of sd sd_rad > 0;
  // frames without a heading, or beyond the vector, are not guided.
  void SetHeadingGuide(std::vector<std::optional<double>> heading_rad, double sd_rad);
  // Guides one frame (online, track/online_heading_guide.h): frame >= 0's
  // heading prior is heading_rad with sd sd_rad > 0 (the sd of every guided
  // frame).
  void GuideFrame(int frame, double heading_rad, double sd_rad);
  std::optional<MhtTracker::HeadingPrior> GuidePriorAt(int frame) const;
  // Frame `frame`'s silhouette placement (world mm; options.placement's
  // choice), when the re-detection placed modes there; none
  // on a frame it placed none (no modes, no silhouette, too few rows, a
  // predicted frame).
  std::optional<Eigen::Vector3d> PlacementAt(int frame) const;

  void OnInitialize(const Eigen::VectorXd& state, const PoseState& pose) override;
  void BeforeUpdate(const FrameContext& context) override;
  void AfterEstimate(const PoseState& pose, FrameEstimate* estimate) override;
  // The last estimate and the recent pelvis positions and costs; not the
  // heading guide or the depth scale, which are the engine's settings.
  std::any SaveState() const override;
  void RestoreState(const std::any& state) override;

  // The last measured frame cost more than lost_ratio x the median of the
  // ones before it (at least 10 of them).
  bool TrackLooksLost() const;
  // The turn mode's heading for `frame` (TurnHeading: the guide's on a
  // guided frame, else the travel over the last 10 estimates); none when
  // the walker does not turn away from the last heading by turn_rad.
  std::optional<double> TurnHeading(int frame) const;

 private:
  // Hands the frame's placements to the MHT; true when the lost-track search ran.
  bool Redetect(const FrameContext& context);

  MhtRedetectionOptions options_;
  MhtTracker* mht_;
  const BodyModel& body_;
  const LatentModel& latent_;
  AutoInitOptions search_;
  MhtOptions search_mht_;
  GlobalDynamics dynamics_;
  double placement_depth_scale_ = 1.0;
  PlacementDepthPrior depth_prior_;
  // The initial pelvis, frame 0's depth sample (the frame before the first
  // measured one), until the first BeforeUpdate.
  std::optional<Eigen::Vector3d> initial_pelvis_;
  std::vector<std::optional<double>> heading_guide_;
  double heading_guide_sd_rad_ = 0.0;
  // The last estimate as tracker state and pose, the estimates' recent
  // pelvis positions and measured costs (oldest first), and the frames
  // since the last lost-track search.
  Eigen::VectorXd last_state_;
  PoseState last_pose_;
  std::deque<Eigen::Vector3d> recent_pelvis_;
  std::deque<double> recent_costs_;
  int frames_since_search_ = 0;
  bool searched_ = false;  // on the frame being tracked
  // The last placement and its frame (-1: none yet).
  int placement_frame_ = -1;
  Eigen::Vector3d placement_mm_ = Eigen::Vector3d::Zero();
  // With options.placement.record: the frame's height and ground placements,
  // for AfterEstimate's summary.
  std::optional<std::pair<Eigen::Vector3d, std::optional<Eigen::Vector3d>>> recorded_;

  struct State {
    Eigen::VectorXd last_state;
    PoseState last_pose;
    std::deque<Eigen::Vector3d> recent_pelvis;
    std::deque<double> recent_costs;
    int frames_since_search = 0;
    PlacementDepthPrior depth_prior;
  };
};

}  // namespace llctrack
