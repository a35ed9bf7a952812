// End-to-end: the output-safety and range rows of docs/ERRORS.md. Each bad
// run must print one line naming the flag or file, exit 2, leave no output
// and change no input (every file under the scratch folder is compared).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_fixture.h"

namespace llctrack::testing {
namespace {

class SafetyCli : public CliTest {
 protected:
  // Runs `args`, expects the one-line error naming `named` with `problem`,
  // and the scratch folder exactly as it was.
  void ExpectRefused(const std::string& args, const std::string& named,
                     const std::string& problem) {
    const auto before = Snapshot(scratch_);
    const CliResult run = RunCli(args, scratch_);
    ExpectOneLineError(run, named, problem);
    EXPECT_TRUE(Snapshot(scratch_) == before) << "files changed or left behind by: " << args;
  }

  // 39_01.amc and its 39.asf copied into scratch/mocap.
  fs::path CopyMocap() {
    const fs::path folder = scratch_ / "mocap";
    fs::create_directories(folder);
    fs::copy_file(AssetPath("cmu/amc/39/39_01.amc"), folder / "39_01.amc");
    fs::copy_file(AssetPath("cmu/amc/39/39.asf"), folder / "39.asf");
    return folder;
  }

  static std::string Synth(const fs::path& amc, const fs::path& out) {
    return "synth --mocap " + amc.string() + " --out " + out.string() +
           " --cameras 1 --width 160 --height 120 --frames 2";
  }
  static std::string Learn(const fs::path& amc, const fs::path& out) {
    return "learn --mocap " + amc.string() + " --out " + out.string() +
           " --factors 2 --em-iterations 5 --no-gplvm";
  }
};

// synth into the folder of its own .amc/.asf, learn over its own .amc or the
// .asf beside it, eval's report over its truth: refused, nothing touched.
TEST_F(SafetyCli, OutputThatIsOrHoldsAnInputIsRefused) {
  const fs::path mocap = CopyMocap();
  ExpectRefused(Synth(mocap / "39_01.amc", mocap), "--out", "holds the input --mocap");
  ExpectRefused(Synth(mocap / "39_01.amc", scratch_), "--out", "holds the input --mocap");
  ExpectRefused(Learn(mocap / "39_01.amc", mocap / "39_01.amc"), "--out",
                "is also the input --mocap");
  ExpectRefused(Learn(mocap / "39_01.amc", mocap / "39.asf"), "--out",
                "is also the input the .asf beside --mocap");
  ExpectRefused(Learn(mocap / "39_01.amc", mocap / "model.json") + " --report " +
                    (mocap / "model.json").string(),
                "--report", "overlaps another output");
  const fs::path clip = SynthTinyClip(2);
  const fs::path truth = clip / "truth_markers.csv";
  ExpectRefused("eval --truth " + truth.string() + " --estimate " + truth.string() + " --report " +
                    truth.string(),
                "--report", "is also the input --truth");
}

// A regular file where a folder goes (and the reverse), a folder of the
// user's own files: refused. A previous output of the same command is
// replaced, and an empty folder is used.
TEST_F(SafetyCli, OutputThatIsAFileOrAForeignFolderIsRefused) {
  const fs::path amc = AssetPath("cmu/amc/39/39_01.amc");
  const fs::path notes = scratch_ / "notes.txt";
  WriteText(notes, "keep me\n");
  ExpectRefused(Synth(amc, notes), "--out", "is an existing file, not a folder");
  ExpectRefused(Synth(amc, notes / "clip"), "notes.txt", "is a file, not a folder");
  const fs::path mine = scratch_ / "mine";
  fs::create_directories(mine);
  WriteText(mine / "thesis.tex", "years of work\n");
  ExpectRefused(Synth(amc, mine), "--out", "not an output of llctrack synth");
  ExpectRefused(Learn(amc, mine), "--out", "is a folder");
  ExpectRefused(Learn(amc, scratch_ / "missing" / "model.json"), "--out", "does not exist");
  ExpectRefused("overlay --video v.mp4 --camera c.yaml --track t --subject s.json --out " +
                    (scratch_ / "o.txt").string(),
                "--out", "must name an .mp4 file");

  const fs::path clip = scratch_ / "clip";
  ASSERT_EQ(RunCli(Synth(amc, clip), scratch_).exit_code, 0);
  EXPECT_TRUE(fs::exists(clip / ".llctrack-synth"));
  const CliResult again = RunCli(Synth(amc, clip) + " --seed 2", scratch_);
  EXPECT_EQ(again.exit_code, 0) << again.err;
  // Another command's output is not synth's.
  const fs::path empty = scratch_ / "empty";
  fs::create_directories(empty);
  EXPECT_EQ(RunCli(Synth(amc, empty), scratch_).exit_code, 0);
  EXPECT_TRUE(fs::exists(empty / "manifest.json"));
  EXPECT_EQ(ReadText(mine / "thesis.tex"), "years of work\n");
}

// While another run holds the output's lock, a second run fails at once
// without doing any work; a lock left by a killed run does not block.
TEST_F(SafetyCli, ASecondRunIntoTheSameOutFailsAtOnce) {
  const fs::path amc = AssetPath("cmu/amc/39/39_01.amc");
  const fs::path out = scratch_ / "out";
  const fs::path lock = scratch_ / ".out.llctrack-lock";
  const int fd = ::open(lock.c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::write(fd, "4242\n", 5), 5);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  ExpectRefused(Synth(amc, out), "--out", "another llctrack (pid 4242) is writing it now");
  ::close(fd);  // the "other run" dies; its lock file stays behind
  const CliResult run = RunCli(Synth(amc, out), scratch_);
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_FALSE(fs::exists(lock));
}

// Numeric flags out of range, and CLI11's own errors: one line, exit 2.
TEST_F(SafetyCli, NumericFlagsOutOfRangeAreOneLineErrors) {
  const std::string amc = AssetPath("cmu/amc/39/39_01.amc");
  const std::string out = (scratch_ / "out").string();
  const std::string model = (scratch_ / "model.json").string();
  struct Case {
    std::string args, flag, problem;
  };
  const std::vector<Case> cases = {
      {Learn(amc, model) + " --fps 0", "--fps", "must be in [1, 1000], got '0'"},
      {Learn(amc, model) + " --factors 0", "--factors", "must be in"},
      {Learn(amc, model) + " --seed -1", "--seed", "expected an integer"},
      {Synth(amc, out) + " --cameras 100000", "--cameras", "must be in [1, 64]"},
      {Synth(amc, out) + " --seed -1", "--seed", "got '-1'"},
      {Synth(amc, out) + " --seed 1e23", "--seed", "got '1e23'"},
      {Synth(amc, out) + " --seed 18446744073709551616", "--seed", "expected an integer"},
      {Synth(amc, out) + " --fov 1e300", "--fov", "must be in"},
      {Synth(amc, out) + " --fps nan", "--fps", "expected a finite number"},
      {"experiment --model " + model + " --mocap " + amc + " --out " + out + " --jobs 100000",
       "--jobs", "must be in [0, 256]"},
      {"experiment --model " + model + " --mocap " + amc + " --out " + out + " --cameras 0",
       "--cameras", "must be in"},
      {"synth --mocap " + amc, "--out", "--out is required"},
      {"synth --mocap " + amc + " --out " + out + " --no-such-flag", "--no-such-flag",
       "--no-such-flag"},
  };
  for (const Case& c : cases) ExpectRefused(c.args, c.flag, c.problem);
}

// Numbers read from files, out of any sensible range: refused naming the
// file, before anything is written.
TEST_F(SafetyCli, AbsurdNumbersInFilesAreRefused) {
  const fs::path clip = SynthTinyClip(2);
  const fs::path out = scratch_ / "model.json";
  // A BVH at 1e300 frames per second.
  std::string bvh = ReadText(AssetPath("cmu/bvh/07_01.bvh"));
  const size_t time = bvh.find("Frame Time:");
  ASSERT_NE(time, std::string::npos);
  bvh.replace(time, bvh.find('\n', time) - time, "Frame Time: 1e-300");
  WriteText(scratch_ / "fast.bvh", bvh);
  ExpectRefused(Learn(scratch_ / "fast.bvh", out), "fast.bvh",
                "frame time '1e-300' s is outside 0.0001 to 10 s");

  // An estimate 1e308 mm away.
  std::string markers = ReadText(clip / "truth_markers.csv");
  const size_t row = markers.find('\n') + 1;
  const size_t x = markers.find(',', markers.find(',', row) + 1) + 1;
  markers.replace(x, markers.find(',', x) - x, "1e308");
  WriteText(scratch_ / "far.csv", markers);
  ExpectRefused("eval --truth " + (clip / "truth_markers.csv").string() + " --estimate " +
                    (scratch_ / "far.csv").string() + " --report " +
                    (scratch_ / "report.json").string(),
                "far.csv", "mm is farther than 10000000 mm");

  // Calibrations and radii no camera or person has: overlay reads both first.
  const fs::path track = scratch_ / "track";
  fs::create_directories(track);
  fs::copy_file(clip / "truth_markers.csv", track / "markers.csv");
  const std::string camera = ReadText(clip / "cam0" / "camera.yaml");
  auto overlay = [&](const fs::path& camera_file, const fs::path& subject) {
    return "overlay --video " + (clip / "cam0" / "video.mp4").string() + " --camera " +
           camera_file.string() + " --track " + track.string() + " --subject " + subject.string() +
           " --out " + (scratch_ / "overlay.mp4").string();
  };
  const std::string width_line = "image_width: 160";
  ASSERT_NE(camera.find(width_line), std::string::npos) << camera;
  std::string huge = camera;
  huge.replace(huge.find(width_line), width_line.size(), "image_width: 100000");
  huge.replace(huge.find("image_height: 120"), 17, "image_height: 75000");
  WriteText(scratch_ / "huge.yaml", huge);
  ExpectRefused(overlay(scratch_ / "huge.yaml", clip / "subject.json"), "huge.yaml",
                "is larger than 16384 pixels a side");
  std::string subject = ReadText(clip / "subject.json");
  const size_t torso = subject.find("\"torso\"");
  ASSERT_NE(torso, std::string::npos);
  const size_t first = subject.find_first_of("0123456789", torso);
  subject.replace(first, subject.find_first_of(",\n ", first) - first, "1e7");
  WriteText(scratch_ / "giant.json", subject);
  ExpectRefused(overlay(clip / "cam0" / "camera.yaml", scratch_ / "giant.json"), "giant.json",
                "is not a human radius");
}

// A video whose container declares more frames than decode: the error names
// the frame where decoding stopped.
TEST_F(SafetyCli, AVideoCutShortIsAnErrorNamingTheFrame) {
  const fs::path clip = SynthTinyClip(2);
  const fs::path avi = scratch_ / "walk.avi";
  {
    cv::VideoWriter writer(avi.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30,
                           cv::Size(160, 120));
    ASSERT_TRUE(writer.isOpened());
    for (int f = 0; f < 30; ++f) {
      cv::Mat frame(120, 160, CV_8UC3, cv::Scalar(40, 90, 160));
      cv::circle(frame, {20 + 4 * f, 60}, 10, cv::Scalar(255, 255, 255), -1);
      writer.write(frame);
    }
  }
  ASSERT_EQ(static_cast<int>(
                cv::VideoCapture(avi.string(), cv::CAP_FFMPEG).get(cv::CAP_PROP_FRAME_COUNT)),
            30);
  const std::string bytes = ReadText(avi);
  WriteText(avi, bytes.substr(0, bytes.size() * 6 / 10));
  const fs::path track = scratch_ / "track";
  fs::create_directories(track);
  fs::copy_file(clip / "truth_markers.csv", track / "markers.csv");
  ExpectRefused("overlay --video " + avi.string() + " --camera " +
                    (clip / "cam0" / "camera.yaml").string() + " --track " + track.string() +
                    " --subject " + (clip / "subject.json").string() + " --out " +
                    (scratch_ / "overlay.mp4").string(),
                "walk.avi", "decoding stopped at frame ");
}

// experiment checks its whole plan before it makes its folder.
TEST_F(SafetyCli, ExperimentRefusesABadPlanBeforeStarting) {
  const std::string amc = AssetPath("cmu/amc/39/39_01.amc");
  const fs::path model = LearnTinyModel();
  const std::string base = "experiment --model " + model.string() + " --cameras 1 --out " +
                           (scratch_ / "exp").string() + " --mocap ";
  ExpectRefused(base + amc + " --resolution 100x100", "resolution", "4:3 aspect ratio");
  ExpectRefused(base + amc + " --resolution big", "resolution", "must look like 160x120");
  ExpectRefused(base + amc + " --likelihood fancy", "likelihood", "unknown likelihood 'fancy'");
  ExpectRefused(base + amc + " --methods mht,magic", "magic", "unknown method 'magic'");
  ExpectRefused(base + amc + " " + amc, "39_01.amc", "is given twice");
  // An AMC with its header and no frame.
  const fs::path mocap = CopyMocap();
  WriteText(mocap / "39_01.amc", ":FULLY-SPECIFIED\n:DEGREES\n");
  ExpectRefused(base + (mocap / "39_01.amc").string(), "39_01.amc", "has no frames");
}

// track into a folder holding its own inputs, or into a foreign folder;
// --calibrate-subject without a given pose; an init pose no camera sees.
TEST_F(SafetyCli, TrackRefusesUnsafeOutputsAndImpossibleStarts) {
  const TrackInputs good = TrackInputs::ForClip(LearnTinyModel(), SynthTinyClip(3));
  ExpectRefused(good.Args(good.video.parent_path()), "--out", "holds the input --video");
  ExpectRefused(good.Args(good.subject.parent_path()), "--out", "holds the input");
  ExpectRefused(good.Args(good.video), "--out", "is an existing file, not a folder");
  ExpectRefused(good.Args(good.model.parent_path()), "--out", "holds the input --model");
  TrackInputs auto_init = good;
  auto_init.init = "auto";
  auto_init.extra = "--calibrate-subject";
  ExpectRefused(auto_init.Args(scratch_ / "out"), "--calibrate-subject", "not --init auto");
  TrackInputs seed = good;
  seed.extra = "--seed -1";
  ExpectRefused(seed.Args(scratch_ / "out"), "--seed", "got '-1'");

  const nlohmann::json init = nlohmann::json::parse(ReadText(good.init));
  auto moved = [&](const std::string& name, int axis, double offset_mm) {
    nlohmann::json json = init;
    json["pelvis_mm"][axis] = json["pelvis_mm"][axis].get<double>() + offset_mm;
    TrackInputs inputs = good;
    inputs.init = scratch_ / name;
    WriteText(inputs.init, json.dump());
    return inputs;
  };
  ExpectRefused(moved("up.json", 1, 5000).Args(scratch_ / "out"), "up.json",
                "outside the 160x120 image");
  ExpectRefused(moved("far.json", 2, 99000).Args(scratch_ / "out"), "far.json", "");

  // Its own previous output is replaced; the marker says it is one.
  const fs::path out = scratch_ / "out";
  const CliResult first = RunCli(good.Args(out), scratch_);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  EXPECT_TRUE(fs::exists(out / ".llctrack-track"));
  const CliResult again = RunCli(good.Args(out), scratch_);
  EXPECT_EQ(again.exit_code, 0) << again.err;
}

// A truncated AVI given to track: an error naming the frame, unless
// --frames asks for no more than decode.
TEST_F(SafetyCli, TrackRefusesAVideoCutShortUnlessFramesStopsBefore) {
  TrackInputs inputs = TrackInputs::ForClip(LearnTinyModel(), SynthTinyClip(12));
  cv::VideoCapture source(inputs.video.string(), cv::CAP_FFMPEG);
  const fs::path avi = scratch_ / "cut.avi";
  {
    cv::VideoWriter writer(avi.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30,
                           cv::Size(160, 120));
    ASSERT_TRUE(writer.isOpened());
    cv::Mat frame;
    while (source.read(frame)) writer.write(frame);
  }
  const std::string bytes = ReadText(avi);
  WriteText(avi, bytes.substr(0, bytes.size() / 2));
  inputs.video = avi;
  inputs.frames = 0;
  ExpectRefused(inputs.Args(scratch_ / "out"), "cut.avi", "decoding stopped at frame ");
  inputs.frames = 2;
  const CliResult run = RunCli(inputs.Args(scratch_ / "out"), scratch_);
  EXPECT_EQ(run.exit_code, 0) << run.err;
}

// A still image as --video: refused (naming it and what to give instead),
// unless --frames 1 asks for that one image, with a background image; then
// its track scores against the clip's truth on the one frame both have.
TEST_F(SafetyCli, AStillImageIsTrackedOnlyWhenFramesOneAsksForIt) {
  const fs::path clip = SynthTinyClip(3);
  TrackInputs inputs = TrackInputs::ForClip(LearnTinyModel(), clip);
  cv::VideoCapture source(inputs.video.string(), cv::CAP_FFMPEG);
  cv::Mat frame;
  ASSERT_TRUE(source.read(frame));
  const fs::path still = scratch_ / "still.png";
  ASSERT_TRUE(cv::imwrite(still.string(), frame));
  inputs.video = still;
  ExpectRefused(inputs.Args(scratch_ / "out"), "still.png",
                "is a still image (PNG), not a video; give a video file");
  ExpectRefused("background --video " + still.string() + " --out " + (scratch_ / "bg.png").string(),
                "still.png", "is a still image (PNG), not a video");
  inputs.frames = 1;
  const fs::path background = inputs.background;
  inputs.background.clear();
  ExpectRefused(inputs.Args(scratch_ / "out"), "still.png", "tracking it needs --background");
  inputs.background = background;
  const CliResult run = RunCli(inputs.Args(scratch_ / "out"), scratch_);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::string markers = (scratch_ / "out" / "markers.csv").string();
  const fs::path report = scratch_ / "eval.json";
  const CliResult scored = RunCli("eval --truth " + (clip / "truth_markers.csv").string() +
                                      " --estimate " + markers + " --report " + report.string(),
                                  scratch_);
  ASSERT_EQ(scored.exit_code, 0) << scored.err;
  const nlohmann::json json = nlohmann::json::parse(ReadText(report));
  EXPECT_EQ(json.at("frames"), 1);
  EXPECT_EQ(json.at("scored_frames"), nlohmann::json::array({0}));
  EXPECT_EQ(json.at("truth_frames"), 3);
  EXPECT_EQ(json.at("estimate_frames"), 1);
}

// eval scores the frames truth and estimate both have, by number (a track
// from --start-frame 1 against a truth from frame 0), and refuses tables
// that share none.
TEST_F(SafetyCli, EvalScoresTheFramesBothHave) {
  const fs::path clip = SynthTinyClip(4);
  const fs::path truth = clip / "truth_markers.csv";
  std::istringstream lines(ReadText(truth));
  std::string header, line, later, beyond;
  std::getline(lines, header);
  while (std::getline(lines, line)) {
    const int frame = std::stoi(line.substr(0, line.find(',')));
    // Frames 1..3 of the truth, the x of each marker 12 mm off.
    if (frame >= 1) {
      const size_t x = line.find(',', line.find(',') + 1) + 1;
      const size_t end = line.find(',', x);
      const double shifted = std::stod(line.substr(x, end - x)) + 12.0;
      later += line.substr(0, x) + std::to_string(shifted) + line.substr(end) + "\n";
      beyond += std::to_string(frame + 10) + line.substr(line.find(',')) + "\n";
    }
  }
  const fs::path estimate = scratch_ / "late" / "markers.csv";
  fs::create_directories(estimate.parent_path());
  WriteText(estimate, header + "\n" + later);
  const fs::path report = scratch_ / "eval.json";
  const CliResult run = RunCli("eval --truth " + truth.string() + " --estimate " +
                                   estimate.string() + " --report " + report.string(),
                               scratch_);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json json = nlohmann::json::parse(ReadText(report));
  EXPECT_EQ(json.at("frames"), 3);
  EXPECT_EQ(json.at("scored_frames"), nlohmann::json::array({1, 2, 3}));
  EXPECT_EQ(json.at("truth_frames"), 4);
  EXPECT_NEAR(json.at("mean_mm").get<double>(), 12.0, 1e-3);
  EXPECT_NE(run.out.find("scored the 3 frames (1..3) both have"), std::string::npos) << run.out;
  const fs::path disjoint = scratch_ / "beyond" / "markers.csv";
  fs::create_directories(disjoint.parent_path());
  WriteText(disjoint, header + "\n" + beyond);
  ExpectRefused("eval --truth " + truth.string() + " --estimate " + disjoint.string() +
                    " --report " + (scratch_ / "none.json").string(),
                "markers.csv", "shares no frame number with");
}

}  // namespace
}  // namespace llctrack::testing
