// End-to-end: every row of docs/ERRORS.md. Each test hands the real
// `llctrack` binary one bad input and checks what a user sees: one line on
// stderr naming the file and the problem, exit code 2, and no output left
// behind (not the output folder, not a staging folder). Runtime conditions
// (no person in view, foreground everywhere) instead keep tracking, mark the
// frames in track.json and write no NaN.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <regex>
#include <string>
#include <vector>

#include "cli_fixture.h"

namespace llctrack::testing {
namespace {

class ErrorsCli : public CliTest {
 protected:
  // Runs `args` (which write to out_), expects the one-line error naming
  // `file`, and that the scratch folder holds exactly what it held before.
  void ExpectRejected(const std::string& args, const fs::path& file, const std::string& problem) {
    const std::set<std::string> before = Listing(scratch_);
    const CliResult run = RunCli(args, scratch_);
    ExpectOneLineError(run, file, problem);
    EXPECT_FALSE(fs::exists(out_)) << args;
    EXPECT_EQ(Listing(scratch_), before) << "a failed run left files behind: " << args;
  }
  void ExpectTrackRejected(const TrackInputs& inputs, const fs::path& file,
                           const std::string& problem) {
    ExpectRejected(inputs.Args(out_), file, problem);
  }

  TrackInputs GoodInputs() { return TrackInputs::ForClip(LearnTinyModel(), SynthTinyClip()); }

  // Writes a copy of `camera` with the matrix `key` (3 x 3) replaced.
  fs::path CameraWithMatrix(const fs::path& camera, const std::string& key, const cv::Mat& value,
                            const std::string& name) {
    cv::FileStorage in(camera.string(), cv::FileStorage::READ);
    const fs::path path = scratch_ / name;
    cv::FileStorage out(path.string(), cv::FileStorage::WRITE);
    for (const char* field : {"name", "image_width", "image_height"}) {
      if (std::string(field) == "name") {
        out << field << static_cast<std::string>(in[field]);
      } else {
        out << field << static_cast<int>(in[field]);
      }
    }
    for (const char* field :
         {"camera_matrix", "distortion_coefficients", "rotation", "translation"}) {
      cv::Mat matrix;
      in[field] >> matrix;
      out << field << (key == field ? value : matrix);
    }
    return path;
  }

  fs::path out_;  // where each command is told to write
  void SetUp() override {
    CliTest::SetUp();
    out_ = scratch_ / "out";
  }
};

// Every file `llctrack track` reads, and the main input of the other
// commands: a missing one is named, nothing is written.
TEST_F(ErrorsCli, MissingFileIsNamed) {
  const TrackInputs good = GoodInputs();
  const fs::path missing = scratch_ / "missing";
  struct Case {
    fs::path TrackInputs::*member;
    std::string name, problem;
  };
  const std::vector<Case> cases = {
      {&TrackInputs::model, "model.json", "cannot open"},
      {&TrackInputs::video, "video.mp4", "no such video file"},
      {&TrackInputs::camera, "camera.yaml", "no such camera file"},
      {&TrackInputs::subject, "subject.json", "cannot open"},
      {&TrackInputs::init, "init.json", "cannot open"},
      {&TrackInputs::background, "background.png", "no such background"},
      {&TrackInputs::skeleton, "skeleton.asf", "cannot open"}};
  for (const Case& c : cases) {
    TrackInputs inputs = good;
    inputs.*c.member = missing / c.name;
    ExpectTrackRejected(inputs, inputs.*c.member, c.problem);
  }
  const fs::path truth = good.subject.parent_path() / "truth_markers.csv";
  ExpectRejected("eval --truth " + (missing / "truth.csv").string() + " --estimate " +
                     truth.string() + " --report " + out_.string(),
                 missing / "truth.csv", "cannot open");
  ExpectRejected("eval --truth " + truth.string() + " --estimate " + truth.string() + " --camera " +
                     (missing / "camera.yaml").string() + " --report " + out_.string(),
                 missing / "camera.yaml", "no such camera file");
  ExpectRejected("learn --mocap " + (missing / "walk.bvh").string() + " --out " + out_.string(),
                 missing / "walk.bvh", "cannot open");
  ExpectRejected("synth --mocap " + (missing / "walk.amc").string() + " --out " + out_.string(),
                 missing / "walk.amc", "no such motion file");
  const fs::path track = scratch_ / "track";  // a track folder: markers.csv
  fs::create_directories(track);
  fs::copy_file(truth, track / "markers.csv");
  out_ = scratch_ / "overlay.mp4";
  ExpectRejected("overlay --video " + (missing / "video.mp4").string() + " --camera " +
                     good.camera.string() + " --track " + track.string() + " --subject " +
                     good.subject.string() + " --out " + out_.string(),
                 missing / "video.mp4", "no such");
}

// Not a video, an empty file, and a real clip cut in half (an MP4 written by
// OpenCV keeps its index at the end, so nothing of it decodes).
TEST_F(ErrorsCli, UnreadableOrTruncatedVideo) {
  const TrackInputs good = GoodInputs();
  const std::string video = ReadText(good.video);
  ASSERT_GT(video.size(), 1000u);
  const std::vector<std::pair<std::string, std::string>> files = {
      {"not_a_video.mp4", "this is not a video\n"},
      {"empty.mp4", ""},
      {"truncated.mp4", video.substr(0, video.size() / 2)}};
  for (const auto& [name, bytes] : files) {
    TrackInputs inputs = good;
    inputs.video = scratch_ / name;
    WriteText(inputs.video, bytes);
    ExpectTrackRejected(inputs, inputs.video, bytes.empty() ? "empty video" : "cannot decode");
  }
  // The learned-background path opens the video first: same message.
  TrackInputs learned = good;
  learned.video = scratch_ / "truncated.mp4";
  learned.background.clear();
  ExpectTrackRejected(learned, learned.video, "cannot decode");
}

// Without --skeleton, track takes the skeleton from the manifest.json beside
// --subject (ReadClipManifest): one without its "source" is named.
TEST_F(ErrorsCli, IncompleteManifestBesideTheSubjectIsNamed) {
  TrackInputs inputs = GoodInputs();
  const fs::path clip = scratch_ / "clip_without_source";
  fs::create_directories(clip);
  fs::copy_file(inputs.subject, clip / "subject.json");
  nlohmann::json manifest =
      nlohmann::json::parse(ReadText(inputs.subject.parent_path() / "manifest.json"));
  manifest.erase("source");
  WriteText(clip / "manifest.json", manifest.dump());
  inputs.subject = clip / "subject.json";
  ExpectTrackRejected(inputs, clip / "manifest.json", "key 'source' missing");
}

// Frames of another aspect ratio than the calibration's cannot be a resized
// copy of the calibrated view (same aspect: the camera is scaled, docs/ERRORS.md).
TEST_F(ErrorsCli, VideoFrameSizeDiffersFromCalibration) {
  const TrackInputs good = GoodInputs();
  cv::FileStorage in(good.camera.string(), cv::FileStorage::READ);
  ASSERT_EQ(static_cast<int>(in["image_width"]), 160);
  TrackInputs inputs = good;
  inputs.camera = scratch_ / "wide.yaml";
  std::string text = ReadText(good.camera);
  text = std::regex_replace(text, std::regex("image_width: 160"), "image_width: 320");
  WriteText(inputs.camera, text);
  ExpectTrackRejected(inputs, inputs.video, "calibrated for 320x120");
}

TEST_F(ErrorsCli, CalibrationWithSingularKOrNonOrthonormalR) {
  const TrackInputs good = GoodInputs();
  cv::FileStorage in(good.camera.string(), cv::FileStorage::READ);
  cv::Mat K, R;
  in["camera_matrix"] >> K;
  in["rotation"] >> R;
  // Zero focal lengths: K has rank 1.
  cv::Mat singular = K.clone();
  singular.at<double>(0, 0) = 0;
  singular.at<double>(1, 1) = 0;
  TrackInputs inputs = good;
  inputs.camera = CameraWithMatrix(good.camera, "camera_matrix", singular, "singular.yaml");
  ExpectTrackRejected(inputs, inputs.camera, "camera_matrix focal lengths must be positive");
  // Positive but vanishing focal lengths: det K = fx fy below 1e-12.
  singular.at<double>(0, 0) = 1e-7;
  singular.at<double>(1, 1) = 1e-7;
  inputs.camera = CameraWithMatrix(good.camera, "camera_matrix", singular, "tiny_f.yaml");
  ExpectTrackRejected(inputs, inputs.camera, "camera_matrix is singular");
  // R scaled by 1.05: still a rotation's directions, no longer orthonormal.
  inputs.camera = CameraWithMatrix(good.camera, "rotation", R * 1.05, "scaled_r.yaml");
  ExpectTrackRejected(inputs, inputs.camera, "rotation is not orthonormal");
  // A reflection (det R = -1) is orthonormal but not a rotation.
  cv::Mat reflected = R.clone();
  reflected.row(0) *= -1;
  inputs.camera = CameraWithMatrix(good.camera, "rotation", reflected, "reflected.yaml");
  ExpectTrackRejected(inputs, inputs.camera, "not +1 (a reflection)");
}

TEST_F(ErrorsCli, ModelFileOfAnotherVersionOrTruncated) {
  const TrackInputs good = GoodInputs();
  const std::string model = ReadText(good.model);
  ASSERT_NE(model.find("\"version\": 1,"), std::string::npos);
  TrackInputs inputs = good;
  inputs.model = scratch_ / "v2.json";
  std::string v2 = model;  // the first "version" is the file's (the sections' come later)
  v2.replace(v2.find("\"version\": 1,"), 13, "\"version\": 2,");
  WriteText(inputs.model, v2);
  ExpectTrackRejected(inputs, inputs.model, "version 2 is not supported");
  inputs.model = scratch_ / "truncated.json";
  WriteText(inputs.model, model.substr(0, model.size() / 2));
  ExpectTrackRejected(inputs, inputs.model, "malformed JSON");
  inputs.model = scratch_ / "other.json";
  WriteText(inputs.model, "{\"format\": \"llctrack-gplvm\", \"version\": 1}\n");
  ExpectTrackRejected(inputs, inputs.model, "not an llctrack model file");
}

// Flipping the lowest bit of a model file's byte is caught: inside the
// sections by the checksum, elsewhere because the JSON or the header breaks
// (the JSON whitespace and punctuation bytes all flip to invalid ones). The
// evenly spaced positions move past digits, whose flips are the checksum's
// case below: a flip of a 17th significant digit can leave the double, and
// so the model, as it was.
TEST_F(ErrorsCli, ModelFileWithAFlippedByte) {
  const TrackInputs good = GoodInputs();
  const std::string model = ReadText(good.model);
  TrackInputs inputs = good;
  inputs.model = scratch_ / "flipped.json";
  constexpr int kPositions = 9;
  for (int k = 0; k < kPositions; ++k) {
    std::string bytes = model;
    size_t at = (bytes.size() - 1) * k / (kPositions - 1);
    while (at + 1 < bytes.size() && std::isdigit(static_cast<unsigned char>(bytes[at]))) ++at;
    bytes[at] = static_cast<char>(bytes[at] ^ 1);
    WriteText(inputs.model, bytes);
    SCOPED_TRACE("byte " + std::to_string(at) + " of " + std::to_string(bytes.size()));
    ExpectTrackRejected(inputs, inputs.model, "");
  }
  // A digit inside a number is the case only the checksum sees.
  std::string bytes = model;
  const size_t digit = bytes.find_first_of("123456789", bytes.find("\"sections\""));
  bytes[digit] = static_cast<char>(bytes[digit] ^ 1);
  WriteText(inputs.model, bytes);
  ExpectTrackRejected(inputs, inputs.model, "checksum mismatch");
}

// The model was learned on the CMU ASF skeleton: a BVH of another skeleton
// (the cgspeed conversion of the very same motion names its joints
// differently; a hand-written two-joint one shares nothing) cannot be posed
// by its pose vector.
TEST_F(ErrorsCli, BvhWithAnotherSkeletonThanTheModel) {
  const TrackInputs good = GoodInputs();
  TrackInputs inputs = good;
  inputs.skeleton = AssetPath("cmu/bvh/39_07.bvh");
  ExpectTrackRejected(inputs, inputs.model, "does not fit the subject's skeleton");
  inputs.skeleton = scratch_ / "two_joints.bvh";
  WriteText(inputs.skeleton,
            "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n"
            "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
            "  JOINT Spine\n  {\n    OFFSET 0 10 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
            "    End Site\n    {\n      OFFSET 0 10 0\n    }\n  }\n}\n"
            "MOTION\nFrames: 1\nFrame Time: 0.0333333\n0 90 0 0 0 0 0 0 0\n");
  ExpectTrackRejected(inputs, inputs.model, "does not fit the subject's skeleton");
}

// NaN (and infinity, which JSON cannot spell but an overflowing literal
// becomes) in every kind of input file.
TEST_F(ErrorsCli, NanInInputs) {
  const TrackInputs good = GoodInputs();
  TrackInputs inputs = good;
  cv::FileStorage in(good.camera.string(), cv::FileStorage::READ);
  cv::Mat K;
  in["camera_matrix"] >> K;
  K.at<double>(0, 2) = std::nan("");
  inputs.camera = CameraWithMatrix(good.camera, "camera_matrix", K, "nan_camera.yaml");
  ExpectTrackRejected(inputs, inputs.camera, "non-finite");

  const std::string subject = ReadText(good.subject);
  const size_t number = subject.find_first_of("0123456789", subject.find("radii_mm"));
  inputs = good;
  // Outside the clip folder the subject's skeleton is not found through the
  // clip's manifest.json, so it is named.
  inputs.skeleton = AssetPath("cmu/amc/39/39.asf");
  inputs.subject = scratch_ / "nan_subject.json";
  WriteText(inputs.subject, subject.substr(0, number) + "NaN" + subject.substr(number + 1));
  ExpectTrackRejected(inputs, inputs.subject, "malformed JSON");
  inputs.subject = scratch_ / "inf_subject.json";
  WriteText(inputs.subject, subject.substr(0, number) + "1e999" + subject.substr(number + 1));
  ExpectTrackRejected(inputs, inputs.subject, "");

  const std::string init = ReadText(good.init);
  const size_t heading = init.find("\"heading_rad\": ") + std::string("\"heading_rad\": ").size();
  inputs = good;
  inputs.init = scratch_ / "inf_init.json";
  WriteText(inputs.init,
            init.substr(0, heading) + "-1e999" + init.substr(init.find_first_of(",\n", heading)));
  ExpectTrackRejected(inputs, inputs.init, "");

  // A BVH frame with "nan" as a channel value (strtod would accept it).
  const fs::path bvh = scratch_ / "nan.bvh";
  std::string motion = ReadText(AssetPath("cmu/bvh/39_07.bvh"));
  const size_t first_frame = motion.find('\n', motion.find("Frame Time:")) + 1;
  motion.replace(first_frame, motion.find(' ', first_frame) - first_frame, "nan");
  WriteText(bvh, motion);
  ExpectRejected("synth --mocap " + bvh.string() + " --out " + out_.string() + " --frames 2", bvh,
                 "");

  // Marker tables: a NaN coordinate in the estimate given to eval.
  const fs::path truth = good.subject.parent_path() / "truth_markers.csv";
  std::string table = ReadText(truth);
  const size_t row = table.find('\n') + 1;
  const size_t value = table.find(',', table.find(',', row) + 1) + 1;
  table.replace(value, table.find(',', value) - value, "nan");
  const fs::path estimate = scratch_ / "nan_markers.csv";
  WriteText(estimate, table);
  ExpectRejected("eval --truth " + truth.string() + " --estimate " + estimate.string() +
                     " --report " + out_.string(),
                 estimate, "");
}

// ---- runtime conditions: tracking continues, frames are marked, no NaN ----

// Writes `frames` copies of `image` as an MP4 (the codec synth uses).
void WriteStillVideo(const fs::path& path, const cv::Mat& image, int frames) {
  cv::VideoWriter writer(path.string(), cv::VideoWriter::fourcc('m', 'p', '4', 'v'), 30.0,
                         image.size());
  ASSERT_TRUE(writer.isOpened()) << path;
  for (int f = 0; f < frames; ++f) writer.write(image);
}

// Every number in markers.csv is finite and there are `frames` x 15 rows.
void ExpectFiniteMarkers(const fs::path& track, int frames) {
  std::istringstream table(ReadText(track / "markers.csv"));
  std::string line;
  std::getline(table, line);  // header
  int rows = 0;
  while (std::getline(table, line)) {
    ++rows;
    std::istringstream fields(line);
    std::string field;
    for (int column = 0; std::getline(fields, field, ','); ++column) {
      if (column < 2) continue;  // frame, marker name
      const double value = std::stod(field);
      EXPECT_TRUE(std::isfinite(value)) << line;
    }
  }
  EXPECT_EQ(rows, frames * 15);
}

class RuntimeConditionsCli : public ErrorsCli {
 protected:
  // Tracks `frames` copies of an image made from the clip's background
  // (tracking against that background) and returns track.json.
  nlohmann::json TrackStill(const std::function<cv::Mat(const cv::Mat&)>& image_from_background,
                            int frames) {
    TrackInputs inputs = GoodInputs();
    const cv::Mat background = cv::imread(inputs.background.string());
    EXPECT_FALSE(background.empty());
    inputs.video = scratch_ / "still.mp4";
    WriteStillVideo(inputs.video, image_from_background(background), frames);
    inputs.frames = frames;
    const CliResult run = RunCli(inputs.Args(out_), scratch_);
    EXPECT_EQ(run.exit_code, 0) << run.err;
    ExpectFiniteMarkers(out_, frames);
    // nlohmann rejects NaN and infinity literals, so parsing proves none.
    return nlohmann::json::parse(ReadText(out_ / "track.json"));
  }
};

TEST_F(RuntimeConditionsCli, EmptyFramesAreMarkedPersonAbsent) {
  const nlohmann::json track = TrackStill([](const cv::Mat& background) { return background; }, 4);
  ASSERT_EQ(track["frames"].size(), 4u);
  for (const nlohmann::json& frame : track["frames"]) {
    EXPECT_EQ(frame.value("person_absent", false), true) << frame["frame"];
    EXPECT_EQ(frame.at("person_present"), false) << frame["frame"];  // no region: !person_absent
    EXPECT_EQ(frame["cost"], 0.0);
  }
  EXPECT_EQ(track["frames_person_absent"], 4);
}

TEST_F(RuntimeConditionsCli, AllForegroundFramesAreMarked) {
  // Every channel of every pixel at least 128 levels from the background.
  const nlohmann::json track = TrackStill(
      [](const cv::Mat& background) {
        cv::Mat far_away;
        cv::threshold(background, far_away, 127, 255, cv::THRESH_BINARY_INV);
        return far_away;
      },
      4);
  ASSERT_EQ(track["frames"].size(), 4u);
  for (const nlohmann::json& frame : track["frames"]) {
    EXPECT_EQ(frame.value("foreground_everywhere", false), true) << frame["frame"];
    EXPECT_FALSE(frame.value("person_absent", false));
  }
  EXPECT_EQ(track["frames_foreground_everywhere"], 4);
}

}  // namespace
}  // namespace llctrack::testing
