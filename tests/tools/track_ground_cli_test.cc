// End-to-end: `llctrack track` with a camera file that says where the ground
// is, and with --fps.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "cli_fixture.h"
#include "llctrack/camera/camera.h"
#include "llctrack/eval/marker_table.h"
#include "llctrack/mocap/bvh.h"

namespace llctrack::testing {
namespace {

constexpr int kFrames = 4;

class TrackGroundCli : public CliTest {
 protected:
  // Tracks the clip (no smoothing) with its camera, given a ground plane at
  // world y = ground_y_mm when set; returns the output folder.
  fs::path Track(const fs::path& model, const fs::path& clip, std::optional<double> ground_y_mm,
                 const std::string& name, const std::string& extra = "") {
    TrackInputs inputs = TrackInputs::ForClip(model, clip);
    inputs.frames = kFrames;
    inputs.extra = "--no-smooth " + extra;
    if (ground_y_mm) {
      Camera camera = ReadCameraYaml(inputs.camera.string());
      camera.ground_plane = Eigen::Vector4d(0.0, 1.0, 0.0, -*ground_y_mm);
      inputs.camera = scratch_ / (name + "_camera.yaml");
      WriteCameraYaml(inputs.camera.string(), camera);
    }
    const fs::path out = scratch_ / name;
    const CliResult run = RunCli(inputs.Args(out), scratch_);
    EXPECT_EQ(run.exit_code, 0) << run.err;
    return out;
  }
};

TEST_F(TrackGroundCli, EveryHypothesisStandsOnTheCalibratedGround) {
  const fs::path model = LearnTinyModel();
  const fs::path clip = SynthTinyClip(kFrames);
  const fs::path own = Track(model, clip, std::nullopt, "own");
  const fs::path low = Track(model, clip, 0.0, "low");
  const fs::path high = Track(model, clip, 150.0, "high");
  const nlohmann::json own_json = nlohmann::json::parse(ReadText(own / "track.json"));
  EXPECT_FALSE(own_json.contains("ground"));
  const nlohmann::json high_json = nlohmann::json::parse(ReadText(high / "track.json"));
  EXPECT_EQ(high_json["ground"]["source"], "camera");
  EXPECT_EQ(high_json["ground"]["y_mm"].get<double>(), 150.0);
  // The initial pose (frame 0) is the same pose standing 150 mm higher.
  const MarkerTable low_markers = ReadMarkerCsv((low / "markers.csv").string());
  const MarkerTable high_markers = ReadMarkerCsv((high / "markers.csv").string());
  ASSERT_EQ(low_markers.NumFrames(), kFrames);
  ASSERT_EQ(high_markers.NumFrames(), kFrames);
  for (size_t m = 0; m < low_markers.marker_names.size(); ++m) {
    const Eigen::Vector3d lift = high_markers.positions[0][m] - low_markers.positions[0][m];
    EXPECT_LT((lift - Eigen::Vector3d(0.0, 150.0, 0.0)).norm(), 1e-3)
        << low_markers.marker_names[m];
  }
  // Later frames too stand higher by about the same: no hypothesis floats
  // back to the initial pose's own ground.
  for (int f = 1; f < kFrames; ++f) {
    double low_bottom = 1e9, high_bottom = 1e9;
    for (size_t m = 0; m < low_markers.marker_names.size(); ++m) {
      low_bottom = std::min(low_bottom, low_markers.positions[f][m].y());
      high_bottom = std::min(high_bottom, high_markers.positions[f][m].y());
    }
    EXPECT_NEAR(high_bottom - low_bottom, 150.0, 60.0) << "frame " << f;
  }
}

TEST_F(TrackGroundCli, FpsOverridesTheContainersRate) {
  const fs::path model = LearnTinyModel();
  const fs::path clip = SynthTinyClip(kFrames);
  const fs::path out = Track(model, clip, std::nullopt, "fps", "--fps 7");
  const nlohmann::json track = nlohmann::json::parse(ReadText(out / "track.json"));
  EXPECT_EQ(track["fps"].get<double>(), 7.0);
  EXPECT_NEAR(ReadBvh((out / "poses.bvh").string()).fps, 7.0, 1e-6);
  TrackInputs inputs = TrackInputs::ForClip(model, clip);
  inputs.extra = "--fps 0";
  const CliResult bad = RunCli(inputs.Args(scratch_ / "bad"), scratch_);
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_NE(bad.err.find("--fps"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace llctrack::testing
