// End-to-end: `llctrack synth --concat` chaining clips into one long walk.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "cli_fixture.h"
#include "llctrack/camera/camera.h"
#include "llctrack/eval/marker_table.h"

namespace llctrack::testing {
namespace {

class SynthConcatCliTest : public CliTest {};

TEST_F(SynthConcatCliTest, ChainsClipsAndListsThemInTheManifest) {
  const std::string first = AssetPath("cmu/amc/39/39_01.amc");
  const std::string second = AssetPath("cmu/amc/39/39_02.amc");
  const fs::path out = scratch_ / "long";
  const CliResult run =
      RunCli("synth --concat " + first + " " + second + " --out " + out.string() +
                 " --min-frames 300 --cameras 2 --width 96" + " --height 72 --frames 3 --seed 2",
             scratch_);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json manifest = nlohmann::json::parse(ReadText(out / "manifest.json"));
  const nlohmann::json& source = manifest["source"];
  EXPECT_EQ(source["clips"], nlohmann::json::array({first, second}));
  EXPECT_EQ(source["mocap"], "");
  EXPECT_EQ(fs::path(source["asf"].get<std::string>()).filename(), "39.asf");  // for track
  EXPECT_EQ(source["fps"], 30.0);
  EXPECT_GE(source["frames"].get<int>(), 300);  // the whole chained walk
  EXPECT_EQ(manifest["num_frames"], 3);         // of which --frames rendered 3
  const nlohmann::json& pieces = source["chain"]["pieces"];
  ASSERT_GE(pieces.size(), 4u);  // 39_01, 39_02, 39_01, 39_02 (95 + 100 frames each)
  for (size_t i = 0; i < pieces.size(); ++i)
    EXPECT_EQ(pieces[i]["clip"], i % 2 == 0 ? first : second) << i;
  EXPECT_EQ(pieces[1]["turn_deg"], 90.0);
  EXPECT_EQ(pieces[1]["blend_frames"], 12);

  // The rendered frames' truth lies in view of every placed camera.
  const MarkerTable truth = ReadMarkerCsv((out / "truth_markers.csv").string());
  ASSERT_EQ(truth.positions.size(), 3u);
  for (const char* name : {"cam0", "cam1"}) {
    const Camera camera = ReadCameraYaml((out / name / "camera.yaml").string());
    for (const auto& frame : truth.positions)
      for (const Eigen::Vector3d& marker : frame) {
        const Eigen::Vector2d px = camera.Project(marker);
        EXPECT_TRUE(px.x() > 0 && px.y() > 0 && px.x() < 96 && px.y() < 72) << name;
      }
  }
}

// `llctrack track` finds the subject's skeleton through the manifest.
TEST_F(SynthConcatCliTest, TheChainedClipTracks) {
  const fs::path clip = scratch_ / "long";
  const CliResult synth =
      RunCli("synth --concat " + AssetPath("cmu/amc/39/39_03.amc") + " " +
                 AssetPath("cmu/amc/39/39_04.amc") + " --out " + clip.string() +
                 " --cameras 1 --width 160 --height 120" + " --frames 2 --seed 4",
             scratch_);
  ASSERT_EQ(synth.exit_code, 0) << synth.err;
  TrackInputs inputs = TrackInputs::ForClip(LearnTinyModel(), clip);
  inputs.frames = 2;
  const CliResult track = RunCli(inputs.Args(scratch_ / "track"), scratch_);
  EXPECT_EQ(track.exit_code, 0) << track.err;
}

TEST_F(SynthConcatCliTest, RefusesClipsOfTwoSubjectsAndAmbiguousInput) {
  const std::string test_clip = AssetPath("cmu/amc/39/39_01.amc");
  const std::string other = AssetPath("cmu/amc/07/07_01.amc");
  const fs::path out = scratch_ / "out";
  CliResult run = RunCli("synth --concat " + test_clip + " " + other + " --out " + out.string() +
                             " --cameras 1 --width 96 --height 72 --frames 2",
                         scratch_);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find(other + ": not the same skeleton"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(out));

  run = RunCli("synth --concat " + test_clip + " --mocap " + test_clip + " --out " + out.string(),
               scratch_);
  EXPECT_EQ(run.exit_code, 2) << run.err;
  run = RunCli("synth --out " + out.string(), scratch_);
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_NE(run.err.find("--mocap"), std::string::npos) << run.err;
  run = RunCli("synth --mocap " + test_clip + " --min-frames 100 --out " + out.string(), scratch_);
  EXPECT_EQ(run.exit_code, 2) << run.err;  // chaining flags need --concat
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace llctrack::testing
