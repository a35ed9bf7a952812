#include "llctrack/track/track_pipeline.h"

#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "llctrack/likelihood/background_source.h"
#include "llctrack/track/auto_init.h"
#include "llctrack/track/heading_guide.h"
#include "llctrack/track/method_factory.h"
#include "llctrack/track/mht_redetection.h"
#include "llctrack/track/person_region.h"
#include "llctrack/track/pose_decoder.h"
#include "llctrack/track/silhouette_cache.h"
#include "llctrack/util/angle.h"
#include "llctrack/util/error.h"
#include "llctrack/util/prefetcher.h"
#include "llctrack/util/signals.h"
#include "llctrack/util/video_io.h"
#include "track/track_pass.h"

namespace llctrack {
namespace {

using track_internal::GuidedPass;
using track_internal::kStateInterval;
using track_internal::ObservedFrame;
using track_internal::PassTracker;
using track_internal::TrackPass;

double MillisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

// The camera for frames of `size`: as calibrated, or scaled when the video
// was resized (the aspect ratio must agree).
Camera CameraForFrames(const Camera& camera, cv::Size size, const std::string& video) {
  if (camera.width == size.width && camera.height == size.height) return camera;
  const double calibrated = static_cast<double>(camera.width) / camera.height;
  const double frames = static_cast<double>(size.width) / size.height;
  if (std::abs(calibrated - frames) > 0.01 * frames) {
    ThrowFileError(video, "frames are " + std::to_string(size.width) + "x" +
                              std::to_string(size.height) + " but the camera is calibrated for " +
                              std::to_string(camera.width) + "x" + std::to_string(camera.height) +
                              " (another aspect ratio)");
  }
  return ScaleCamera(camera, size.width, size.height);
}

void StartResult(const TrackOptions& options, double fps, TrackResult* result) {
  result->method = TrackMethodName(options.method);
  result->likelihood = options.frame.likelihood;
  result->analytic_fast = options.frame.likelihood == "analytic" &&
                          options.frame.likelihood_options.analytic_model == AnalyticModel::kFast;
  result->mean_mode_pose = options.method == TrackMethod::kMht && options.frame.mean_mode_pose;
  result->fps = fps;
  if (options.frame.ground_contact) result->calibrated_ground_y_mm = options.frame.ground_y_mm;
  result->start_frame = options.start_frame;
  if (options.person.start_box_px) {
    result->person_region = options.person.region;
    result->person_follower = options.person.follower;
    result->person_box_term = options.frame.person_box;
  }
}

void CheckPassTracked(const TrackResult& result, const std::string& video_path) {
  if (result.frames.empty() && result.frames_before_person > 0) {
    ThrowFileError(video_path,
                   "--init auto: none of its " + std::to_string(result.frames_before_person) +
                       " frames shows the whole person (a silhouette clear of the image's left "
                       "and right borders)");
  }
  if (result.frames.empty()) ThrowFileError(video_path, "the video has no frames");
}

// Frames observed ahead of the tracker, when PrefetchFrames.
constexpr int kPrefetchedFrames = 2;

// Whether a pass observes the video's next frames on a thread of its own:
// with two or more threads allowed (tbb::global_control, `--threads`), and
// not with a person region, whose next region needs this frame's estimate.
bool PrefetchFrames(const TrackOptions& options) {
  return !options.person.start_box_px &&
         tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism) >= 2;
}

// A pass over the video. `extractor` serves every pass: a background image,
// or a model learned from the video and then frozen, so the silhouettes are
// the same each time. When `cache` is given, every tracked frame's
// likelihood silhouette is added to it (not with a person region: those
// silhouettes follow the pass's own track); with keep_states, the engine's
// states for the guided passes (TrackPass::states).
TrackPass RunTrackPass(const TrackOptions& options, const TrackingModel& model,
                       const BodyModel& body, const VideoInput& input,
                       const std::optional<PoseState>& init, SilhouetteExtractor* extractor,
                       const GuidedPass* guided, SilhouetteCache* cache, bool keep_states = false) {
  LLCTRACK_CHECK(!(cache && options.person.start_box_px));
  VideoReader video(input.video_path);  // a video cut short is an error naming the frame
  double fps = options.fps > 0 ? options.fps : video.fps();
  if (!(fps > 0) || !std::isfinite(fps)) fps = 30.0;  // containers without a rate
  int total = std::max(0, video.declared_frames() - options.start_frame);
  if (options.max_frames > 0 && (total <= 0 || options.max_frames < total))
    total = options.max_frames;

  TrackPass pass;
  pass.total_frames = total;
  pass.keep_states = keep_states;
  if (guided) pass.guide = guided->guide.heading_rad;
  StartResult(options, fps, &pass.result);
  cv::Mat frame_bgr;
  for (int f = 0; f < options.start_frame; ++f) {
    ThrowIfStopRequested();
    if (!video.Read(&frame_bgr)) {
      ThrowFileError(input.video_path, "the start frame " + std::to_string(options.start_frame) +
                                           " is beyond the video's " + std::to_string(f) +
                                           " frames");
    }
  }
  PassTracker tracker(options, model, body, init, guided, total, &pass);
  // The next video frame observed into *frame; false at the end.
  int frames_read = 0;
  Camera frame_camera;                     // the frames' calibration, from the first frame's size
  std::optional<PersonFollower> follower;  // with a person box: the person's image box
  auto observe_next = [&](ObservedFrame* frame) {
    if (options.max_frames > 0 && frames_read >= options.max_frames) return false;
    ThrowIfStopRequested();
    if (!video.Read(&frame_bgr)) return false;
    if (frames_read++ == 0) {
      frame_camera = CameraForFrames(input.camera, frame_bgr.size(), input.video_path);
    }
    const auto start = std::chrono::steady_clock::now();
    cv::Mat silhouette;
    frame->region.reset();
    frame->present = true;
    frame->person_box.reset();
    frame->person_found = false;
    if (options.person.start_box_px) {
      const PersonRegionOptions& person = options.person.region;
      // The start frame's region is the given box's; every later frame's is
      // the followed box's, found on the foreground of its search window.
      cv::Mat foreground;
      if (!follower) {
        frame->region =
            GrowRegion(*options.person.start_box_px, person.start_margin, frame_bgr.size());
        foreground = extractor->Extract(frame_bgr, *frame->region);
        frame->person_box = *options.person.start_box_px;
        frame->person_found = true;
        follower.emplace(options.person.follower, *options.person.start_box_px, frame_camera,
                         options.frame.ground_contact ? options.frame.ground_y_mm : std::nullopt,
                         frame_bgr, foreground);
      } else {
        const cv::Rect window = follower->SearchWindow(frame_bgr.size());
        frame->person_found = follower->Update(frame_bgr, extractor->Extract(frame_bgr, window));
        frame->person_box = follower->box();
        frame->region = GrowRegion(follower->box(), person.margin, frame_bgr.size());
        foreground = extractor->Extract(frame_bgr, *frame->region);
      }
      PersonView view = RestrictToRegion(foreground, *frame->region, person.min_present_fraction);
      silhouette = std::move(view.silhouette);
      frame->present = view.present;
    } else {
      silhouette = extractor->Extract(frame_bgr);
    }
    const cv::Mat small = LikelihoodSilhouette(silhouette, frame_camera, options.observation);
    std::optional<cv::Rect2d> frame_box;
    if (options.observation.frame_box) {
      frame_box = FrameSilhouetteBox(silhouette, frame_camera, options.observation);
    }
    if (cache) cache->Add(small, frame_box);
    frame->observation = ObservationFromSilhouette(small, frame_camera, options.observation);
    frame->observation.frame_box_px = frame_box;
    // The person-box term (track/hypothesis_cost.h) holds the pelvis to the
    // box only where the follower found the person in it.
    if (frame->person_box && frame->person_found && frame->present) {
      frame->observation.person_box_px =
          BoxInCamera(*frame->person_box, frame_camera, frame->observation.camera);
    }
    frame->observation_ms = MillisecondsSince(start);
    return true;
  };
  // f counts the tracked frames; the results carry the video's frame numbers.
  ObservedFrame frame;
  if (PrefetchFrames(options)) {
    // The next frames are observed on a thread of their own while this one
    // tracks; observe_next's state is that thread's until the pass ends.
    Prefetcher<ObservedFrame> frames(observe_next, kPrefetchedFrames);
    for (int f = 0; frames.Next(&frame); ++f) tracker.Track(f, frame);
  } else {
    for (int f = 0; observe_next(&frame); ++f) tracker.Track(f, frame);
  }
  pass.camera = frame_camera;
  CheckPassTracked(pass.result, input.video_path);
  return pass;
}

// Cached frame f's observation through `camera`, timed like a decoded one.
ObservedFrame ObserveCachedFrame(const SilhouetteCache& cache, int f, const Camera& camera,
                                 const ObservationOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  ObservedFrame frame;
  frame.observation = ObservationFromSilhouette(cache.Silhouette(f), camera, options);
  frame.observation.frame_box_px = cache.FrameBox(f);
  frame.observation_ms = MillisecondsSince(start);
  return frame;
}

// Frames [begin, end) of `cache` observed through `camera`, handed to
// track(f, frame) in order: observed on a thread of their own ahead of the
// tracker when PrefetchFrames, else in place (the same observations).
template <typename Track>
void TrackCachedFrames(const TrackOptions& options, const SilhouetteCache& cache,
                       const Camera& camera, int begin, int end, const Track& track) {
  if (!PrefetchFrames(options)) {
    for (int f = begin; f < end; ++f) {
      ThrowIfStopRequested();
      track(f, ObserveCachedFrame(cache, f, camera, options.observation));
    }
    return;
  }
  int next = begin;  // the prefetcher thread's alone
  Prefetcher<ObservedFrame> frames(
      [&](ObservedFrame* frame) {
        if (next >= end) return false;
        *frame = ObserveCachedFrame(cache, next++, camera, options.observation);
        return true;
      },
      kPrefetchedFrames);
  ObservedFrame frame;
  for (int f = begin; frames.Next(&frame); ++f) {
    ThrowIfStopRequested();
    track(f, frame);
  }
}

// A guided pass over the frames `cache` kept from the first pass (the same
// observations, without the video).
TrackPass ReplayTrackPass(const TrackOptions& options, const TrackingModel& model,
                          const BodyModel& body, const VideoInput& input,
                          const std::optional<PoseState>& init, const SilhouetteCache& cache,
                          const GuidedPass& guided) {
  const TrackPass& first = guided.previous;
  TrackPass pass;
  pass.total_frames = first.total_frames;
  pass.camera = first.camera;
  StartResult(options, first.result.fps, &pass.result);
  pass.guide = guided.guide.heading_rad;
  pass.keep_states = first.keep_states;
  PassTracker tracker(options, model, body, init, &guided, first.total_frames, &pass);
  TrackCachedFrames(options, cache, pass.camera, 0, cache.size(),
                    [&](int f, const ObservedFrame& frame) { tracker.Track(f, frame); });
  CheckPassTracked(pass.result, input.video_path);
  return pass;
}

// The windows a guided pass re-tracks: `retrack`'s runs of frames, each
// begun earlier at the last kept state (a multiple of kStateInterval),
// overlapping ones joined; [begin, end) pairs in order.
std::vector<std::pair<int, int>> RetrackWindows(const std::vector<bool>& retrack) {
  std::vector<std::pair<int, int>> windows;
  const int n = static_cast<int>(retrack.size());
  for (int t = 0; t < n; ++t) {
    if (!retrack[t] || (t > 0 && retrack[t - 1])) continue;
    int end = t;
    while (end < n && retrack[end]) ++end;
    const int begin = t / kStateInterval * kStateInterval;
    if (!windows.empty() && begin <= windows.back().second) {
      windows.back().second = end;
    } else {
      windows.emplace_back(begin, end);
    }
  }
  return windows;
}

// A guided pass over the frames `cache` kept from the first pass that
// re-tracks only the frames `retrack` flags (RetrackFrames), each window
// from the pass before's state at its start, and keeps the pass before's
// frames elsewhere (their tracking time 0: it was that pass's).
TrackPass RetrackChangedFrames(const TrackOptions& options, const TrackingModel& model,
                               const BodyModel& body, const VideoInput& input,
                               const std::optional<PoseState>& init, const SilhouetteCache& cache,
                               const GuidedPass& guided, const std::vector<bool>& retrack) {
  const TrackPass& previous = guided.previous;
  TrackPass pass;
  pass.total_frames = previous.total_frames;
  pass.camera = previous.camera;
  pass.guide = guided.guide.heading_rad;
  pass.keep_states = true;
  pass.states = previous.states;
  StartResult(options, previous.result.fps, &pass.result);
  pass.result.calibration = previous.result.calibration;
  pass.result.body_estimate = previous.result.body_estimate;
  pass.result.init_search = previous.result.init_search;
  pass.result.placement_depth_scale = previous.result.placement_depth_scale;
  pass.measured_body = previous.measured_body;
  pass.result.frames = previous.result.frames;
  for (size_t r = 0; r < pass.result.frames.size(); ++r) {
    FrameResult& frame = pass.result.frames[r];
    frame.ms = frame.observation_ms = 0;
    frame.guided = true;
    frame.guide_heading_rad.reset();
    if (r < pass.guide.size()) frame.guide_heading_rad = pass.guide[r];
  }
  for (const auto& [begin, end] : RetrackWindows(retrack)) {
    PassTracker tracker(options, model, body, init, &guided, previous.total_frames, &pass);
    if (begin > 0) tracker.Resume(*previous.states.at(begin / kStateInterval - 1));
    TrackCachedFrames(
        options, cache, pass.camera, begin, end, [&](int f, const ObservedFrame& frame) {
          std::optional<FrameResult> tracked = tracker.TrackFrame(f, frame);
          LLCTRACK_CHECK(tracked.has_value()) << "a person on every frame of a windowed pass";
          pass.result.frames[f] = std::move(*tracked);
        });
  }
  CheckPassTracked(pass.result, input.video_path);
  return pass;
}

// Whether the guided pass after `previous` may re-track only the frames its
// guide changes: with its frames replayed and states kept, and every frame
// of the video tracked (none before the person, so that the guide's and the
// engine's frame indices agree).
bool RetracksChangedFrames(const HeadingGuideOptions& options, const SilhouetteCache* cache,
                           const TrackPass& previous) {
  return cache && options.retrack_deg > 0 && previous.keep_states &&
         previous.result.frames_before_person == 0 &&
         static_cast<int>(previous.result.frames.size()) == cache->size();
}

HeadingGuide GuideFromTrack(const TrackResult& result, const GlobalDynamics& dynamics,
                            const HeadingGuideOptions& options) {
  std::vector<Eigen::Vector3d> pelvis;
  std::vector<double> heading;
  for (const FrameResult& frame : result.frames) {
    pelvis.push_back(frame.pose.pelvis_mm);
    heading.push_back(frame.pose.heading_rad);
  }
  return MakeHeadingGuide(pelvis, heading, 1.0 / result.fps, dynamics, options);
}

// The guided passes after `first` (smoothed, its guide triggered), each
// guided by the previous pass's smoothed trajectory: a guided pass follows
// the corners better, so the next guide is better. Returns the last pass's
// result with the guide's record. The passes replay `cache`'s frames when
// given (the first pass kept them), else read the video again.
TrackResult RunGuidedPasses(const TrackOptions& options, const TrackingModel& model,
                            const BodyModel& body, const VideoInput& input,
                            const std::optional<PoseState>& init, SilhouetteExtractor* extractor,
                            const SilhouetteCache* cache, const GlobalDynamics& dynamics,
                            const HeadingGuide& guide, TrackResult::HeadingGuideRecord record,
                            TrackPass first) {
  const HeadingGuideOptions& guide_options = options.passes.heading_guide;
  HeadingGuide last_guide = guide;
  TrackPass previous = std::move(first);
  for (int pass = 0; pass < guide_options.guided_passes; ++pass) {
    if (pass > 0) last_guide = GuideFromTrack(previous.result, dynamics, guide_options);
    const GuidedPass guided{last_guide, previous};
    TrackPass next;
    if (RetracksChangedFrames(guide_options, cache, previous)) {
      std::vector<double> headings;
      for (const FrameResult& frame : previous.result.frames)
        headings.push_back(frame.pose.heading_rad);
      const std::vector<bool> retrack =
          RetrackFrames(previous.guide, last_guide.heading_rad, headings, guide_options.retrack_deg,
                        guide_options.retrack_margin);
      next = RetrackChangedFrames(options, model, body, input, init, *cache, guided, retrack);
    } else if (cache) {
      next = ReplayTrackPass(options, model, body, input, init, *cache, guided);
    } else {
      next = RunTrackPass(options, model, body, input, init, extractor, &guided, nullptr);
    }
    record.tracked_frames.push_back(next.tracked_frames);
    SmoothTrajectory(options.passes.smoother, dynamics, next.camera, init.has_value(),
                     next.Body(body), &next.result);
    record.earlier_passes_ms += previous.total_ms;
    previous = std::move(next);
  }
  record.guided_passes = guide_options.guided_passes;
  record.guided_frames =
      static_cast<int>(std::count_if(last_guide.heading_rad.begin(), last_guide.heading_rad.end(),
                                     [](const std::optional<double>& h) { return h.has_value(); }));
  record.last_pass_max_disagreement_rad =
      GuideFromTrack(previous.result, dynamics, guide_options).max_disagreement_rad;
  previous.result.heading_guide = record;
  return std::move(previous.result);
}

// SilhouetteExtractor::LearnedFromVideo's default training frames.
constexpr int kMog2TrainingFrames = 200;

// The silhouettes' extractor for `input`, and where its background came from.
SilhouetteExtractor MakeTrackExtractor(const VideoInput& input, const TrackOptions& options,
                                       TrackResult::Background* record) {
  record->shadows_suppressed = options.silhouette.suppress_shadows;
  if (input.background_path.empty() && options.learned_background == BackgroundModelKind::kMedian) {
    record->source = "median";
    const cv::Mat median =
        MedianBackgroundFromVideo(input.video_path, kMedianBackgroundFrames, &record->frames);
    return SilhouetteExtractor::FromBackgroundImage(median, options.silhouette);
  }
  BackgroundSource background;
  background.image_path = input.background_path;
  background.learned = options.learned_background;
  if (input.background_path.empty()) {
    record->source = "mog2";
    record->frames = kMog2TrainingFrames;
  } else {
    record->source = "image";
    record->path = input.background_path;
  }
  return MakeSilhouetteExtractor(input.video_path, background, options.silhouette);
}

// TrackPasses after its first pass, offline: the first pass smoothed, then
// (MHT) the heading-guided passes when the guide triggers.
TrackResult SmoothedPasses(const TrackOptions& options, const TrackingModel& model,
                           const BodyModel& body, const VideoInput& input,
                           const std::optional<PoseState>& init, SilhouetteExtractor* extractor,
                           const SilhouetteCache* cache, TrackPass first) {
  const TrackPassOptions& passes = options.passes;
  const GlobalDynamics dynamics = model.priors.ForInterval(1.0 / first.result.fps).dynamics;
  SmoothTrajectory(passes.smoother, dynamics, first.camera, init.has_value(), first.Body(body),
                   &first.result);
  if (options.method != TrackMethod::kMht || !passes.guide_heading) {
    return std::move(first.result);
  }
  const HeadingGuide guide = GuideFromTrack(first.result, dynamics, passes.heading_guide);
  TrackResult::HeadingGuideRecord record;
  record.options = passes.heading_guide;
  record.first_pass_max_disagreement_rad = guide.max_disagreement_rad;
  record.triggered = guide.triggered;
  if (!guide.triggered) {
    first.result.heading_guide = record;
    return std::move(first.result);
  }
  return RunGuidedPasses(options, model, body, input, init, extractor, cache, dynamics, guide,
                         record, std::move(first));
}

// The passes of TrackVideo with `extractor`'s silhouettes; *camera is the
// frames' calibration.
TrackResult TrackPasses(const TrackOptions& options, const TrackingModel& model,
                        const BodyModel& body, const VideoInput& input,
                        const std::optional<PoseState>& init, SilhouetteExtractor* extractor,
                        Camera* camera) {
  const TrackPassOptions& passes = options.passes;
  // The first pass keeps its frames when guided passes may follow (not with
  // a person region, whose silhouettes follow each pass's own track).
  const bool may_guide = passes.smooth_trajectory && !options.online &&
                         options.method == TrackMethod::kMht && passes.guide_heading;
  std::optional<SilhouetteCache> cache;
  if (may_guide && !options.person.start_box_px) cache.emplace();
  TrackPass first =
      RunTrackPass(options, model, body, input, init, extractor, nullptr, cache ? &*cache : nullptr,
                   cache && passes.heading_guide.retrack_deg > 0);
  *camera = first.camera;
  // Both passes after the first read the whole video.
  if (!passes.smooth_trajectory || options.online) return std::move(first.result);
  const BodyModel tracked_body = first.Body(body);
  TrackResult result = SmoothedPasses(options, model, body, input, init, extractor,
                                      cache ? &*cache : nullptr, std::move(first));
  if (options.method == TrackMethod::kMht) {
    SmoothTrackPoses(passes.pose_smoother, tracked_body, &result);
  }
  return result;
}
}  // namespace

TrackResult TrackVideo(const TrackOptions& given_options, const TrackingModel& model,
                       const BodyModel& body, const VideoInput& given_input,
                       const std::optional<PoseState>& init) {
  std::string error;
  if (!given_options.Check(&error)) throw Error(error);
  TrackOptions options = given_options;
  if (options.mht_variant == MhtVariant::kPaper) UsePaperMht(&options);
  if (options.online && given_input.background_path.empty()) {
    throw Error(
        "online tracking (--online, --mht-variant paper) needs --background, an image of the "
        "empty scene: a background learned from the video is learned from all of its frames, "
        "later ones included");
  }
  if (options.online && given_input.auto_camera) {
    throw Error(
        "online tracking (--online, --mht-variant paper) needs a calibrated --camera: --camera "
        "auto is estimated from the silhouettes of all of the video's frames");
  }
  TrackResult::Background background;
  SilhouetteExtractor extractor = MakeTrackExtractor(given_input, options, &background);
  VideoInput input = given_input;
  std::optional<AutoCameraEstimate> auto_camera;
  if (input.auto_camera) {
    if (init) {
      throw Error(
          "--camera auto: needs --init auto (a given initial pose is in its own camera's world)");
    }
    auto_camera = EstimateAutoCameraFromVideo(input.video_path, &extractor, options.max_frames,
                                              *input.auto_camera);
    input.camera = auto_camera->camera;
    options.frame.ground_y_mm = 0.0;  // AutoCamera's ground
  }
  Camera camera;
  TrackResult result = TrackPasses(options, model, body, input, init, &extractor, &camera);
  const Eigen::Isometry3d cam_from_world = camera.CamFromWorld();
  for (FrameResult& frame : result.frames) {
    if ((cam_from_world * frame.pose.pelvis_mm).z() > 0) {
      frame.pelvis_px = camera.Project(frame.pose.pelvis_mm);
    }
  }
  result.online = options.online;
  if (options.method == TrackMethod::kMht) result.mht_variant = MhtVariantName(options.mht_variant);
  const double* noise_scale = options.methods.NoiseScale(options.method);
  if (noise_scale != nullptr && *noise_scale != *TrackMethodOptions().NoiseScale(options.method))
    result.noise_scale = *noise_scale;
  result.background = background;
  result.auto_camera = auto_camera;
  return result;
}

}  // namespace llctrack
