#include "llctrack/synth/clip_manifest.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "llctrack/util/atomic_file.h"
#include "llctrack/util/error.h"
#include "llctrack/util/json_io.h"
#include "test_paths.h"

namespace llctrack {
namespace {

std::string TempPath(const std::string& name) {
  static const testing::ProcessScratch scratch("llctrack_clip_manifest_test");
  return scratch.File(name);
}

// A chained-walk manifest with every field away from its default.
ClipManifest Example() {
  ClipManifest m;
  m.llctrack_version = "9.8.7";
  m.source.mocap = "";
  m.source.asf = "/data/39.asf";
  m.source.fps = 30.0;
  m.source.frames = 158;
  m.source.skeleton = "VICON";
  m.source.clips = {"/data/39_01.amc", "/data/39_02.amc"};
  m.source.chain.transition_frames = 12;
  m.source.chain.area_center_mm = {100.5, 0.0, -20.25};
  m.source.chain.area_forward = {0.6, 0.0, 0.8};
  m.source.chain.area_half_size_mm = 3054.9;
  m.source.chain.segments = {{-1, "/data/39_01.amc", 0, 95, 0, 0, 0.0},
                             {-1, "/data/39_02.amc", 83, 75, 25, 12, 90.0}};
  m.fps = 25.0;
  m.num_frames = 158;
  m.seed = 18446744073709551615ull;  // the largest seed survives
  m.cameras = {{"cam0", "cam0", "cam0/video.mp4", "mp4v", "cam0/camera.yaml", "cam0/background.png",
                320, 240},
               {"side", "side", "side/video.avi", "MJPG", "side/camera.yaml", "side/background.png",
                640, 480}};
  m.markers = {"pelvis", "head"};
  m.files = {"truth_markers.csv", "truth_pose.csv", "poses.bvh", "subject.json", "init.json"};
  m.render = {true, 5, 0.5, true, 2, 0.15, 2.0, 0.012, 0.03};
  m.scene.ground_y_mm = -38.2;
  m.scene.walk_direction = {0.0, 0.0, 1.0};
  m.scene.light_direction = {0.3, 0.9, 0.1};
  return m;
}

TEST(ClipManifestTest, WriteThenReadGivesBackEveryField) {
  const ClipManifest written = Example();
  const std::string path = TempPath("manifest.json");
  WriteClipManifest(path, written);
  const ClipManifest read = ReadClipManifest(path);
  EXPECT_EQ(read.llctrack_version, "9.8.7");
  EXPECT_EQ(read.source.mocap, "");
  EXPECT_EQ(read.source.asf, "/data/39.asf");
  EXPECT_EQ(read.source.fps, 30.0);
  EXPECT_EQ(read.source.frames, 158);
  EXPECT_EQ(read.source.skeleton, "VICON");
  EXPECT_EQ(read.source.clips, written.source.clips);
  EXPECT_EQ(read.source.chain.transition_frames, 12);
  EXPECT_EQ(read.source.chain.area_center_mm, written.source.chain.area_center_mm);
  EXPECT_EQ(read.source.chain.area_forward, written.source.chain.area_forward);
  EXPECT_EQ(read.source.chain.area_half_size_mm, 3054.9);
  ASSERT_EQ(read.source.chain.segments.size(), 2u);
  const ChainSegment& piece = read.source.chain.segments[1];
  EXPECT_EQ(piece.clip, -1);
  EXPECT_EQ(piece.name, "/data/39_02.amc");
  EXPECT_EQ(piece.first_frame, 83);
  EXPECT_EQ(piece.frames, 75);
  EXPECT_EQ(piece.first_source_frame, 25);
  EXPECT_EQ(piece.blend_frames, 12);
  EXPECT_EQ(piece.turn_deg, 90.0);
  EXPECT_EQ(read.fps, 25.0);
  EXPECT_EQ(read.num_frames, 158);
  EXPECT_EQ(read.seed, 18446744073709551615ull);
  ASSERT_EQ(read.cameras.size(), 2u);
  const ClipCamera& side = read.cameras[1];
  EXPECT_EQ(side.name, "side");
  EXPECT_EQ(side.folder, "side");
  EXPECT_EQ(side.video, "side/video.avi");
  EXPECT_EQ(side.video_codec, "MJPG");
  EXPECT_EQ(side.camera, "side/camera.yaml");
  EXPECT_EQ(side.background, "side/background.png");
  EXPECT_EQ(side.width, 640);
  EXPECT_EQ(side.height, 480);
  EXPECT_EQ(read.markers, written.markers);
  EXPECT_EQ(read.files.truth_markers, "truth_markers.csv");
  EXPECT_EQ(read.files.truth_pose, "truth_pose.csv");
  EXPECT_EQ(read.files.poses_bvh, "poses.bvh");
  EXPECT_EQ(read.files.subject, "subject.json");
  EXPECT_EQ(read.files.init, "init.json");
  EXPECT_TRUE(read.render.motion_blur);
  EXPECT_EQ(read.render.blur_samples, 5);
  EXPECT_EQ(read.render.shutter_fraction, 0.5);
  EXPECT_TRUE(read.render.shadow);
  EXPECT_EQ(read.render.supersample, 2);
  EXPECT_EQ(read.render.shape_jitter, 0.15);
  EXPECT_EQ(read.render.noise_sigma, 2.0);
  EXPECT_EQ(read.render.flicker_sigma, 0.012);
  EXPECT_EQ(read.render.max_flicker, 0.03);
  EXPECT_EQ(read.scene.ground_y_mm, -38.2);
  EXPECT_EQ(read.scene.walk_direction, written.scene.walk_direction);
  EXPECT_EQ(read.scene.light_direction, written.scene.light_direction);
  // Written again, the file is the same bytes.
  const std::string again = TempPath("again.json");
  WriteClipManifest(again, read);
  EXPECT_EQ(ReadFileToString(again), ReadFileToString(path));
}

TEST(ClipManifestTest, ASingleClipHasNoChain) {
  ClipManifest single = Example();
  single.source.clips.clear();
  const nlohmann::json json = single.ToJson();
  EXPECT_FALSE(json["source"].contains("clips"));
  EXPECT_FALSE(json["source"].contains("chain"));
  const ClipManifest read = ClipManifest::FromJson(json, "memory");
  EXPECT_TRUE(read.source.clips.empty());
  EXPECT_TRUE(read.source.chain.segments.empty());
}

// The one-line message ReadClipManifest throws for `json` written to bad.json.
std::string ReadError(const std::string& text) {
  const std::string path = TempPath("bad.json");
  WriteFileAtomically(path, text);
  try {
    ReadClipManifest(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ClipManifestTest, AMalformedManifestIsAOneLineErrorNamingTheFileAndKey) {
  const std::string bad = TempPath("bad.json");
  const nlohmann::json good = Example().ToJson();
  nlohmann::json edited = good;
  edited["cameras"][1].erase("width");
  EXPECT_EQ(ReadError(edited.dump()), bad + ": key 'cameras[1].width' missing");
  edited = good;
  edited["source"]["fps"] = "thirty";
  EXPECT_EQ(ReadError(edited.dump()), bad + ": key 'source.fps' must be a number");
  edited = good;
  edited["num_frames"] = 2.5;
  EXPECT_EQ(ReadError(edited.dump()), bad + ": key 'num_frames' must be an integer");
  edited = good;
  edited["seed"] = -1;
  EXPECT_EQ(ReadError(edited.dump()), bad + ": key 'seed' must be a non-negative integer");
  edited = good;
  edited["scene"]["walk_direction"] = {1.0, 0.0};
  EXPECT_EQ(ReadError(edited.dump()),
            bad + ": key 'scene.walk_direction' must be an array of 3 numbers");
  edited = good;
  edited["render"] = 3;
  EXPECT_EQ(ReadError(edited.dump()), bad + ": key 'render' must be an object");
  edited = good;
  edited["version"] = 2;
  EXPECT_EQ(ReadError(edited.dump()), bad + ": version 2 is not supported (expected 1)");
  edited = good;
  edited["format"] = "llctrack.track";
  EXPECT_EQ(ReadError(edited.dump()), bad + ": format 'llctrack.track' is not 'llctrack-synth'");
  EXPECT_EQ(ReadError("[1, 2]"), bad + ": expected a JSON object");
  const std::string truncated = ReadError(good.dump().substr(0, 40));
  EXPECT_EQ(truncated.rfind(bad + ":1:", 0), 0u) << truncated;
  EXPECT_NE(truncated.find("malformed JSON"), std::string::npos) << truncated;
  EXPECT_EQ(truncated.find('\n'), std::string::npos) << truncated;
}

TEST(ClipManifestTest, FindCameraNamesTheClipsCameras) {
  const ClipManifest manifest = Example();
  EXPECT_EQ(manifest.FindCamera("side", "m.json").video, "side/video.avi");
  try {
    manifest.FindCamera("cam9", "m.json");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "m.json: no camera 'cam9' (the clip has: cam0, side)");
  }
}

TEST(ClipManifestTest, ClipFilePathNamesTheManifestOfAMissingFile) {
  const std::string manifest = TempPath("manifest.json");
  WriteFileAtomically(manifest, "{}");
  const std::string dir = std::filesystem::path(manifest).parent_path().string();
  EXPECT_EQ(ClipFilePath(dir, "manifest.json", manifest), manifest);
  try {
    ClipFilePath(dir, "cam0/video.mp4", manifest);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), dir + "/cam0/video.mp4: missing (named by " + manifest + ")");
  }
}

}  // namespace
}  // namespace llctrack
