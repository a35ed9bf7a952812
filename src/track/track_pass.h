// One pass of TrackVideo (track/track_pipeline.h) over a video's frames:
// the engine started on the first frame that may start it, or resumed from
// a state a pass before it kept, and the pass's per-frame results. Internal
// to src/track.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "llctrack/body/body_model.h"
#include "llctrack/camera/camera.h"
#include "llctrack/track/frame_tracker.h"
#include "llctrack/track/heading_guide.h"
#include "llctrack/track/mht_redetection.h"
#include "llctrack/track/online_heading_guide.h"
#include "llctrack/track/online_trajectory_filter.h"
#include "llctrack/track/track_options.h"
#include "llctrack/track/track_result.h"
#include "llctrack/track/tracking_model.h"

namespace llctrack::track_internal {

// Result frames between two engine states a pass keeps (TrackPass::states).
inline constexpr int kStateInterval = 10;

// One pass over the video. The shape measured on frame 0 (when asked) is
// kept in `measured_body` for the smoothing and the outputs.
struct TrackPass {
  TrackResult result;
  Camera camera;  // the video's frames' calibration
  std::optional<BodyModel> measured_body;
  double total_ms = 0;   // the tracking and observation time of the frames this pass tracked
  int total_frames = 0;  // the frames the progress callback announces
  // The guide the pass was steered by, per result frame (empty: none).
  std::vector<std::optional<double>> guide;
  // With keep_states: states[k] is the engine's state before result frame
  // (k + 1) x kStateInterval, this pass's or, where it kept the frames of the
  // pass before it, that pass's (shared).
  bool keep_states = false;
  std::vector<std::shared_ptr<const FrameTrackerState>> states;
  int tracked_frames = 0;  // the frames this pass tracked itself

  const BodyModel& Body(const BodyModel& given) const {
    return measured_body ? *measured_body : given;
  }
};

// What a guided pass takes from the one before: the guide, and the shape
// measured on frame 0 (the same frame and pose give the same shape).
struct GuidedPass {
  const HeadingGuide& guide;
  const TrackPass& previous;
};

// One frame as a pass tracks it.
struct ObservedFrame {
  Observation observation;
  double observation_ms = 0;       // the silhouette and the observation
  std::optional<cv::Rect> region;  // the person's region, when cut to it
  bool present = true;             // whether the region shows the person
  // The followed person's box (frame pixels) and whether the follower found
  // the person in it (PersonFollower::Update), with a person region.
  std::optional<cv::Rect2d> person_box;
  bool person_found = false;
};

// The pass's engine and its per-frame results.
class PassTracker {
 public:
  PassTracker(const TrackOptions& options, const TrackingModel& model, const BodyModel& body,
              const std::optional<PoseState>& init, const GuidedPass* guided, int total,
              TrackPass* pass)
      : options_(options),
        model_(model),
        body_(body),
        init_(init),
        guided_(guided),
        total_(total),
        pass_(*pass) {}

  bool started() const { return tracker_ != nullptr; }
  // The last estimate's body, for the next frame's person region.
  const BodyGeometry& last_body() const { return last_body_; }

  // Frame f (the engine's and the guide's index) of the tracked frames,
  // appended to the pass's result.
  void Track(int f, const ObservedFrame& input);
  // Frame f's result; none on a frame before the person shows (counted in
  // frames_before_person), the engine then not started yet. With
  // keep_states, the engine's state before it is kept first.
  std::optional<FrameResult> TrackFrame(int f, const ObservedFrame& input);
  // Starts the guided pass's engine from `state` (one the pass before it
  // kept) instead of on the first frame: the body measured on frame 0 and
  // the placement depth scale are the pass before's; the walker's pace
  // continues from the state, with this pass's prior
  // (WalkerPaceOptions::guided_prior_s).
  void Resume(const FrameTrackerState& state);

 private:
  void KeepState(int result_frame);
  // Online: result frame r's pelvis filtered with the frames before it (and
  // its silhouette placement, OnlineFilterOptions::placement_along_ray_sd_mm)
  // and posed there (track/online_trajectory_filter.h); the MHT's online
  // heading guide told it (track/online_heading_guide.h).
  void FilterOnline(int r, const Observation& observation, FrameResult* frame);
  // Online MHT with OnlineFilterOptions::feedback_floor_sd_mm: the filter's
  // prediction of frame f as the MHT's depth prior, before it tracks f.
  void FeedBackPrediction(const Observation& observation);

  const TrackOptions& options_;
  const TrackingModel& model_;
  const BodyModel& body_;
  const std::optional<PoseState>& init_;
  const GuidedPass* guided_;
  int total_;
  TrackPass& pass_;
  std::unique_ptr<FrameTracker> tracker_;
  MhtRedetection* redetection_ = nullptr;  // the engine's (the MHT's), else null
  MhtTracker* mht_ = nullptr;              // the engine's MHT, else null
  std::optional<OnlineTrajectoryFilter> filter_;
  std::optional<OnlineHeadingGuide> online_guide_;
  double last_height_mm_ = 0;  // the last filtered frame's pelvis height, world y
  BodyGeometry last_body_;
};

}  // namespace llctrack::track_internal
