// `llctrack track` end to end on a tiny synthetic clip of the test subject
// (CMU 39, 160 x 120, one camera) with a tiny model of the training subject
// (CMU 07): the outputs the issue asks for, every method against a frozen
// frame-0 pose, MHT against a measured error bound, the same seed giving the
// same outputs, and --init auto's first frame.
//
// The bounds were measured on this clip (seed 5) and model and are set with
// a margin (each test says what was measured); they are not the paper-scale
// accuracy, which docs/PERFORMANCE.md reports on full clips at 640 x 480.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "cli_fixture.h"
#include "llctrack/body/init_pose.h"
#include "llctrack/body/subject.h"
#include "llctrack/camera/camera.h"
#include "llctrack/eval/marker_error.h"
#include "llctrack/eval/marker_table.h"
#include "llctrack/mocap/asf_amc.h"
#include "llctrack/mocap/bvh.h"
#include "llctrack/track/track_pipeline.h"
#include "llctrack/track/track_writer.h"
#include "llctrack/util/json_io.h"

namespace llctrack::testing {
namespace {

constexpr int kFrames = 8;

class TrackCli : public CliTest {
 protected:
  void SetUp() override {
    CliTest::SetUp();
    clip_ = SynthTinyClip(kFrames);
  }

  // A model with the GPLVM section (gplvm-pf needs it): one clip, few
  // iterations, a couple of seconds.
  fs::path LearnModelWithGplvm() {
    const fs::path model = scratch_ / "model_gplvm" / "model.json";
    fs::create_directories(model.parent_path());
    // Two clips: the GPLVM's active set (100) needs more frames than one has.
    const CliResult run =
        RunCli("learn --mocap " + AssetPath("cmu/amc/07/07_01.amc") + " " +
                   AssetPath("cmu/amc/07/07_02.amc") + " --out " + model.string() +
                   " --factors 2 --em-iterations 20 --gplvm-iterations 60",
               scratch_);
    EXPECT_EQ(run.exit_code, 0) << run.err;
    return model;
  }

  // Runs `track` with `method` and returns the output folder.
  fs::path Track(const fs::path& model, const std::string& method, const std::string& name,
                 const std::string& extra = "") {
    TrackInputs inputs = TrackInputs::ForClip(model, clip_);
    inputs.frames = kFrames;
    inputs.extra = "--method " + method + " " + extra;
    const fs::path out = scratch_ / name;
    const CliResult run = RunCli(inputs.Args(out), scratch_);
    EXPECT_EQ(run.exit_code, 0) << run.err;
    last_stderr_ = run.err;
    return out;
  }

  double MeanError(const fs::path& out) {
    return CompareMarkers(ReadMarkerCsv((clip_ / "truth_markers.csv").string()),
                          ReadMarkerCsv((out / "markers.csv").string()))
        .mean_mm;
  }

  // The error of holding frame 0's true markers still for the whole clip.
  double FrozenFirstFrameError() {
    MarkerTable truth = ReadMarkerCsv((clip_ / "truth_markers.csv").string());
    MarkerTable frozen;
    frozen.marker_names = truth.marker_names;
    for (int f = 0; f < truth.NumFrames(); ++f)
      frozen.AddFrame(truth.frames[f], truth.positions[0]);
    return CompareMarkers(truth, frozen).mean_mm;
  }

  fs::path clip_;
  std::string last_stderr_;
};

TEST_F(TrackCli, MhtWritesMarkersBvhAndTrackJson) {
  const fs::path model = LearnTinyModel();
  const fs::path out = Track(model, "mht", "out");
  // markers.csv: the truth's frames and marker names (CompareMarkers throws otherwise).
  const MarkerTable truth = ReadMarkerCsv((clip_ / "truth_markers.csv").string());
  const MarkerTable markers = ReadMarkerCsv((out / "markers.csv").string());
  EXPECT_EQ(markers.frames, truth.frames);
  EXPECT_EQ(markers.marker_names, truth.marker_names);
  // poses.bvh: our own reader reads it back, one frame per video frame.
  const Motion motion = ReadBvh((out / "poses.bvh").string());
  EXPECT_EQ(motion.frames.rows(), kFrames);
  EXPECT_NEAR(motion.fps, 30.0, 1e-6);
  // track.json: per-frame cost, time and the modes.
  const nlohmann::json track = nlohmann::json::parse(ReadText(out / "track.json"));
  EXPECT_EQ(track["method"], "mht");
  ASSERT_EQ(track["frames"].size(), static_cast<size_t>(kFrames));
  for (const nlohmann::json& frame : track["frames"]) {
    EXPECT_TRUE(frame.contains("cost") && frame.contains("ms") && frame.contains("frame"));
    EXPECT_GT(frame["cost"].get<double>(), 0.0);
  }
  // Frame 0 is the initial pose; later frames carry the modes (10 by default).
  EXPECT_TRUE(track["frames"][0].value("initial", false));
  EXPECT_EQ(track["frames"][1]["modes"].size(), 10u);
  EXPECT_GT(track["timing"]["frames_per_second"].get<double>(), 0.0);
  // Progress on stderr: frame counter and rate.
  EXPECT_NE(last_stderr_.find("frame " + std::to_string(kFrames) + "/" + std::to_string(kFrames)),
            std::string::npos)
      << last_stderr_;
  EXPECT_NE(last_stderr_.find("frames/s"), std::string::npos);
}

// The trajectory smoother is a step after tracking: the tracker's own
// estimates (--no-smooth's) are kept in track.json, only the pelvis's
// horizontal position moves, and every marker moves with it (the poses'
// smoothing, a step of its own, off).
TEST_F(TrackCli, SmoothingMovesOnlyThePelvisAndKeepsTheTrackersOwn) {
  const fs::path model = LearnTinyModel();
  const fs::path smoothed = Track(model, "mht", "smoothed", "--smooth-pose-sd 0");
  const std::string smoothed_stderr = last_stderr_;
  const fs::path raw = Track(model, "mht", "raw", "--no-smooth");
  const nlohmann::json s = nlohmann::json::parse(ReadText(smoothed / "track.json"));
  const nlohmann::json r = nlohmann::json::parse(ReadText(raw / "track.json"));
  EXPECT_TRUE(s["trajectory_smoothing"].is_object());
  EXPECT_TRUE(r["trajectory_smoothing"].is_null());
  // The tiny clip walks straight: the heading guide is considered (after
  // smoothing only) and finds no missed turn, so there is one pass.
  ASSERT_TRUE(s["heading_guide"].is_object());
  EXPECT_FALSE(s["heading_guide"]["triggered"].get<bool>());
  EXPECT_LT(s["heading_guide"]["first_pass_max_disagreement_deg"].get<double>(), 20.0);
  EXPECT_EQ(smoothed_stderr.find("heading-guided"), std::string::npos) << smoothed_stderr;
  EXPECT_TRUE(r["heading_guide"].is_null());
  const MarkerTable sm = ReadMarkerCsv((smoothed / "markers.csv").string());
  const MarkerTable rm = ReadMarkerCsv((raw / "markers.csv").string());
  double moved = 0;
  for (int f = 0; f < kFrames; ++f) {
    const nlohmann::json& sf = s["frames"][f];
    const nlohmann::json& rf = r["frames"][f];
    EXPECT_EQ(sf["tracked_pelvis_mm"], rf["pelvis_mm"]) << f;
    EXPECT_EQ(sf["heading_rad"], rf["heading_rad"]) << f;
    const Eigen::Vector3d pelvis(sf["pelvis_mm"][0], sf["pelvis_mm"][1], sf["pelvis_mm"][2]);
    const Eigen::Vector3d tracked(sf["tracked_pelvis_mm"][0], sf["tracked_pelvis_mm"][1],
                                  sf["tracked_pelvis_mm"][2]);
    EXPECT_DOUBLE_EQ(pelvis.y(), tracked.y()) << f;
    moved = std::max(moved, (pelvis - tracked).norm());
    for (int m = 0; m < sm.NumMarkers(); ++m) {
      const Eigen::Vector3d shift = sm.positions[f][m] - rm.positions[f][m];
      EXPECT_LT((shift - (pelvis - tracked)).norm(), 0.01) << f << " " << sm.marker_names[m];
    }
  }
  EXPECT_GT(moved, 0.1) << "the smoother moved no frame";
}

// The poses' smoothing (the default) changes the joint angles after the
// last pass and nothing the pelvis smoother decided: pelvis and tracked
// pelvis are those of --smooth-pose-sd 0, markers move about the pelvis.
TEST_F(TrackCli, PoseSmoothingChangesTheJointAnglesNotThePelvis) {
  const fs::path model = LearnTinyModel();
  const fs::path smoothed = Track(model, "mht", "poses");
  const fs::path pelvis_only = Track(model, "mht", "pelvis_only", "--smooth-pose-sd 0");
  const nlohmann::json s = nlohmann::json::parse(ReadText(smoothed / "track.json"));
  const nlohmann::json p = nlohmann::json::parse(ReadText(pelvis_only / "track.json"));
  ASSERT_TRUE(s["pose_smoothing"].is_object());
  EXPECT_EQ(s["pose_smoothing"]["sd_s"].get<double>(), 0.04);
  EXPECT_TRUE(p["pose_smoothing"].is_null());
  const MarkerTable sm = ReadMarkerCsv((smoothed / "markers.csv").string());
  const MarkerTable pm = ReadMarkerCsv((pelvis_only / "markers.csv").string());
  double moved = 0;
  for (int f = 0; f < kFrames; ++f) {
    EXPECT_EQ(s["frames"][f]["pelvis_mm"], p["frames"][f]["pelvis_mm"]) << f;
    EXPECT_EQ(s["frames"][f]["tracked_pelvis_mm"], p["frames"][f]["tracked_pelvis_mm"]) << f;
    for (int m = 0; m < sm.NumMarkers(); ++m) {
      moved = std::max(moved, (sm.positions[f][m] - pm.positions[f][m]).norm());
    }
  }
  EXPECT_GT(moved, 1.0) << "the pose smoother moved no marker by a millimetre";
  // A real smoothing, not a new pose: no marker moves by more than a limb.
  EXPECT_LT(moved, 300.0);
}

// The heading-guided passes, through the library with the trigger at 0
// degrees (so the tiny straight clip takes them): the result is the last
// pass's, every walking frame carries its guide heading, the timing counts
// every pass, and the same seed gives the same result.
TEST_F(TrackCli, ForcedHeadingGuideRunsGuidedPassesDeterministically) {
  const fs::path model_path = LearnTinyModel();
  const TrackingModel model = LoadTrackingModel(model_path.string(), {});
  const Skeleton skeleton = ReadAsf(AssetPath("cmu/amc/39/39.asf"));
  const BodyModel body(skeleton, model.pose, ReadSubjectJson((clip_ / "subject.json").string()));
  const PoseState init = ReadInitJson((clip_ / "init.json").string(), model.pose);
  VideoInput input;
  input.video_path = (clip_ / "cam0" / "video.mp4").string();
  input.camera = ReadCameraYaml((clip_ / "cam0" / "camera.yaml").string());
  input.background_path = (clip_ / "cam0" / "background.png").string();
  TrackOptions options;
  options.SetResolution(80, 60);
  options.passes.heading_guide.trigger_deg = 0.0;
  options.passes.heading_guide.half_window = 2;  // 8 frames: the windows must fit
  options.passes.heading_guide.trigger_window = 3;
  const TrackResult guided = TrackVideo(options, model, body, input, init);
  ASSERT_TRUE(guided.heading_guide.has_value());
  EXPECT_TRUE(guided.heading_guide->triggered);
  EXPECT_GT(guided.heading_guide->earlier_passes_ms, 0.0);
  EXPECT_EQ(guided.heading_guide->guided_passes, 2);
  EXPECT_EQ(guided.heading_guide->guided_frames, kFrames);
  ASSERT_EQ(guided.frames.size(), static_cast<size_t>(kFrames));
  double last_pass_ms = 0;
  for (const FrameResult& frame : guided.frames) {
    EXPECT_TRUE(frame.guided);
    EXPECT_TRUE(frame.guide_heading_rad.has_value()) << frame.frame;
    last_pass_ms += frame.ms + frame.observation_ms;
  }
  const nlohmann::json json = TrackJson(guided);
  EXPECT_TRUE(json["heading_guide"]["triggered"].get<bool>());
  EXPECT_EQ(json["heading_guide"]["guided_passes"].get<int>(), 2);
  EXPECT_TRUE(json["heading_guide"]["last_pass_max_disagreement_deg"].is_number());
  EXPECT_NEAR(json["timing"]["mean_ms_per_frame"].get<double>(),
              (last_pass_ms + guided.heading_guide->earlier_passes_ms) / kFrames, 1e-6);
  EXPECT_TRUE(json["frames"][1].contains("guide_heading_rad"));

  const TrackResult again = TrackVideo(options, model, body, input, init);
  for (int f = 0; f < kFrames; ++f) {
    EXPECT_EQ(again.frames[f].markers.ToVector(), guided.frames[f].markers.ToVector()) << f;
  }
  options.passes.guide_heading = false;
  const TrackResult single = TrackVideo(options, model, body, input, init);
  EXPECT_FALSE(single.heading_guide.has_value());
  EXPECT_FALSE(single.frames[1].guided);
}

// --guided-passes reaches the heading guide's options; 0 is a one-line
// user error, not a run without guided passes (that is --no-heading-guide).
TEST_F(TrackCli, GuidedPassesZeroIsAnError) {
  TrackInputs inputs = TrackInputs::ForClip(LearnTinyModel(), clip_);
  inputs.frames = kFrames;
  inputs.extra = "--method mht --guided-passes 0";
  const CliResult run = RunCli(inputs.Args(scratch_ / "zero"), scratch_);
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
  EXPECT_NE(run.err.find("--guided-passes: must be in [1, 10], got '0'"), std::string::npos)
      << run.err;
  EXPECT_FALSE(fs::exists(scratch_ / "zero"));
}

// --online and --mht-variant paper reach track.json; without --background,
// or the paper's MHT with another method, they are one-line user errors.
TEST_F(TrackCli, OnlineAndThePapersMhtAreRecordedAndChecked) {
  const fs::path model = LearnTinyModel();
  const nlohmann::json online =
      ReadJsonFile((Track(model, "mht", "online", "--online") / "track.json").string());
  EXPECT_EQ(online.value("online", false), true);
  EXPECT_FALSE(online.contains("mht_variant"));  // "ours"
  EXPECT_TRUE(online.at("trajectory_smoothing").is_null());
  const nlohmann::json paper =
      ReadJsonFile((Track(model, "mht", "paper", "--mht-variant paper") / "track.json").string());
  EXPECT_EQ(paper.value("online", false), true);
  EXPECT_EQ(paper.value("mht_variant", std::string()), "paper");
  const nlohmann::json offline = ReadJsonFile((Track(model, "pf", "pf") / "track.json").string());
  EXPECT_FALSE(offline.contains("online"));

  TrackInputs inputs = TrackInputs::ForClip(model, clip_);
  inputs.background.clear();
  for (const auto& [extra, message] : std::vector<std::pair<std::string, std::string>>{
           {"--online", "--online: needs --background"},
           {"--mht-variant paper", "--mht-variant paper (online): needs --background"}}) {
    inputs.extra = extra;
    const CliResult run = RunCli(inputs.Args(scratch_ / "refused"), scratch_);
    EXPECT_EQ(run.exit_code, 2) << run.err;
    EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
    EXPECT_NE(run.err.find(message), std::string::npos) << run.err;
  }
  inputs = TrackInputs::ForClip(model, clip_);
  inputs.camera = "auto";
  inputs.init = "auto";
  inputs.extra = "--online";
  CliResult automatic = RunCli(inputs.Args(scratch_ / "refused"), scratch_);
  EXPECT_EQ(automatic.exit_code, 2) << automatic.err;
  EXPECT_NE(automatic.err.find("--online: needs a calibrated --camera FILE"), std::string::npos)
      << automatic.err;
  inputs = TrackInputs::ForClip(model, clip_);
  inputs.extra = "--method pf --mht-variant paper";
  CliResult run = RunCli(inputs.Args(scratch_ / "refused"), scratch_);
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_NE(run.err.find("--mht-variant paper: needs --method mht, not pf"), std::string::npos)
      << run.err;
  inputs.extra = "--mht-variant published";
  run = RunCli(inputs.Args(scratch_ / "refused"), scratch_);
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_NE(run.err.find("unknown MHT variant 'published'"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(scratch_ / "refused"));
}

// Measured at 80 x 60 with the one-clip model: MHT 35-40 mm over seeds 1-4
// with the raster likelihood (the default), 34-39 mm with the analytic one;
// 37-40 / 36-43 mm without ground contact; before the latent flow predictor
// (constant velocity from rest) 69-96 mm raster, 67-128 mm analytic; the
// frozen frame-0 pose: 173 mm. The bound is 80 mm.
TEST_F(TrackCli, MhtErrorIsBelowMeasuredBound) {
  const fs::path model = LearnTinyModel();
  EXPECT_LT(MeanError(Track(model, "mht", "out")), 80.0);
}

// Every baseline runs with its paper budget and does better than not
// tracking at all (the frozen frame-0 pose), which a walker leaves behind
// at about 45 mm per frame.
TEST_F(TrackCli, EveryBaselineBeatsAFrozenFirstFramePose) {
  const fs::path model = LearnModelWithGplvm();
  const double frozen = FrozenFirstFrameError();
  for (const std::string method : {"mht", "pf", "apf", "gplvm-pf"}) {
    const double error = MeanError(Track(model, method, "out_" + method));
    EXPECT_LT(error, frozen) << method;
    const nlohmann::json track =
        nlohmann::json::parse(ReadText(scratch_ / ("out_" + method) / "track.json"));
    EXPECT_EQ(track["method"], method);
  }
}

TEST_F(TrackCli, SameSeedGivesIdenticalOutputsForEveryMethod) {
  const fs::path model = LearnModelWithGplvm();
  for (const std::string method : {"mht", "pf", "apf", "gplvm-pf"}) {
    const fs::path a = Track(model, method, "a_" + method, "--seed 9");
    const fs::path b = Track(model, method, "b_" + method, "--seed 9");
    EXPECT_EQ(ReadText(a / "markers.csv"), ReadText(b / "markers.csv")) << method;
    EXPECT_EQ(ReadText(a / "poses.bvh"), ReadText(b / "poses.bvh")) << method;
    // track.json differs only in its timings.
    nlohmann::json ja = nlohmann::json::parse(ReadText(a / "track.json"));
    nlohmann::json jb = nlohmann::json::parse(ReadText(b / "track.json"));
    for (nlohmann::json* json : {&ja, &jb}) {
      json->erase("timing");
      for (nlohmann::json& frame : (*json)["frames"]) {
        frame.erase("ms");
        frame.erase("observation_ms");
      }
    }
    EXPECT_EQ(ja, jb) << method;
  }
}

// The MHT's re-detections run from 120 likelihood rows on, its turn and
// lost-track checks from the 11th frame on: 14 frames at 160 x 120 go
// through all of them (whether they fire depends on the track), and the
// same seed still gives the same outputs.
TEST_F(TrackCli, MhtRedetectionPathsAreDeterministic) {
  const fs::path model = LearnTinyModel();
  const fs::path clip = SynthTinyClip(14, "clip14");
  std::string outputs[2];
  for (int k = 0; k < 2; ++k) {
    TrackInputs inputs = TrackInputs::ForClip(model, clip);
    inputs.frames = 14;
    inputs.resolution = "160x120";
    inputs.extra = "--method mht --seed 3";
    const fs::path out = scratch_ / ("redetect_" + std::to_string(k));
    const CliResult run = RunCli(inputs.Args(out), scratch_);
    ASSERT_EQ(run.exit_code, 0) << run.err;
    outputs[k] = ReadText(out / "markers.csv");
    const nlohmann::json track = nlohmann::json::parse(ReadText(out / "track.json"));
    ASSERT_EQ(track["frames"].size(), 14u);
    for (const nlohmann::json& frame : track["frames"]) {
      EXPECT_FALSE(frame.contains("person_absent"));
      for (const double v : frame["pelvis_mm"]) EXPECT_TRUE(std::isfinite(v));
      // The MHT's budget (10 modes x 40), and more when the lost-track
      // search ran beside it.
      if (frame.value("initial", false)) continue;
      const int evaluations = frame["evaluations"].get<int>();
      if (frame.value("lost_search", false)) {
        EXPECT_GT(evaluations, 400);
      } else {
        EXPECT_EQ(evaluations, 400);
      }
    }
  }
  EXPECT_EQ(outputs[0], outputs[1]);
}

// --mht-modes, --mht-seeds, --mht-search-rounds and --mht-round-samples set
// the MHT's budget: modes x (seeds + rounds x samples) likelihoods a frame
// (more on a frame the lost-track search ran).
TEST_F(TrackCli, MhtBudgetFlagsSetTheEvaluationsPerFrame) {
  const fs::path model = LearnTinyModel();
  const fs::path clip = SynthTinyClip(14, "clip14");
  TrackInputs inputs = TrackInputs::ForClip(model, clip);
  inputs.frames = 6;
  inputs.resolution = "160x120";
  inputs.extra =
      "--method mht --mht-modes 2 --mht-seeds 3 --mht-search-rounds 1 --mht-round-samples 5";
  const fs::path out = scratch_ / "budget";
  const CliResult run = RunCli(inputs.Args(out), scratch_);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json track = nlohmann::json::parse(ReadText(out / "track.json"));
  int measured = 0;
  for (const nlohmann::json& frame : track["frames"]) {
    if (frame.value("initial", false) || frame.value("lost_search", false)) continue;
    EXPECT_EQ(frame["evaluations"].get<int>(), 2 * (3 + 1 * 5));
    ++measured;
  }
  EXPECT_GT(measured, 0);
}

// --calibrate-subject measures the body on frame 0 (track/subject_calibration.h):
// the measured subject.json is written beside the track, reads back, and fits
// frame 0 at least as well as the given one; by default, and with --init
// auto, the given shape is left alone.
TEST_F(TrackCli, CalibrateSubjectMeasuresTheBodyOnFrameZero) {
  const fs::path model = LearnTinyModel();
  const fs::path out = Track(model, "mht", "measured", "--calibrate-subject");
  const nlohmann::json track = nlohmann::json::parse(ReadText(out / "track.json"));
  ASSERT_TRUE(track.contains("subject_calibration"));
  const nlohmann::json& calibration = track["subject_calibration"];
  EXPECT_LE(calibration["cost_fit"].get<double>(), calibration["cost_before"].get<double>());
  EXPECT_GT(calibration["cost_after"].get<double>(), 0.0);
  EXPECT_EQ(calibration["scales"].size(), 8u);
  const double depth_scale = calibration["placement_depth_scale"].get<double>();
  EXPECT_GE(depth_scale, 0.8);
  EXPECT_LE(depth_scale, 1.25);
  const Subject measured = ReadSubjectJson((out / "subject.json").string());
  EXPECT_DOUBLE_EQ(measured.head_length_scale, calibration["scales"]["head_length"].get<double>());

  // Without calibration the given subject is written back as given.
  const fs::path given = Track(model, "mht", "given");
  const Subject input = ReadSubjectJson((clip_ / "subject.json").string());
  const Subject written = ReadSubjectJson((given / "subject.json").string());
  for (size_t i = 0; i < input.radii.size(); ++i) {
    EXPECT_NEAR(written.radii[i].start_mm, input.radii[i].start_mm, 1e-6) << i;
    EXPECT_NEAR(written.radii[i].end_mm, input.radii[i].end_mm, 1e-6) << i;
  }
  EXPECT_NEAR(written.head_length_scale, input.head_length_scale, 1e-6);
  EXPECT_FALSE(
      nlohmann::json::parse(ReadText(given / "track.json")).contains("subject_calibration"));
}

// Without --subject, the body is the nominal one of --person-height on
// 07's proportions, measured on frame 0: track.json records the estimate,
// OUT/skeleton.asf and OUT/subject.json hold it and agree, and poses.bvh is
// on that skeleton.
TEST_F(TrackCli, WithoutASubjectTheBodyIsEstimated) {
  const fs::path model = LearnTinyModel();
  TrackInputs inputs = TrackInputs::ForClip(model, clip_);
  inputs.frames = kFrames;
  inputs.subject.clear();
  inputs.skeleton = AssetPath("cmu/amc/07/07.asf");
  inputs.extra = "--method pf --person-height 1600";
  const fs::path out = scratch_ / "estimated";
  const CliResult run = RunCli(inputs.Args(out), scratch_);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json track = nlohmann::json::parse(ReadText(out / "track.json"));
  ASSERT_TRUE(track.contains("body_estimate"));
  const double height = track["body_estimate"]["height_mm"].get<double>();
  EXPECT_NEAR(height, 1600.0 * track["body_estimate"]["scale"].get<double>(), 1e-6);
  EXPECT_GE(height, 0.8 * 1600.0);
  EXPECT_LE(height, 1.2 * 1600.0);
  EXPECT_LE(track["body_estimate"]["cost_scaled"].get<double>(),
            track["body_estimate"]["cost_nominal"].get<double>());
  const double depth_scale = track["body_estimate"]["placement_depth_scale"].get<double>();
  EXPECT_GE(depth_scale, 0.8);
  EXPECT_LE(depth_scale, 1.25);
  const Skeleton estimated = ReadAsf((out / "skeleton.asf").string());
  EXPECT_NEAR(RestStatureMm(estimated), 0.87 * height, 0.01 * height);
  std::string why;
  EXPECT_TRUE(ReadSubjectJson((out / "subject.json").string()).Matches(estimated, &why)) << why;
  EXPECT_GT(MeanError(out), 0.0);

  // --body-radius-margin multiplies the radii fitted on frame 0 (1.1
  // against the default 1, the fit itself).
  inputs.extra = "--method pf --person-height 1600 --body-radius-margin 1.1";
  const fs::path widened_out = scratch_ / "margin1.1";
  const CliResult widened_run = RunCli(inputs.Args(widened_out), scratch_);
  ASSERT_EQ(widened_run.exit_code, 0) << widened_run.err;
  const Subject fitted = ReadSubjectJson((out / "subject.json").string());
  const Subject widened = ReadSubjectJson((widened_out / "subject.json").string());
  for (int part = 0; part < kNumBodyParts; ++part) {
    EXPECT_NEAR(widened.radii[part].start_mm, 1.1 * fitted.radii[part].start_mm, 0.01) << part;
    EXPECT_NEAR(widened.radii[part].end_mm, 1.1 * fitted.radii[part].end_mm, 0.01) << part;
  }

  // --body-fit-lengths fits one length factor per segment and --body-fit-hips
  // the hip joints' angle, recorded in track.json; the skeleton it tracked
  // with is written.
  inputs.extra = "--method pf --person-height 1600 --body-fit-lengths --body-fit-hips";
  const fs::path lengths_out = scratch_ / "lengths";
  const CliResult lengths_run = RunCli(inputs.Args(lengths_out), scratch_);
  ASSERT_EQ(lengths_run.exit_code, 0) << lengths_run.err;
  const nlohmann::json lengths_track =
      nlohmann::json::parse(ReadText(lengths_out / "track.json"))["body_estimate"];
  ASSERT_TRUE(lengths_track.contains("length_scales"));
  EXPECT_EQ(lengths_track["length_scales"].size(), 4u);
  for (const auto& [segment, factor] : lengths_track["length_scales"].items()) {
    EXPECT_GE(factor.get<double>(), 0.85 - 1e-9) << segment;
    EXPECT_LE(factor.get<double>(), 1.15 + 1e-9) << segment;
  }
  EXPECT_LE(lengths_track["cost_lengths"].get<double>(),
            lengths_track["cost_scaled"].get<double>());
  EXPECT_LE(std::abs(lengths_track["hip_angle_deg"].get<double>()), 15.0);
  EXPECT_LE(lengths_track["cost_hips"].get<double>(), lengths_track["cost_lengths"].get<double>());
  EXPECT_FALSE(track["body_estimate"].contains("length_scales"));  // off by default
  const Skeleton fitted_lengths = ReadAsf((lengths_out / "skeleton.asf").string());
  EXPECT_TRUE(
      ReadSubjectJson((lengths_out / "subject.json").string()).Matches(fitted_lengths, &why))
      << why;

  inputs.skeleton.clear();
  const CliResult no_skeleton = RunCli(inputs.Args(scratch_ / "none"), scratch_);
  EXPECT_EQ(no_skeleton.exit_code, 2);
  EXPECT_NE(no_skeleton.err.find("--skeleton is needed"), std::string::npos) << no_skeleton.err;
}

// Measured: frame 0 of --init auto 500-570 mm from the truth on this clip
// (seeds 1-3, at 80 x 60 and 160 x 120): the placement by the silhouette's
// box puts the walker about 0.45 m too near the camera, and the pose is a
// cluster centre's. The bound (800 mm) catches a search that lands on
// another place in the scene; it is weak, a known limitation.
TEST_F(TrackCli, AutoInitLandsNearTheTruthOnFrameZero) {
  const fs::path model = LearnTinyModel();
  TrackInputs inputs = TrackInputs::ForClip(model, clip_);
  inputs.init = "auto";
  inputs.frames = 1;
  const fs::path out = scratch_ / "auto";
  const CliResult run = RunCli(inputs.Args(out), scratch_);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const MarkerTable truth = ReadMarkerCsv((clip_ / "truth_markers.csv").string());
  MarkerTable first;
  first.marker_names = truth.marker_names;
  first.AddFrame(truth.frames[0], truth.positions[0]);
  const MarkerErrorSummary error =
      CompareMarkers(first, ReadMarkerCsv((out / "markers.csv").string()));
  EXPECT_LT(error.mean_mm, 800.0);
  const nlohmann::json track = nlohmann::json::parse(ReadText(out / "track.json"));
  EXPECT_EQ(track["init"], "auto");
  EXPECT_TRUE(fs::exists(out / "subject.json"));  // the given subject, for the overlay
}

}  // namespace
}  // namespace llctrack::testing
