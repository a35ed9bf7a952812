// The writer on a hand-built TrackResult: track.json's keys and values
// (docs/formats/track.md) for the MHT's and the particle filters' summaries,
// the run's records and the timing, and the three files in their folder.
#include "llctrack/track/track_writer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>

#include "body/body_test_util.h"
#include "likelihood/likelihood_test_scene.h"
#include "llctrack/body/subject.h"
#include "llctrack/mocap/bvh.h"
#include "llctrack/util/json_io.h"
#include "test_paths.h"

namespace llctrack {
namespace {

namespace fs = std::filesystem;
using testing::AssetPath;
using testing::LikelihoodScene;

std::string TempPath(const std::string& name) {
  static const testing::ProcessScratch scratch("llctrack_track_writer_test");
  return scratch.File(name);
}

const BodyModel& Body() { return *LikelihoodScene::Get().model; }

FrameResult Frame(int index, double x_mm) {
  FrameResult frame;
  frame.frame = index;
  frame.pose = Body().pose_parameterization().FromChannels(LikelihoodScene::Get().Channels(index));
  frame.pose.pelvis_mm.x() = x_mm;
  frame.tracked_pelvis_mm = frame.pose.pelvis_mm + Eigen::Vector3d(0, 0, 5);
  Body().Pose(frame.pose, nullptr, &frame.markers);
  frame.cost = 0.5 + index;
  frame.evaluations = 10 * index;
  frame.ms = 2.0 * (index + 1);
  frame.observation_ms = 1.0;
  return frame;
}

// Frame 0 initial, frame 1 an MHT update with a lost-track search, frame 2
// a predicted APF frame without a person.
TrackResult HandBuilt() {
  TrackResult result;
  result.method = "mht";
  result.likelihood = "raster";
  result.fps = 25.0;
  result.init_search = AutoInitReport{72, 1.5, {1.2, 1.1}};
  result.frames.push_back(Frame(0, 100.0));
  result.frames[0].initial = true;

  FrameResult mht = Frame(1, 110.0);
  MhtSummary modes;
  modes.best_mode = 7;
  modes.lost_search = true;
  MhtModeSummary heavy;
  heavy.id = 7;
  heavy.cluster = 2;
  heavy.weight = 0.75;
  heavy.cost = 0.6;
  heavy.latent = Eigen::Vector2d(0.5, -0.25);
  heavy.pelvis_mm = Eigen::Vector3d(1, 2, 3);
  heavy.heading_rad = 0.125;
  MhtModeSummary light = heavy;
  light.id = 8;
  light.weight = 0.25;
  light.cost.reset();  // spawned after the measurement
  modes.modes = {heavy, light};
  mht.summary = modes;
  mht.guided = true;
  mht.guide_heading_rad = 0.5;
  result.frames.push_back(mht);

  FrameResult apf = Frame(2, 120.0);
  apf.person_absent = true;
  apf.cost = 0;
  ParticleStats particles;
  particles.particles = 100;
  particles.effective_sample_size = 40.5;
  particles.pelvis_sd_mm = 12.0;
  particles.heading_sd_rad = 0.03;
  particles.annealing_exponents = {0.1, 0.2};
  apf.summary = particles;
  result.frames.push_back(apf);

  TrackResult::Smoothing smoothing;
  smoothing.options.speed_sd_mm_s = std::numeric_limits<double>::infinity();
  smoothing.passes = 3;
  smoothing.maneuver_frames = 4;
  smoothing.placement_frames = 5;
  result.smoothing = smoothing;
  TrackResult::HeadingGuideRecord guide;
  guide.triggered = true;
  guide.first_pass_max_disagreement_rad = M_PI / 6;
  guide.last_pass_max_disagreement_rad = M_PI / 12;
  guide.guided_passes = 2;
  guide.guided_frames = 3;
  guide.earlier_passes_ms = 30.0;
  result.heading_guide = guide;
  return result;
}

// With a person box the smoothing records the followed boxes' sds and frames.
TEST(TrackWriterTest, SmoothingRecordsTheFollowedBoxesWithAPersonBox) {
  TrackResult result = HandBuilt();
  result.person_region = PersonRegionOptions();
  result.smoothing->box_frames = 7;
  result.smoothing->gated_frames = 2;
  result.smoothing->options.box_gate_sd = std::numeric_limits<double>::infinity();
  const nlohmann::json smoothing = TrackJson(result)["trajectory_smoothing"];
  EXPECT_EQ(smoothing["box_frames"], 7);
  EXPECT_EQ(smoothing["gated_frames"], 2);
  EXPECT_EQ(smoothing["box_along_ray_sd_mm"], TrajectorySmootherOptions().box_along_ray_sd_mm);
  EXPECT_EQ(smoothing["box_across_ray_sd_mm"], TrajectorySmootherOptions().box_across_ray_sd_mm);
  EXPECT_TRUE(smoothing["box_gate_sd"].is_null());  // infinite: never left out
}

TEST(TrackWriterTest, TrackJsonHoldsTheRunsRecordsAndEveryFramesSummary) {
  const TrackResult result = HandBuilt();
  const nlohmann::json json = TrackJson(result);
  EXPECT_EQ(json["format"], "llctrack.track");
  EXPECT_EQ(json["version"], 1);
  EXPECT_EQ(json["method"], "mht");
  EXPECT_EQ(json["likelihood"], "raster");
  EXPECT_EQ(json["fps"], 25.0);
  EXPECT_EQ(json["init"], "auto");
  EXPECT_EQ(json["init_search"]["candidates"], 72);
  EXPECT_EQ(json["init_search"]["best_candidate_cost"], 1.5);
  EXPECT_EQ(json["init_search"]["refined_costs"], nlohmann::json({1.2, 1.1}));
  EXPECT_FALSE(json.contains("subject_calibration"));
  const nlohmann::json& smoothing = json["trajectory_smoothing"];
  EXPECT_TRUE(smoothing["speed_sd_mm_s"].is_null());  // infinite: the pace is off
  EXPECT_TRUE(smoothing["mean_pace_mm_s"].is_null());
  EXPECT_EQ(smoothing["passes"], 3);
  EXPECT_EQ(smoothing["maneuver_frames"], 4);
  EXPECT_EQ(smoothing["placement_frames"], 5);
  EXPECT_EQ(smoothing["placement_along_ray_sd_mm"],
            TrajectorySmootherOptions().placement_along_ray_sd_mm);
  EXPECT_EQ(smoothing["along_ray_sd_mm"], TrajectorySmootherOptions().along_ray_sd_mm);
  // No person box: no box fields (tracks without one write what they did).
  EXPECT_FALSE(smoothing.contains("box_frames"));
  EXPECT_FALSE(smoothing.contains("box_along_ray_sd_mm"));
  const nlohmann::json& guide = json["heading_guide"];
  EXPECT_TRUE(guide["triggered"].get<bool>());
  EXPECT_NEAR(guide["first_pass_max_disagreement_deg"].get<double>(), 30.0, 1e-12);
  EXPECT_NEAR(guide["last_pass_max_disagreement_deg"].get<double>(), 15.0, 1e-12);
  EXPECT_EQ(guide["guided_passes"], 2);
  EXPECT_EQ(guide["trigger_deg"], HeadingGuideOptions().trigger_deg);

  const nlohmann::json& frames = json["frames"];
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_TRUE(frames[0]["initial"].get<bool>());
  EXPECT_FALSE(frames[0].contains("modes"));
  EXPECT_FALSE(frames[0].contains("guide_heading_rad"));
  EXPECT_EQ(frames[0]["pelvis_mm"][0], 100.0);
  EXPECT_EQ(frames[0]["tracked_pelvis_mm"][2].get<double>(),
            result.frames[0].pose.pelvis_mm.z() + 5);
  EXPECT_EQ(frames[0]["heading_rad"], result.frames[0].pose.heading_rad);

  const nlohmann::json& mht = frames[1];
  EXPECT_FALSE(mht.contains("initial"));
  EXPECT_EQ(mht["frame"], 1);
  EXPECT_EQ(mht["cost"], 1.5);
  EXPECT_EQ(mht["evaluations"], 10);
  EXPECT_EQ(mht["best_mode"], 7);
  EXPECT_TRUE(mht["lost_search"].get<bool>());
  EXPECT_EQ(mht["guide_heading_rad"], 0.5);
  ASSERT_EQ(mht["modes"].size(), 2u);
  EXPECT_EQ(mht["modes"][0]["id"], 7);
  EXPECT_EQ(mht["modes"][0]["cluster"], 2);
  EXPECT_EQ(mht["modes"][0]["weight"], 0.75);
  EXPECT_EQ(mht["modes"][0]["cost"], 0.6);
  EXPECT_EQ(mht["modes"][0]["latent"], nlohmann::json({0.5, -0.25}));
  EXPECT_EQ(mht["modes"][0]["pelvis_mm"], nlohmann::json({1.0, 2.0, 3.0}));
  EXPECT_EQ(mht["modes"][0]["heading_rad"], 0.125);
  EXPECT_FALSE(mht["modes"][1].contains("cost"));

  const nlohmann::json& apf = frames[2];
  EXPECT_TRUE(apf["person_absent"].get<bool>());
  EXPECT_FALSE(apf.contains("foreground_everywhere"));
  EXPECT_EQ(apf["particles"], 100);
  EXPECT_EQ(apf["effective_sample_size"], 40.5);
  EXPECT_FALSE(apf.contains("best_cost"));  // nothing scored
  EXPECT_EQ(apf["exponents"], nlohmann::json({0.1, 0.2}));
  EXPECT_EQ(apf["pelvis_sd_mm"], 12.0);

  // Every pass's time: (30 earlier + 3 + 5 + 7) / 3 frames.
  EXPECT_NEAR(json["timing"]["mean_ms_per_frame"].get<double>(), 15.0, 1e-12);
  EXPECT_NEAR(json["timing"]["frames_per_second"].get<double>(), 1000.0 / 15.0, 1e-9);
  EXPECT_EQ(json["frames_person_absent"], 1);
  EXPECT_EQ(json["frames_foreground_everywhere"], 0);
}

TEST(TrackWriterTest, AFileInitAndNoRecordsAreNulls) {
  TrackResult result;
  result.method = "pf";
  result.likelihood = "analytic";
  result.frames.push_back(Frame(0, 0.0));
  const nlohmann::json json = TrackJson(result);
  EXPECT_EQ(json["init"], "file");
  EXPECT_FALSE(json.contains("init_search"));
  EXPECT_TRUE(json["trajectory_smoothing"].is_null());
  EXPECT_TRUE(json["heading_guide"].is_null());
  EXPECT_NEAR(json["timing"]["mean_ms_per_frame"].get<double>(), 3.0, 1e-12);
}

TEST(TrackWriterTest, WritesMarkersBvhAndTrackJsonTogether) {
  const TrackResult result = HandBuilt();
  const std::string out = TempPath("out");
  WriteTrackOutputs(result, Body(), out);
  const MarkerTable markers = ReadMarkerCsv(out + "/markers.csv");
  EXPECT_EQ(markers.frames, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(markers.marker_names, MarkerNames());
  for (int f = 0; f < 3; ++f) {
    const std::vector<Eigen::Vector3d> expected = result.frames[f].markers.ToVector();
    for (size_t m = 0; m < expected.size(); ++m) {
      EXPECT_LT((markers.positions[f][m] - expected[m]).norm(), 1e-3) << f << " " << m;
    }
  }
  const Motion motion = ReadBvh(out + "/poses.bvh");
  EXPECT_EQ(motion.frames.rows(), 3);
  EXPECT_NEAR(motion.fps, 25.0, 1e-9);
  EXPECT_EQ(ReadJsonFile(out + "/track.json"), TrackJson(result));
  // No calibration or estimate: the body's own subject, for the overlay.
  const Subject written = ReadSubjectJson(out + "/subject.json");
  const Subject& given = Body().subject();
  for (size_t i = 0; i < written.radii.size(); ++i) {
    EXPECT_NEAR(written.radii[i].start_mm, given.radii[i].start_mm, 1e-6) << i;
    EXPECT_NEAR(written.radii[i].end_mm, given.radii[i].end_mm, 1e-6) << i;
  }
  EXPECT_EQ(written.bone_lengths_mm.size(), given.bone_lengths_mm.size());
  EXPECT_FALSE(fs::exists(out + "/skeleton.asf"));
}

// The body's subject.json holds each bone's length under the bone's own
// name, as the ASF states it (the scene's body is 39.asf's), and read back
// (as `track --subject` reads it) it gives the same body.
TEST(TrackWriterTest, SubjectJsonHoldsTheAsfsBoneLengthsByName) {
  const std::string out = TempPath("subject_out");
  WriteTrackOutputs(HandBuilt(), Body(), out);
  const nlohmann::json lengths = ReadJsonFile(out + "/subject.json")["skeleton"]["bone_lengths_mm"];
  const std::map<std::string, double> asf =
      testing::AsfBoneLengthsFromText(AssetPath("cmu/amc/39/39.asf"));
  ASSERT_EQ(asf.size(), 30u);
  for (const auto& [bone, length] : asf) {
    ASSERT_TRUE(lengths.contains(bone)) << bone;
    EXPECT_NEAR(lengths[bone].get<double>(), length, 1e-3) << bone;  // the ASF's 6 digits
  }
  const BodyModel back(Body().skeleton(), Body().pose_parameterization(),
                       ReadSubjectJson(out + "/subject.json"));
  const PoseState pose = HandBuilt().frames[1].pose;
  BodyGeometry expected, actual;
  Markers expected_markers, actual_markers;
  Body().Pose(pose, &expected, &expected_markers);
  back.Pose(pose, &actual, &actual_markers);
  ASSERT_EQ(actual.parts.size(), expected.parts.size());
  for (size_t i = 0; i < expected.parts.size(); ++i) {
    EXPECT_LT((actual.parts[i].start_mm - expected.parts[i].start_mm).norm(), 1e-9) << i;
    EXPECT_LT((actual.parts[i].end_mm - expected.parts[i].end_mm).norm(), 1e-9) << i;
    EXPECT_NEAR(actual.parts[i].start_radius_mm, expected.parts[i].start_radius_mm, 1e-9) << i;
    EXPECT_NEAR(actual.parts[i].end_radius_mm, expected.parts[i].end_radius_mm, 1e-9) << i;
  }
}

}  // namespace
}  // namespace llctrack
