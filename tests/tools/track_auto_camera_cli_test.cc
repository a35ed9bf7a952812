// End-to-end: `llctrack track --camera auto --init auto` on a tiny synthetic
// clip whose first frames show nobody: the search waits for the person, the
// estimated camera is written to OUT/camera.yaml, and track.json says which
// background was used. (The tiny clip's walker barely moves, so its median
// background holds the walker: the waiting is tested with the true one.)
// With --camera auto, cast shadows leave the silhouette unless --keep-shadows.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <string>

#include "cli_fixture.h"
#include "llctrack/camera/camera.h"
#include "llctrack/eval/marker_table.h"

namespace llctrack::testing {
namespace {

constexpr int kFrames = 6;
constexpr int kEmptyFrames = 3;

class TrackAutoCameraCli : public CliTest {
 protected:
  // The clip's video with `empty` frames of its empty scene first.
  fs::path VideoWithEmptyStart(const fs::path& clip, int empty) {
    const fs::path video = scratch_ / "late.avi";
    const cv::Mat background = cv::imread((clip / "cam0" / "background.png").string());
    cv::VideoCapture input((clip / "cam0" / "video.mp4").string());
    cv::VideoWriter output(video.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30.0,
                           background.size());
    EXPECT_TRUE(output.isOpened());
    for (int f = 0; f < empty; ++f) output.write(background);
    cv::Mat frame;
    while (input.read(frame)) output.write(frame);
    return video;
  }

  CliResult Track(const fs::path& model, const fs::path& clip, const fs::path& video,
                  const fs::path& out, const std::string& camera, const std::string& init) {
    TrackInputs inputs = TrackInputs::ForClip(model, clip);
    inputs.video = video;
    inputs.camera = camera;
    inputs.init = init;
    inputs.frames = kEmptyFrames + kFrames;
    inputs.extra = "--no-smooth";
    return RunCli(inputs.Args(out), scratch_);
  }
};

TEST_F(TrackAutoCameraCli, WaitsForThePersonAndWritesTheEstimatedCamera) {
  const fs::path model = LearnTinyModel();
  const fs::path clip = SynthTinyClip(kFrames);
  const fs::path video = VideoWithEmptyStart(clip, kEmptyFrames);
  const fs::path out = scratch_ / "auto";
  const CliResult run = Track(model, clip, video, out, "auto", "auto");
  ASSERT_EQ(run.exit_code, 0) << run.err;

  const nlohmann::json track = nlohmann::json::parse(ReadText(out / "track.json"));
  EXPECT_EQ(track["init_search"]["frames_before_person"], kEmptyFrames);
  ASSERT_EQ(track["frames"].size(), static_cast<size_t>(kFrames));
  EXPECT_EQ(track["frames"][0]["frame"], kEmptyFrames);  // the video's own numbers
  for (const nlohmann::json& frame : track["frames"]) {
    EXPECT_TRUE(frame.at("person_present").get<bool>()) << frame["frame"];
    const double iou = frame.at("silhouette_iou").get<double>();
    EXPECT_GT(iou, 0.0) << frame["frame"];
    EXPECT_LE(iou, 1.0) << frame["frame"];
  }
  const MarkerTable markers = ReadMarkerCsv((out / "markers.csv").string());
  ASSERT_EQ(markers.NumFrames(), kFrames);
  EXPECT_EQ(markers.frames.front(), kEmptyFrames);

  // The camera: readable by every command, standing on the ground it names,
  // as track.json records it; the truth is 160 x 120 and above the ground.
  const Camera camera = ReadCameraYaml((out / "camera.yaml").string());
  EXPECT_EQ(camera.width, 160);
  EXPECT_EQ(camera.height, 120);
  ASSERT_TRUE(camera.ground_plane.has_value());
  EXPECT_NEAR(camera.CenterInWorld().y(), track["camera"]["height_mm"].get<double>(), 1e-6);
  EXPECT_EQ(track["camera"]["source"], "auto");
  EXPECT_GE(track["camera"]["frames_used"].get<int>(), 3);
  EXPECT_EQ(track["ground"]["y_mm"].get<double>(), 0.0);
  const Camera truth = ReadCameraYaml((clip / "cam0" / "camera.yaml").string());
  EXPECT_GT(camera.CenterInWorld().y(), 0.3 * truth.CenterInWorld().y());
  EXPECT_LT(camera.CenterInWorld().y(), 3.0 * truth.CenterInWorld().y());
}

TEST_F(TrackAutoCameraCli, TrackJsonSaysWhichBackgroundWasUsed) {
  const fs::path model = LearnTinyModel();
  const fs::path clip = SynthTinyClip(3);
  TrackInputs inputs = TrackInputs::ForClip(model, clip);
  inputs.extra = "--no-smooth";
  const fs::path image = scratch_ / "image";
  ASSERT_EQ(RunCli(inputs.Args(image), scratch_).exit_code, 0);
  const nlohmann::json with_image = nlohmann::json::parse(ReadText(image / "track.json"));
  EXPECT_EQ(with_image["background"]["source"], "image");
  EXPECT_EQ(with_image["background"]["path"], inputs.background.string());
  EXPECT_FALSE(with_image.contains("camera"));
  EXPECT_FALSE(fs::exists(image / "camera.yaml"));
  inputs.background.clear();
  const fs::path median = scratch_ / "median";
  ASSERT_EQ(RunCli(inputs.Args(median), scratch_).exit_code, 0);
  const nlohmann::json without = nlohmann::json::parse(ReadText(median / "track.json"));
  EXPECT_EQ(without["background"]["source"], "median");
  EXPECT_EQ(without["background"]["frames"], 3);  // every frame of the 3-frame clip
}

TEST_F(TrackAutoCameraCli, NobodyInViewOrAGivenPoseIsOneLine) {
  const fs::path model = LearnTinyModel();
  const fs::path clip = SynthTinyClip(3);
  const fs::path empty = VideoWithEmptyStart(clip, 0);
  {
    // Only the empty scene: no frame for the camera estimate.
    const fs::path video = scratch_ / "empty.avi";
    const cv::Mat background = cv::imread((clip / "cam0" / "background.png").string());
    cv::VideoWriter output(video.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30.0,
                           background.size());
    for (int f = 0; f < 4; ++f) output.write(background);
  }
  const CliResult nobody =
      Track(model, clip, scratch_ / "empty.avi", scratch_ / "nobody", "auto", "auto");
  ExpectOneLineError(nobody, "empty.avi", "no frame shows the whole person");
  const CliResult nobody_calibrated =
      Track(model, clip, scratch_ / "empty.avi", scratch_ / "nobody2",
            (clip / "cam0" / "camera.yaml").string(), "auto");
  ExpectOneLineError(nobody_calibrated, "empty.avi", "none of its 4 frames shows the whole person");
  const CliResult given =
      Track(model, clip, empty, scratch_ / "given", "auto", (clip / "init.json").string());
  ExpectOneLineError(given, "--camera", "needs --init auto");
  EXPECT_FALSE(fs::exists(scratch_ / "given"));
}

// Footage as filmed (--camera auto) has its cast shadows dropped from the
// silhouette unless --keep-shadows: on a clip rendered with synth's shadow,
// the silhouettes the tracker saw have fewer pixels than with the shadow kept,
// and track.json's background says which it was.
TEST_F(TrackAutoCameraCli, ShadowsAreSuppressedByDefaultWithAnAutoCamera) {
  const fs::path model = LearnTinyModel();
  const fs::path clip = scratch_ / "shadow_clip";
  const CliResult synth =
      RunCli("synth --mocap " + AssetPath("cmu/amc/39/39_01.amc") + " --out " + clip.string() +
                 " --cameras 1 --width 160 --height 120 --frames " + std::to_string(kFrames) +
                 " --seed 5 --shadow",
             scratch_);
  ASSERT_EQ(synth.exit_code, 0) << synth.err;
  auto masks_px = [&](const std::string& name, const std::string& flags) {
    TrackInputs inputs = TrackInputs::ForClip(model, clip);
    inputs.camera = "auto";
    inputs.init = "auto";
    inputs.frames = kFrames;
    inputs.extra = "--no-smooth --write-masks " + (scratch_ / name).string() + " " + flags;
    const CliResult run = RunCli(inputs.Args(scratch_ / (name + "_out")), scratch_);
    EXPECT_EQ(run.exit_code, 0) << run.err;
    int pixels = 0, masks = 0;
    for (const auto& entry : fs::directory_iterator(scratch_ / name)) {
      pixels += cv::countNonZero(cv::imread(entry.path().string(), cv::IMREAD_GRAYSCALE));
      ++masks;
    }
    EXPECT_GT(masks, 0) << name;
    return pixels;
  };
  auto recorded = [&](const std::string& name) {
    const nlohmann::json track =
        nlohmann::json::parse(ReadText(scratch_ / (name + "_out") / "track.json"));
    return track["background"].value("shadows_suppressed", false);
  };
  const int by_default = masks_px("default", "");
  const int kept = masks_px("kept", "--keep-shadows");
  EXPECT_GT(by_default, 0);
  EXPECT_LT(by_default, kept);
  EXPECT_TRUE(recorded("default"));  // track.json says what the silhouettes were
  EXPECT_FALSE(recorded("kept"));

  TrackInputs both = TrackInputs::ForClip(model, clip);
  both.extra = "--suppress-shadows --keep-shadows";
  ExpectOneLineError(RunCli(both.Args(scratch_ / "both"), scratch_), "--keep-shadows",
                     "give one or neither");
}

}  // namespace
}  // namespace llctrack::testing
