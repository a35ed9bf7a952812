// TrackVideo on a tiny clip the test writes (CMU 39, one camera, 160 x 120,
// 8 frames, tracked at 80 x 60) with a tiny model learned from CMU 07: every
// frame tracked from the given pose and re-posed after the smoothing, the
// progress reported, the same seed giving the same track, --no-smooth's
// per-frame pelvis, the frame-0 search without a pose, online tracking's
// causality (frames after t changed, frames up to t the same; its
// placement pace), guided
// passes replaying the first pass's frames and re-tracking only the frames
// their guide changes and following the tracked frames' guide after
// frames without the person, an engine restored from a saved state tracking on
// as the original, the estimated body's placement
// depth scale, the body estimated at the searched pose, and bad inputs as
// errors.
#include "llctrack/track/track_pipeline.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <filesystem>
#include <limits>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "llctrack/body/init_pose.h"
#include "llctrack/body/subject.h"
#include "llctrack/learn/model_file.h"
#include "llctrack/mocap/asf_amc.h"
#include "llctrack/synth/synthesize.h"
#include "llctrack/track/method_factory.h"
#include "llctrack/util/error.h"
#include "llctrack/util/video_io.h"
#include "test_paths.h"
#include "tiny_walk_scene.h"

namespace llctrack {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::LearnTinyTrackingModel;
using testing::SynthTinyWalk;

constexpr int kFrames = 8;

struct Scene {
  std::string clip;
  TrackingModel model;
  std::unique_ptr<BodyModel> body;
  PoseState init;
  VideoInput input;
};

const Scene& GetScene() {
  static const testing::ProcessScratch scratch("llctrack_track_pipeline_test");
  static const std::unique_ptr<Scene> scene = [] {
    auto s = std::make_unique<Scene>();
    s->clip = scratch.File("clip");
    const Motion walk = SynthTinyWalk(kFrames, s->clip);
    s->model = LearnTinyTrackingModel(scratch.File("model.json"));
    s->body = std::make_unique<BodyModel>(walk.skeleton, s->model.pose,
                                          ReadSubjectJson(s->clip + "/subject.json"));
    s->init = ReadInitJson(s->clip + "/init.json", s->model.pose);
    s->input.video_path = s->clip + "/cam0/video.mp4";
    s->input.camera = ReadCameraYaml(s->clip + "/cam0/camera.yaml");
    s->input.background_path = s->clip + "/cam0/background.png";
    return s;
  }();
  return *scene;
}

TrackOptions SmallOptions() {
  TrackOptions options;
  options.SetResolution(80, 60);
  return options;
}

TEST(TrackPipelineTest, TracksEveryFrameFromTheGivenPoseAndReposesAfterSmoothing) {
  const Scene& scene = GetScene();
  TrackOptions options = SmallOptions();
  std::vector<std::pair<int, int>> progress;
  options.progress = [&](const FrameResult& frame, int total) {
    progress.emplace_back(frame.frame, total);
  };
  const TrackResult result = TrackVideo(options, scene.model, *scene.body, scene.input, scene.init);
  EXPECT_EQ(result.method, "mht");
  EXPECT_NEAR(result.fps, 30.0, 1e-6);
  EXPECT_FALSE(result.init_search.has_value());
  ASSERT_EQ(result.frames.size(), static_cast<size_t>(kFrames));
  ASSERT_EQ(progress.size(), static_cast<size_t>(kFrames));
  EXPECT_TRUE(result.frames[0].initial);
  EXPECT_LT((result.frames[0].tracked_pelvis_mm - scene.init.pelvis_mm).norm(), 1e-6);
  for (int f = 0; f < kFrames; ++f) {
    const FrameResult& frame = result.frames[f];
    EXPECT_EQ(frame.frame, f);
    EXPECT_EQ(progress[f], std::make_pair(f, kFrames));
    EXPECT_FALSE(frame.person_absent) << f;
    EXPECT_EQ(f > 0, std::holds_alternative<MhtSummary>(frame.summary)) << f;
    // The markers are the (smoothed) pose's.
    Markers markers;
    scene.body->Pose(frame.pose, nullptr, &markers);
    const std::vector<Eigen::Vector3d> expected = markers.ToVector();
    for (size_t m = 0; m < expected.size(); ++m) {
      EXPECT_LT((frame.markers.ToVector()[m] - expected[m]).norm(), 1e-9) << f;
    }
  }
  ASSERT_TRUE(result.smoothing.has_value());
  EXPECT_GE(result.smoothing->passes, 1);
  ASSERT_TRUE(result.heading_guide.has_value());  // considered: MHT, smoothed
  EXPECT_EQ(result.heading_guide->triggered, result.heading_guide->guided_passes > 0);
}

TEST(TrackPipelineTest, TheSameSeedGivesTheSameTrackWithoutSmoothingThePelvisStays) {
  const Scene& scene = GetScene();
  TrackOptions options = SmallOptions();
  options.passes.smooth_trajectory = false;
  options.max_frames = 4;
  auto run = [&](std::uint64_t seed) {
    options.frame.seed = seed;
    return TrackVideo(options, scene.model, *scene.body, scene.input, scene.init);
  };
  const TrackResult a = run(3), b = run(3), c = run(4);
  ASSERT_EQ(a.frames.size(), 4u);
  EXPECT_FALSE(a.smoothing.has_value());
  EXPECT_FALSE(a.heading_guide.has_value());
  bool differs = false;
  for (int f = 0; f < 4; ++f) {
    EXPECT_EQ(a.frames[f].markers.ToVector(), b.frames[f].markers.ToVector()) << f;
    EXPECT_EQ(a.frames[f].pose.pelvis_mm, a.frames[f].tracked_pelvis_mm) << f;
    differs = differs || a.frames[f].pose.pelvis_mm != c.frames[f].pose.pelvis_mm;
  }
  EXPECT_TRUE(differs) << "another seed, the same track";
}

TEST(TrackPipelineTest, WithoutAPoseTheFrameZeroSearchStartsTheTrack) {
  const Scene& scene = GetScene();
  TrackOptions options = SmallOptions();
  options.method = TrackMethod::kParticleFilter;
  options.methods.pf.particles = 50;
  options.max_frames = 2;
  const TrackResult result =
      TrackVideo(options, scene.model, *scene.body, scene.input, std::nullopt);
  ASSERT_TRUE(result.init_search.has_value());
  const int clusters = static_cast<int>(scene.model.latent.clusters().size());
  EXPECT_EQ(result.init_search->candidates, clusters * options.init.auto_init.headings);
  EXPECT_EQ(static_cast<int>(result.init_search->refined_costs.size()),
            options.init.auto_init.refine_rounds);
  ASSERT_EQ(result.frames.size(), 2u);
  EXPECT_TRUE(result.frames[0].initial);
  EXPECT_TRUE(std::holds_alternative<ParticleStats>(result.frames[1].summary));
  EXPECT_FALSE(result.heading_guide.has_value());  // not the MHT
}

// The scene's video as MJPG (each frame coded alone, so equal frames decode
// the same in every copy), after `leading_empty` frames of the background
// alone, with every clip frame after `last_kept` black.
std::string WriteMjpgCopy(const Scene& scene, int leading_empty, int last_kept,
                          const std::string& name) {
  VideoReader reader(scene.input.video_path);
  const std::string path = fs::path(scene.clip).parent_path() / (name + ".avi");
  const cv::Mat background = cv::imread(scene.input.background_path, cv::IMREAD_COLOR);
  cv::Mat frame;
  cv::VideoWriter writer;
  for (int f = 0; reader.Read(&frame); ++f) {
    if (!writer.isOpened()) {
      writer.open(path, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30.0,
                  frame.size());
      if (!writer.isOpened()) {
        writer.open(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30.0, frame.size());
      }
      EXPECT_EQ(background.size(), frame.size());
      for (int e = 0; e < leading_empty; ++e) writer.write(background);
    }
    if (f > last_kept) frame.setTo(cv::Scalar(0, 0, 0));
    writer.write(frame);
  }
  return path;
}

std::string VideoWithLaterFramesBlack(const Scene& scene, int last_kept, const std::string& name) {
  return WriteMjpgCopy(scene, 0, last_kept, name);
}

// True when every frame up to `last` has the same estimate in both tracks.
bool SameUpTo(const TrackResult& a, const TrackResult& b, int last) {
  for (int f = 0; f <= last; ++f) {
    const FrameResult &x = a.frames.at(f), &y = b.frames.at(f);
    if (x.markers.ToVector() != y.markers.ToVector() || x.pose.pelvis_mm != y.pose.pelvis_mm ||
        x.pose.heading_rad != y.pose.heading_rad || x.pose.y != y.pose.y || x.cost != y.cost) {
      return false;
    }
  }
  return true;
}

// A guide that always triggers on the tiny clip: every frame's travel
// heading counts, and any disagreement triggers.
TrackOptions AlwaysGuidedOptions() {
  TrackOptions options = SmallOptions();
  HeadingGuideOptions& guide = options.passes.heading_guide;
  guide.half_window = 1;
  guide.trigger_window = 1;
  guide.min_speed_mm_s = 0;
  guide.trigger_deg = 0;
  options.keep_silhouettes = true;
  return options;
}

// Whether some frame's MHT prediction had the pace measured from the
// silhouette placements.
bool PacedFromPlacements(const TrackResult& result) {
  return std::any_of(result.frames.begin(), result.frames.end(), [](const FrameResult& frame) {
    const auto* summary = std::get_if<MhtSummary>(&frame.summary);
    return summary != nullptr && summary->pace_from_placement;
  });
}

constexpr double kPacedMinSpanS = 0.01;

TEST(TrackPipelineTest, OnlineFramesUpToTDoNotChangeWhenLaterFramesDo) {
  const Scene& scene = GetScene();
  constexpr int kLastKept = 4;
  VideoInput whole = scene.input, cut = scene.input;
  whole.video_path = VideoWithLaterFramesBlack(scene, kFrames, "whole");
  cut.video_path = VideoWithLaterFramesBlack(scene, kLastKept, "cut");
  {  // The two videos agree up to frame kLastKept and differ after it.
    VideoReader a(whole.video_path), b(cut.video_path);
    cv::Mat fa, fb;
    for (int f = 0; a.Read(&fa) && b.Read(&fb); ++f) {
      ASSERT_EQ(cv::norm(fa, fb, cv::NORM_INF) == 0, f <= kLastKept) << f;
    }
  }
  auto track = [&](TrackOptions options, const VideoInput& input) {
    const TrackResult result = TrackVideo(options, scene.model, *scene.body, input, scene.init);
    EXPECT_EQ(result.frames.size(), static_cast<size_t>(kFrames));
    return result;
  };
  // The default (offline) MHT smooths over the whole video: the frames up
  // to kLastKept see the later ones.
  const TrackOptions offline = SmallOptions();
  EXPECT_FALSE(SameUpTo(track(offline, whole), track(offline, cut), kLastKept));

  TrackOptions mht = SmallOptions();
  mht.online = true;
  TrackOptions paper = SmallOptions();
  paper.mht_variant = MhtVariant::kPaper;
  TrackOptions pf = mht;
  pf.method = TrackMethod::kParticleFilter;
  pf.methods.pf.particles = 50;
  TrackOptions raw = mht;  // each frame's own estimate
  raw.passes.smooth_trajectory = false;
  // The online heading guide triggered from frame 2 on (every travel
  // heading counts, any disagreement triggers), frames 3.. guided.
  TrackOptions guided = AlwaysGuidedOptions();
  guided.online = true;
  // The filter anchored by the silhouette placements, its prediction fed
  // back as the MHT's depth prior; at the clip's 120 rows, tall enough for
  // placements (track/mht_redetection.h).
  TrackOptions anchored = mht;
  anchored.SetResolution(160, 120);
  OnlineFilterOptions& filter = anchored.passes.online_filter;
  filter.placement_along_ray_sd_mm = 150;
  filter.track_depth_drift_mm = 100;
  filter.feedback_floor_sd_mm = 50;
  // The walker pace measured from the placements (--placement-pace), from
  // the second one on.
  TrackOptions paced = mht;
  paced.SetResolution(160, 120);
  paced.methods.mht.pace.from_placement = true;
  paced.methods.mht.pace.placement_min_span_s = kPacedMinSpanS;
  for (const TrackOptions& options : {mht, paper, pf, raw, guided, anchored, paced}) {
    const TrackResult a = track(options, whole), b = track(options, cut);
    EXPECT_TRUE(a.online);
    EXPECT_FALSE(a.smoothing.has_value());
    const bool filtered =
        options.passes.smooth_trajectory && options.mht_variant != MhtVariant::kPaper;
    EXPECT_EQ(a.online_filter.has_value(), filtered);
    // The MHT's online guide (no guided passes), when filtered.
    const bool mht_guide = filtered && options.method == TrackMethod::kMht;
    ASSERT_EQ(a.heading_guide.has_value(), mht_guide);
    if (mht_guide) {
      EXPECT_EQ(a.heading_guide->guided_passes, 0);
    }
    if (mht_guide && options.passes.heading_guide.trigger_deg == 0) {
      ASSERT_TRUE(a.heading_guide->triggered);
      for (int f = 0; f < kFrames; ++f) EXPECT_EQ(a.frames[f].guided, f >= 3) << f;
    }
    // Filtered: the output pelvis is not the tracker's own (after frame 0).
    EXPECT_EQ(a.frames[2].pose.pelvis_mm != a.frames[2].tracked_pelvis_mm, filtered);
    EXPECT_TRUE(SameUpTo(a, b, kLastKept)) << TrackMethodName(options.method);
    // The later frames are black: foreground everywhere, only predicted.
    EXPECT_FALSE(a.frames[kLastKept + 1].foreground_everywhere);
    EXPECT_TRUE(b.frames[kLastKept + 1].foreground_everywhere);
    // Fed back: every measured frame after the first had the filter's
    // prediction as its depth prior.
    for (int f = 1; f < kFrames; ++f) {
      const auto* summary = std::get_if<MhtSummary>(&a.frames[f].summary);
      if (summary == nullptr) continue;
      EXPECT_EQ(summary->depth_prior_mm.has_value(),
                options.passes.online_filter.feeds_back() && !a.frames[f].foreground_everywhere)
          << f;
    }
    EXPECT_EQ(PacedFromPlacements(a), options.methods.mht.pace.from_placement);
  }
  // The placements (and the feedback) move the anchored filter's output.
  TrackOptions plain = anchored;
  plain.passes.online_filter = OnlineFilterOptions();
  plain.passes.online_filter.placement_along_ray_sd_mm = std::numeric_limits<double>::infinity();
  const TrackResult with = track(anchored, cut), without = track(plain, cut);
  EXPECT_NE(with.frames[2].pose.pelvis_mm, without.frames[2].pose.pelvis_mm);
}

TEST(TrackPipelineTest, GuidedPassesScoreTheFramesTheFirstPassRead) {
  const Scene& scene = GetScene();
  auto track = [&](const TrackOptions& options, int threads) {
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    return TrackVideo(options, scene.model, *scene.body, scene.input, scene.init);
  };
  const TrackOptions guided = AlwaysGuidedOptions();
  TrackOptions once = guided;
  once.passes.guide_heading = false;
  // One pass reads the video; the guided passes replay the first pass's
  // frames, on one thread or with the frames observed on a second.
  const TrackResult read = track(once, 1), read_ahead = track(once, 2);
  const TrackResult replayed = track(guided, 1), prefetched = track(guided, 2);
  ASSERT_TRUE(replayed.heading_guide && replayed.heading_guide->triggered);
  EXPECT_EQ(replayed.heading_guide->guided_passes, 2);
  ASSERT_EQ(read.frames.size(), static_cast<size_t>(kFrames));
  ASSERT_EQ(replayed.frames.size(), read.frames.size());
  ASSERT_EQ(prefetched.frames.size(), read.frames.size());
  for (int f = 0; f < kFrames; ++f) {
    const FrameResult& frame = replayed.frames[f];
    EXPECT_TRUE(frame.guided) << f;
    EXPECT_EQ(frame.frame, f);
    ASSERT_FALSE(frame.silhouette.empty()) << f;
    EXPECT_EQ(cv::norm(frame.silhouette, read.frames[f].silhouette, cv::NORM_INF), 0) << f;
    EXPECT_EQ(frame.markers.ToVector(), prefetched.frames[f].markers.ToVector()) << f;
    EXPECT_EQ(frame.cost, prefetched.frames[f].cost) << f;
    EXPECT_EQ(read.frames[f].markers.ToVector(), read_ahead.frames[f].markers.ToVector()) << f;
  }
}

// Guided passes that re-track only the frames their guide changes: with a
// threshold no change exceeds they keep the first pass's frames (the same
// markers as one pass, no frame tracked twice); with every frame flagged
// they are the passes that re-track everything.
TEST(TrackPipelineTest, GuidedPassesRetrackOnlyTheFramesTheirGuideChanges) {
  const Scene& scene = GetScene();
  auto track = [&](const TrackOptions& options) {
    return TrackVideo(options, scene.model, *scene.body, scene.input, scene.init);
  };
  TrackOptions once = AlwaysGuidedOptions();
  once.passes.guide_heading = false;
  TrackOptions every = AlwaysGuidedOptions(), none = every, flagged = every;
  every.passes.heading_guide.retrack_deg = 0;
  none.passes.heading_guide.retrack_deg = 180;
  flagged.passes.heading_guide.retrack_deg = 1e-9;
  flagged.passes.heading_guide.retrack_margin = kFrames;
  const TrackResult one = track(once), all = track(every), kept = track(none),
                    windowed = track(flagged);
  ASSERT_TRUE(kept.heading_guide && kept.heading_guide->triggered);
  EXPECT_EQ(all.heading_guide->tracked_frames, std::vector<int>({kFrames, kFrames}));
  EXPECT_EQ(kept.heading_guide->tracked_frames, std::vector<int>({0, 0}));
  EXPECT_EQ(windowed.heading_guide->tracked_frames, std::vector<int>({kFrames, kFrames}));
  ASSERT_EQ(kept.frames.size(), one.frames.size());
  ASSERT_EQ(windowed.frames.size(), all.frames.size());
  for (size_t f = 0; f < one.frames.size(); ++f) {
    EXPECT_EQ(kept.frames[f].markers.ToVector(), one.frames[f].markers.ToVector()) << f;
    EXPECT_TRUE(kept.frames[f].guided) << f;
    EXPECT_EQ(kept.frames[f].ms, 0.0) << f;  // the first pass's time, counted there
    EXPECT_EQ(windowed.frames[f].markers.ToVector(), all.frames[f].markers.ToVector()) << f;
    EXPECT_EQ(windowed.frames[f].cost, all.frames[f].cost) << f;
  }
  // Every pass's time counted once: the kept frames' in the first pass.
  EXPECT_NEAR(kept.MeanMsPerFrame() * kFrames, kept.heading_guide->earlier_passes_ms, 1e-9);
}

// --init auto on a video whose person appears after empty frames: the
// guided passes follow the guide of the frames tracked, so the track is the
// one of the same clip without the empty frames, frame for frame.
TEST(TrackPipelineTest, GuidedPassesAfterFramesWithoutThePersonFollowTheirFramesGuide) {
  const Scene& scene = GetScene();
  constexpr int kEmpty = 3;
  VideoInput at_once = scene.input, later = scene.input;
  at_once.video_path = WriteMjpgCopy(scene, 0, kFrames, "at_once");
  later.video_path = WriteMjpgCopy(scene, kEmpty, kFrames, "later");
  TrackOptions options = AlwaysGuidedOptions();
  options.passes.heading_guide.retrack_deg = 0;  // whole passes for both videos
  const TrackResult a = TrackVideo(options, scene.model, *scene.body, at_once, std::nullopt);
  const TrackResult b = TrackVideo(options, scene.model, *scene.body, later, std::nullopt);
  EXPECT_EQ(a.frames_before_person, 0);
  EXPECT_EQ(b.frames_before_person, kEmpty);
  ASSERT_TRUE(a.heading_guide && a.heading_guide->triggered);
  ASSERT_TRUE(b.heading_guide && b.heading_guide->triggered);
  ASSERT_GT(b.heading_guide->guided_passes, 0);
  ASSERT_EQ(a.frames.size(), static_cast<size_t>(kFrames));
  ASSERT_EQ(b.frames.size(), a.frames.size());
  for (int r = 0; r < kFrames; ++r) {
    const FrameResult &x = a.frames[r], &y = b.frames[r];
    EXPECT_EQ(y.frame, r + kEmpty);  // the video's own frame numbers
    EXPECT_EQ(y.guide_heading_rad, x.guide_heading_rad) << r;
    EXPECT_EQ(y.markers.ToVector(), x.markers.ToVector()) << r;
    EXPECT_EQ(y.cost, x.cost) << r;
  }
}

// The engine's state saved after frame 3 and put into a new engine: frames
// 4 on are tracked bit for bit as by the engine that tracked them all.
TEST(TrackPipelineTest, AnMhtEngineRestoredFromASavedStateTracksOnAsTheOriginal) {
  const Scene& scene = GetScene();
  TrackOptions options = SmallOptions();
  options.keep_silhouettes = true;
  options.passes.smooth_trajectory = false;
  const TrackResult read = TrackVideo(options, scene.model, *scene.body, scene.input, scene.init);
  ASSERT_EQ(read.frames.size(), static_cast<size_t>(kFrames));
  std::vector<Observation> observations;
  for (const FrameResult& frame : read.frames) {
    observations.push_back(
        ObservationFromSilhouette(frame.silhouette, scene.input.camera, options.observation));
  }
  auto engine = [&] { return MakeMethodEngine(options, scene.model, *scene.body, 1.0 / 30); };
  MethodEngine whole = engine(), first = engine(), rest = engine();
  whole.engine->Initialize(scene.init);
  first.engine->Initialize(scene.init);
  std::vector<FrameResult> expected;
  for (int f = 0; f < kFrames; ++f) expected.push_back(whole.engine->Track(f, observations[f]));
  constexpr int kSaved = 4;
  for (int f = 0; f < kSaved; ++f) first.engine->Track(f, observations[f]);
  rest.engine->RestoreState(first.engine->SaveState());
  for (int f = kSaved; f < kFrames; ++f) {
    const FrameResult frame = rest.engine->Track(f, observations[f]);
    EXPECT_EQ(frame.markers.ToVector(), expected[f].markers.ToVector()) << f;
    EXPECT_EQ(frame.cost, expected[f].cost) << f;
    EXPECT_EQ(frame.evaluations, expected[f].evaluations) << f;
    EXPECT_EQ(std::get<MhtSummary>(frame.summary).best_mode,
              std::get<MhtSummary>(expected[f].summary).best_mode)
        << f;
  }
  // The first engine, had it gone on, agrees too: saving changed nothing.
  EXPECT_EQ(first.engine->Track(kSaved, observations[kSaved]).markers.ToVector(),
            expected[kSaved].markers.ToVector());
}

TEST(TrackPipelineTest, ThePapersMhtIsOnlineAndRecordsItsVariant) {
  const Scene& scene = GetScene();
  TrackOptions options = SmallOptions();
  options.mht_variant = MhtVariant::kPaper;
  options.max_frames = 3;
  const TrackResult result = TrackVideo(options, scene.model, *scene.body, scene.input, scene.init);
  EXPECT_TRUE(result.online);
  EXPECT_EQ(result.mht_variant, "paper");
  EXPECT_FALSE(result.smoothing.has_value());
  EXPECT_FALSE(result.heading_guide.has_value());
  ASSERT_EQ(result.frames.size(), 3u);
  EXPECT_TRUE(std::holds_alternative<MhtSummary>(result.frames[1].summary));
  TrackOptions pf = options;
  pf.method = TrackMethod::kParticleFilter;
  EXPECT_THROW(TrackVideo(pf, scene.model, *scene.body, scene.input, scene.init), Error);
}

// A body estimated on frame 0 (its radii measured a little wider than the
// person) also measures the silhouette placement's depth scale there, which
// the MHT's re-detection applies; a given body keeps the placement as it is.
TEST(TrackPipelineTest, AnEstimatedBodyMeasuresThePlacementDepthScale) {
  const Scene& scene = GetScene();
  TrackOptions options = SmallOptions();
  options.passes.smooth_trajectory = false;
  options.max_frames = 2;
  const TrackResult given = TrackVideo(options, scene.model, *scene.body, scene.input, scene.init);
  EXPECT_FALSE(given.body_estimate.has_value());
  EXPECT_EQ(given.placement_depth_scale, 1.0);

  options.init.estimate_body = true;
  const TrackResult estimated =
      TrackVideo(options, scene.model, *scene.body, scene.input, scene.init);
  ASSERT_TRUE(estimated.body_estimate.has_value());
  EXPECT_NE(estimated.placement_depth_scale, 1.0);
  EXPECT_GE(estimated.placement_depth_scale, 0.8);
  EXPECT_LE(estimated.placement_depth_scale, 1.25);
}

// Without a given pose the body is estimated at the pose the frame-0 search
// found, and the track is made with that body: its markers are the
// estimated body's, not the nominal one's.
TEST(TrackPipelineTest, WithoutAPoseTheBodyIsEstimatedAtTheSearchedPose) {
  const Scene& scene = GetScene();
  TrackOptions options = SmallOptions();
  options.method = TrackMethod::kParticleFilter;
  options.methods.pf.particles = 50;
  options.passes.smooth_trajectory = false;
  options.max_frames = 2;
  const TrackResult nominal =
      TrackVideo(options, scene.model, *scene.body, scene.input, std::nullopt);
  EXPECT_FALSE(nominal.body_estimate.has_value());

  options.init.estimate_body = true;
  const TrackResult result =
      TrackVideo(options, scene.model, *scene.body, scene.input, std::nullopt);
  ASSERT_TRUE(result.init_search.has_value());
  ASSERT_TRUE(result.body_estimate.has_value());
  EXPECT_LE(result.body_estimate->cost_scaled, result.body_estimate->cost_nominal);
  EXPECT_GE(result.placement_depth_scale, 0.8);
  EXPECT_LE(result.placement_depth_scale, 1.25);
  const BodyModel estimated(result.body_estimate->skeleton, scene.model.pose,
                            result.body_estimate->subject);
  ASSERT_EQ(result.frames.size(), 2u);
  for (const FrameResult& frame : result.frames) {
    Markers own, given;
    estimated.Pose(frame.pose, nullptr, &own);
    scene.body->Pose(frame.pose, nullptr, &given);
    double own_mm = 0, given_mm = 0;
    for (size_t m = 0; m < own.ToVector().size(); ++m) {
      own_mm = std::max(own_mm, (frame.markers.ToVector()[m] - own.ToVector()[m]).norm());
      given_mm = std::max(given_mm, (frame.markers.ToVector()[m] - given.ToVector()[m]).norm());
    }
    EXPECT_LT(own_mm, 1e-6) << frame.frame;
    EXPECT_GT(given_mm, 1.0) << frame.frame;
  }
}

TEST(TrackPipelineTest, BadInputsAreErrors) {
  const Scene& scene = GetScene();
  const TrackOptions options = SmallOptions();
  VideoInput squashed = scene.input;
  squashed.camera.width = 100;  // calibrated for a square image
  squashed.camera.height = 100;
  try {
    TrackVideo(options, scene.model, *scene.body, squashed, scene.init);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("another aspect ratio"));
  }
  VideoInput missing = scene.input;
  missing.background_path = scene.clip + "/no_background.png";
  EXPECT_THROW(TrackVideo(options, scene.model, *scene.body, missing, scene.init), Error);
  TrackOptions bad = options;
  bad.max_frames = -1;
  EXPECT_THROW(TrackVideo(bad, scene.model, *scene.body, scene.input, scene.init), Error);
  // Online needs a background image: a learned one is learned from every frame.
  TrackOptions online = options;
  online.online = true;
  VideoInput learned = scene.input;
  learned.background_path.clear();
  try {
    TrackVideo(online, scene.model, *scene.body, learned, scene.init);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("needs --background"));
  }
}

}  // namespace
}  // namespace llctrack
