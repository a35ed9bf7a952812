// The per-frame engine: one Observation in, one FrameResult out, for any
// Tracker (track/tracker.h). It scores hypotheses through HypothesisCost
// (decode -> body model -> likelihood), reports the initial pose as the
// first frame's estimate, and only predicts on a frame without a person (or
// with foreground everywhere). A method's extras (a re-detection, say)
// attach as a FrameExtension; the engine knows no method. Building a
// method's parts and extras: track/method_factory.h.
#pragma once

#include <Eigen/Core>
#include <any>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <random>
#include <string>

#include "llctrack/body/body_model.h"
#include "llctrack/likelihood/likelihood.h"
#include "llctrack/likelihood/observation.h"
#include "llctrack/track/hypothesis_cost.h"
#include "llctrack/track/pose_decoder.h"
#include "llctrack/track/track_result.h"
#include "llctrack/track/tracker.h"

namespace llctrack {

// Ground adaptation (`track --ground-adapt MM`): with ground contact, after
// each measured frame (not the initial one) the frame's estimate is scored
// standing on the ground moved by -probe_mm, 0 and +probe_mm (world y), and
// the ground the next frame's hypotheses stand on moves towards the vertex
// of the parabola through the three costs (GroundAdaptStep), by at most
// max_step_mm, and never farther than max_offset_mm from where it started.
// For a floor that is not level along the walk (a slope, a tilted capture
// floor): a ground that stays at the initial pose's height puts the
// likelihood's depth optimum off along the viewing ray. Causal (frame t's
// ground uses frames 0..t). Default off (the MHT's, TrackMethodOptions::
// mht_ground_adapt): docs/decisions/track_ground_adapt.md.
struct GroundAdaptOptions {
  double probe_mm = 0.0;       // the probes' offset, mm, >= 0; 0 turns adaptation off
  double max_step_mm = 1.0;    // the largest change per frame, mm, > 0
  double max_offset_mm = 200;  // the largest distance from the initial ground, mm, >= 0

  bool enabled() const { return probe_mm > 0.0; }
  bool Check(std::string* error) const;
};

// The ground's change (mm, in [-max_step_mm, max_step_mm]) from the costs of
// one pose standing on the ground moved by -probe_mm (`below`), 0 (`at`) and
// +probe_mm (`above`): the parabola's vertex where the three are convex,
// else a full step towards the lower probe (0 when both probes cost as much
// as `at` or more and are not convex, i.e. all equal). Needs options.enabled().
double GroundAdaptStep(double below, double at, double above, const GroundAdaptOptions& options);

struct FrameTrackerOptions {
  // The likelihood engine (MakeLikelihood): "raster" or "analytic".
  // Default: docs/decisions/track_likelihood_engine.md.
  std::string likelihood = "raster";
  LikelihoodOptions likelihood_options;
  // Every hypothesis stands on the ground of the initial pose, its lowest
  // point (HypothesisCost::SetGround). Off for stairs, slopes or running.
  // Default: docs/decisions/track_ground_contact.md.
  bool ground_contact = true;
  // The calibrated ground's height, world y, mm (camera.yaml's ground_plane,
  // HorizontalGroundY): when set, with ground_contact, every hypothesis
  // stands on it instead of on the initial pose's lowest point.
  std::optional<double> ground_y_mm;
  // With ground_contact: the ground follows the estimates (off). The track
  // pipeline sets it: the MHT's engine gets TrackMethodOptions::
  // mht_ground_adapt (MakeMethodEngine), the other methods' none.
  GroundAdaptOptions ground_adapt;
  // "Person absent": silhouette area < this fraction of the likelihood
  // image, in [0, 1).
  double min_person_area_fraction = 0.001;
  // "Foreground everywhere": silhouette area > this fraction, in
  // (min_person_area_fraction, 1].
  double max_foreground_fraction = 0.9;
  // Scores the pelvis against the frame's followed person box, when the
  // observation has one (HypothesisCost::SetPersonBoxTerm).
  PersonBoxTermOptions person_box;
  // With an MHT (a summary of two or more modes): the estimate's joint
  // angles y are the mixture's mean, sum_i w_i E[y | g_i] / sum_i w_i over
  // the modes' posterior weights w_i and latent points g_i (ModesMeanPose),
  // which minimises the expected squared pose error as
  // MhtOptions::mean_pelvis does for the pelvis. The heading, the pelvis
  // and FrameResult::cost stay the estimate's (the heaviest mode's), and the
  // tracker and the extension never see the mean: only the reported pose
  // changes. Default: docs/decisions/track_pose_error.md.
  bool mean_mode_pose = true;
  std::uint64_t seed = 1;  // the engine's generator, the run's only randomness

  bool Check(std::string* error) const;
};

// The weighted mean of the modes' decoded poses (D joint angles, radians),
// weights normalised; none when `summary` is not an MhtSummary with two or
// more modes of positive total weight. Every mode's latent point must have
// decoder.coordinate_dims() values (checked).
std::optional<Eigen::VectorXd> ModesMeanPose(const TrackerSummary& summary,
                                             const PoseDecoder& decoder);

// What a FrameExtension sees of the frame being tracked.
struct FrameContext {
  int frame = 0;  // the index given to FrameTracker::Track
  const Observation& observation;
  HypothesisCost& cost;  // the engine's; what it scores counts in the frame's evaluations
  std::mt19937_64& rng;  // the engine's generator
};

// A method's per-frame extras, called by the engine around the tracker step.
class FrameExtension {
 public:
  virtual ~FrameExtension() = default;
  // After FrameTracker::Initialize, with the initial pose as tracker state.
  virtual void OnInitialize(const Eigen::VectorXd& /*state*/, const PoseState& /*pose*/) {}
  // Before the tracker's Update on a measured frame (not the initial one).
  virtual void BeforeUpdate(const FrameContext& /*context*/) {}
  // After every frame's estimate (initial, measured or predicted), with its
  // pose; may add to the estimate's summary.
  virtual void AfterEstimate(const PoseState& /*pose*/, FrameEstimate* /*estimate*/) {}
  // Its state between two frames, as Tracker::SaveState; empty: none to keep.
  virtual std::any SaveState() const { return {}; }
  // A state of SaveState; an empty one leaves the extension as it is.
  virtual void RestoreState(const std::any& /*state*/) {}
};

// The engine's state between two frames (FrameTracker::SaveState): its
// generator, the tracker's and the extension's states, the ground and
// whether the initial frame is still to be reported.
struct FrameTrackerState {
  std::mt19937_64 rng;
  std::any tracker;
  std::any extension;
  std::optional<double> ground_y_mm;
  std::optional<double> initial_ground_y_mm;  // where an adapted ground started
  Eigen::VectorXd initial_state;
  bool initial_frame_pending = false;
};

class FrameTracker {
 public:
  // `tracker` runs in `decoder`'s pose coordinates; `extension` may be null.
  // Throws llctrack::Error when the options fail Check(), the likelihood
  // name is unknown, or decoder and tracker disagree on the pose dims.
  FrameTracker(const FrameTrackerOptions& options, const BodyModel& body,
               std::unique_ptr<PoseDecoder> decoder, std::unique_ptr<Tracker> tracker,
               std::unique_ptr<FrameExtension> extension = nullptr);
  ~FrameTracker();

  // Starts from a known pose of the first frame to be tracked (e.g.
  // init.json's frame 0): the first Track() reports it, scored on its
  // observation, and later calls predict from it. Throws llctrack::Error
  // when the pose is malformed.
  void Initialize(const PoseState& pose);
  // Starts from the pose `search` finds on the first frame; the search
  // scores through the engine's likelihood and draws from its generator, so
  // a run stays one seeded sequence. Returns the pose.
  using InitialSearch = std::function<PoseState(Likelihood* likelihood, std::mt19937_64& rng)>;
  PoseState InitializeBySearch(const InitialSearch& search);

  // One frame (Initialize* first); `frame` is passed to the extension.
  FrameResult Track(int frame, const Observation& observation);

  // The state after the last Track() (or Initialize*), for RestoreState on
  // an engine built with the same options, body, decoder and method: the
  // frames after it are then tracked bit for bit as this engine would track
  // them, whatever each extension is told from outside (a heading guide).
  // Initialize* first; the tracker must save its state (the MHT does).
  FrameTrackerState SaveState() const;
  // Puts `state` in place; the engine counts as initialised.
  void RestoreState(const FrameTrackerState& state);

  const Tracker& tracker() const { return *tracker_; }
  HypothesisCost& cost() { return *cost_; }

 private:
  // options_.ground_adapt's step after a measured frame's estimate `state`.
  void AdaptGround(const Observation& observation, const Eigen::VectorXd& state);

  FrameTrackerOptions options_;
  const BodyModel& body_;
  std::mt19937_64 rng_;
  std::unique_ptr<PoseDecoder> decoder_;
  std::unique_ptr<Likelihood> likelihood_;
  std::unique_ptr<HypothesisCost> cost_;
  std::unique_ptr<Tracker> tracker_;
  std::unique_ptr<FrameExtension> extension_;  // after tracker_: destroyed first
  bool initialized_ = false;
  // The initial pose's tracker state, reported by the first Track() call.
  Eigen::VectorXd initial_state_;
  bool initial_frame_pending_ = false;
  std::optional<double> initial_ground_y_mm_;  // the ground Initialize set
};

}  // namespace llctrack
