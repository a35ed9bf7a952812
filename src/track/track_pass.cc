#include "track/track_pass.h"

#include <opencv2/imgproc.hpp>
#include <utility>

#include "llctrack/track/auto_init.h"
#include "llctrack/track/body_estimation.h"
#include "llctrack/track/method_factory.h"
#include "llctrack/track/mht_redetection.h"
#include "llctrack/track/person_region.h"
#include "llctrack/track/pose_decoder.h"
#include "llctrack/track/subject_calibration.h"
#include "llctrack/util/error.h"

namespace llctrack::track_internal {
namespace {

// Whether the search may start on `observation`: a person there by the
// engine's tests, clear of the image's left and right borders.
bool ShowsWholePerson(const Observation& observation, const TrackOptions& options) {
  const double image_area = static_cast<double>(observation.width()) * observation.height();
  const int area = observation.silhouette_area_px;
  if (area == 0 || area < options.frame.min_person_area_fraction * image_area ||
      area > options.frame.max_foreground_fraction * image_area) {
    return false;
  }
  const cv::Rect box = cv::boundingRect(observation.silhouette);
  const int margin = options.init.search_border_margin_px;
  return box.x >= margin && box.x + box.width <= observation.width() - margin;
}

// A guided pass's MHT starts from the pace the previous pass's smoothed
// trajectory kept (WalkerPaceOptions::guided_prior_s).
void StartAtThePreviousPace(const TrackOptions& options, const TrackResult& previous,
                            MhtTracker* mht) {
  const double weight_s = options.methods.mht.pace.guided_prior_s;
  if (weight_s <= 0 || !mht->pace().enabled() || !previous.smoothing ||
      !previous.smoothing->mean_pace_mm_s) {
    return;
  }
  mht->SetPacePrior(*previous.smoothing->mean_pace_mm_s / mht->pace().mean_speed_mm_s(), weight_s);
}

// Estimates the body (track/body_estimation.h) of `body`'s proportions on
// `observation` at `pose`, into pass->measured_body and the pass's result.
void EstimatePassBody(const TrackOptions& options, const BodyModel& body, const PoseState& pose,
                      const Observation& observation, TrackPass* pass) {
  const auto likelihood =
      MakeLikelihood(options.frame.likelihood, options.frame.likelihood_options);
  TrackResult& result = pass->result;
  result.body_estimate = EstimateBody(observation, body.skeleton(), body.pose_parameterization(),
                                      pose, likelihood.get(), options.init.body_estimation);
  pass->measured_body.emplace(result.body_estimate->skeleton, body.pose_parameterization(),
                              result.body_estimate->subject);
}

// The engine for `pass`, initialised on frame 0's `observation`: the subject
// measured first when asked (or taken from the previous pass), then the
// given pose or the frame-0 search. *redetection: the MHT's re-detection,
// owned by the engine (null for the other methods).
std::unique_ptr<FrameTracker> StartPass(const TrackOptions& options, const TrackingModel& model,
                                        const BodyModel& body, const std::optional<PoseState>& init,
                                        const Observation& observation, const GuidedPass* guided,
                                        TrackPass* pass, MhtRedetection** redetection,
                                        MhtTracker** mht) {
  TrackResult& result = pass->result;
  if (guided && guided->previous.measured_body) {
    result.calibration = guided->previous.result.calibration;
    result.body_estimate = guided->previous.result.body_estimate;
    pass->measured_body = guided->previous.measured_body;
  } else if (init && options.init.calibrate_subject) {
    const auto likelihood =
        MakeLikelihood(options.frame.likelihood, options.frame.likelihood_options);
    result.calibration =
        CalibrateSubject(observation, body, *init, likelihood.get(), options.init.calibration);
    pass->measured_body.emplace(body.skeleton(), body.pose_parameterization(),
                                result.calibration->subject);
  } else if (init && options.init.estimate_body) {
    EstimatePassBody(options, body, *init, observation, pass);
  }
  const BodyModel& tracked_body = pass->Body(body);
  MethodEngine method = MakeMethodEngine(options, model, tracked_body, 1.0 / result.fps);
  if (guided && method.mht_redetection) {
    method.mht_redetection->SetHeadingGuide(guided->guide.heading_rad,
                                            options.passes.heading_guide.sd_rad);
  }
  if (guided && method.mht) StartAtThePreviousPace(options, guided->previous.result, method.mht);
  if (init) {
    method.engine->Initialize(*init);
    // A body measured on frame 0 (its radii fitted a little wider than the
    // person) places the silhouette's depth farther than the person is.
    if (options.init.calibrate_subject || options.init.estimate_body) {
      result.placement_depth_scale = PlacementDepthScale(observation, tracked_body, *init);
      if (method.mht_redetection) {
        method.mht_redetection->SetPlacementDepthScale(result.placement_depth_scale);
      }
    }
  } else {
    AutoInitReport report;
    const PoseState found =
        method.engine->InitializeBySearch([&](Likelihood* likelihood, std::mt19937_64& rng) {
          // The search runs in the LLC latent space for every method; the
          // engine then expresses its pose in the method's own coordinates.
          LlcDecoder llc(model.latent);
          HypothesisCost llc_cost(tracked_body, llc, likelihood);
          return AutoInitialize(observation, tracked_body, model.latent, &llc_cost,
                                options.init.auto_init, options.methods.mht, rng, &report);
        });
    result.init_search = report;
    if (options.init.estimate_body) {
      if (!pass->measured_body) {
        // The body measured at the pose the search found with the nominal
        // body (a guided pass has the first pass's); the engine starts
        // again there with the measured one.
        LLCTRACK_CHECK(guided == nullptr);
        EstimatePassBody(options, body, found, observation, pass);
        method = MakeMethodEngine(options, model, pass->Body(body), 1.0 / result.fps);
        method.engine->Initialize(found);
      }
      result.placement_depth_scale = PlacementDepthScale(observation, pass->Body(body), found);
      if (method.mht_redetection) {
        method.mht_redetection->SetPlacementDepthScale(result.placement_depth_scale);
      }
    }
  }
  *redetection = method.mht_redetection;
  *mht = method.mht;
  return std::move(method.engine);
}

// The engine of a guided pass that starts from `state`, as StartPass
// builds it, with the pass before's measured body and depth scale.
// *redetection: the MHT's re-detection, owned by the engine.
std::unique_ptr<FrameTracker> ResumePass(const TrackOptions& options, const TrackingModel& model,
                                         const BodyModel& body, const FrameTrackerState& state,
                                         const GuidedPass& guided, TrackPass* pass,
                                         MhtRedetection** redetection) {
  const TrackResult& before = guided.previous.result;
  TrackResult& result = pass->result;
  result.calibration = before.calibration;
  result.body_estimate = before.body_estimate;
  result.init_search = before.init_search;
  result.placement_depth_scale = before.placement_depth_scale;
  pass->measured_body = guided.previous.measured_body;
  MethodEngine method = MakeMethodEngine(options, model, pass->Body(body), 1.0 / result.fps);
  LLCTRACK_CHECK(method.mht_redetection != nullptr && method.mht != nullptr)
      << "guided passes are the MHT's";
  method.mht_redetection->SetHeadingGuide(guided.guide.heading_rad,
                                          options.passes.heading_guide.sd_rad);
  if (options.init.calibrate_subject || options.init.estimate_body) {
    method.mht_redetection->SetPlacementDepthScale(result.placement_depth_scale);
  }
  method.engine->RestoreState(state);
  // After the restore, which puts the pass before's pace in place.
  StartAtThePreviousPace(options, before, method.mht);
  *redetection = method.mht_redetection;
  return std::move(method.engine);
}

}  // namespace

void PassTracker::Track(int f, const ObservedFrame& input) {
  std::optional<FrameResult> frame = TrackFrame(f, input);
  if (frame) pass_.result.frames.push_back(std::move(*frame));
}

void PassTracker::Resume(const FrameTrackerState& state) {
  LLCTRACK_CHECK(guided_ != nullptr && !tracker_);
  tracker_ = ResumePass(options_, model_, body_, state, *guided_, &pass_, &redetection_);
}

void PassTracker::KeepState(int result_frame) {
  if (!pass_.keep_states || result_frame == 0 || result_frame % kStateInterval != 0) return;
  const size_t index = result_frame / kStateInterval - 1;
  auto state = std::make_shared<const FrameTrackerState>(tracker_->SaveState());
  if (index < pass_.states.size()) {
    pass_.states[index] = std::move(state);
  } else {
    LLCTRACK_CHECK(index == pass_.states.size());
    pass_.states.push_back(std::move(state));
  }
}

std::optional<FrameResult> PassTracker::TrackFrame(int f, const ObservedFrame& input) {
  TrackResult& result = pass_.result;
  const Observation& observation = input.observation;
  if (!tracker_) {
    if (!init_ && !ShowsWholePerson(observation, options_)) {
      ++result.frames_before_person;
      return std::nullopt;
    }
    tracker_ = StartPass(options_, model_, body_, init_, observation, guided_, &pass_,
                         &redetection_, &mht_);
  }
  // The engine, the guides and the kept states count the tracked frames
  // (result frames), not the frames before the person.
  const int r = f - result.frames_before_person;
  KeepState(r);
  const std::optional<double> online_guide =
      online_guide_ ? online_guide_->NextHeading() : std::nullopt;
  if (online_guide)
    redetection_->GuideFrame(r, *online_guide, options_.passes.heading_guide.sd_rad);
  if (filter_ && mht_ && options_.passes.online_filter.feeds_back()) {
    FeedBackPrediction(observation);
  }
  FrameResult frame = tracker_->Track(r, observation);
  if (redetection_) frame.placement_mm = redetection_->PlacementAt(r);
  if (options_.online && options_.passes.smooth_trajectory) FilterOnline(r, observation, &frame);
  if (online_guide) {
    frame.guided = true;
    frame.guide_heading_rad = *online_guide;
    ++pass_.result.heading_guide->guided_frames;
  }
  frame.frame = options_.start_frame + f;  // the video's frame number
  frame.observation_ms = input.observation_ms;
  frame.person_region_px = input.region;
  frame.person_box_px = input.person_box;
  frame.person_found = input.person_found;
  frame.person_present = input.region ? input.present : !frame.person_absent;
  pass_.Body(body_).Pose(frame.pose, &last_body_, nullptr);
  frame.silhouette_iou = SilhouetteIou(
      BodySilhouette(last_body_, observation.camera, observation.width(), observation.height()),
      observation.silhouette);
  if (options_.keep_silhouettes) frame.silhouette = observation.silhouette;
  if (guided_) {
    const HeadingGuide& guide = guided_->guide;
    frame.guided = true;
    if (r < static_cast<int>(guide.heading_rad.size()))
      frame.guide_heading_rad = guide.heading_rad[r];
  }
  pass_.total_ms += frame.ms + frame.observation_ms;
  ++pass_.tracked_frames;
  if (options_.progress) options_.progress(frame, total_);
  return frame;
}

void PassTracker::FeedBackPrediction(const Observation& observation) {
  const OnlineFilterOptions& options = options_.passes.online_filter;
  // At the height last tracked (the filter leaves y to the tracker).
  mht_->SetDepthPrior(PredictedDepthPrior(filter_->Predict(), observation.camera.CenterInWorld(),
                                          last_height_mm_, options.feedback_floor_sd_mm));
}

void PassTracker::FilterOnline(int r, const Observation& observation, FrameResult* frame) {
  const TrackPassOptions& passes = options_.passes;
  if (!filter_) {
    const double interval_s = 1.0 / pass_.result.fps;
    const GlobalDynamics dynamics = model_.priors.ForInterval(interval_s).dynamics;
    filter_.emplace(
        passes.online_filter, observation.camera.CenterInWorld(), interval_s,
        WalkStart(frame->tracked_pelvis_mm, frame->pose.heading_rad, dynamics, init_.has_value()));
    pass_.result.online_filter = passes.online_filter;
    if (passes.guide_heading && redetection_) {
      online_guide_.emplace(passes.heading_guide, dynamics, interval_s);
      pass_.result.heading_guide = TrackResult::HeadingGuideRecord{};
      pass_.result.heading_guide->options = passes.heading_guide;
    }
  }
  frame->pose.pelvis_mm = filter_->Filter(
      {frame->tracked_pelvis_mm, frame->Measured(), frame->placement_mm, std::nullopt});
  last_height_mm_ = frame->pose.pelvis_mm.y();
  pass_.Body(body_).Pose(frame->pose, nullptr, &frame->markers);
  if (online_guide_) {
    online_guide_->Add(frame->pose.pelvis_mm, frame->pose.heading_rad);
    TrackResult::HeadingGuideRecord& record = *pass_.result.heading_guide;
    record.triggered = online_guide_->triggered();
    record.first_pass_max_disagreement_rad = record.last_pass_max_disagreement_rad =
        online_guide_->max_disagreement_rad();
  }
}

}  // namespace llctrack::track_internal
