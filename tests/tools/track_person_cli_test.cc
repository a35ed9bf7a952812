// End-to-end: `llctrack track` told whom to track and where to start:
// --boxes/--person (a PETS box file) starts at the person's first box, keeps
// the video's frame numbers in every output and writes the per-frame view
// keys and --write-masks; bad person flags are one-line errors (exit 2).
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_fixture.h"
#include "llctrack/eval/marker_table.h"
#include "llctrack/track/hypothesis_cost.h"
#include "llctrack/track/person_follower.h"

namespace llctrack::testing {
namespace {

constexpr int kFrames = 5;

class TrackPersonCli : public CliTest {
 protected:
  // A PETS box file: person 3 from frame 2 on, person 4 in frame 0 only.
  fs::path WriteBoxes() {
    const fs::path path = scratch_ / "boxes.xml";
    std::ofstream xml(path);
    xml << "<?xml version=\"1.0\"?>\n<dataset>\n";
    xml << "<frame number=\"0\"><objectlist><object id=\"4\"><box h=\"40\" w=\"20\" xc=\"30\" "
           "yc=\"60\"/></object></objectlist></frame>\n";
    for (int f = 2; f < kFrames; ++f) {
      xml << "<frame number=\"" << f
          << "\"><objectlist><object id=\"3\"><box h=\"100\" w=\"140\" xc=\"80\" "
             "yc=\"60\"/></object></objectlist></frame>\n";
    }
    xml << "</dataset>\n";
    return path;
  }

  CliResult Track(const std::string& extra, const fs::path& out, int frames = 2) {
    if (model_.empty()) {
      model_ = LearnTinyModel();
      clip_ = SynthTinyClip(kFrames);
    }
    TrackInputs inputs = TrackInputs::ForClip(model_, clip_);
    inputs.frames = frames;
    inputs.extra = "--no-heading-guide " + extra;
    return RunCli(inputs.Args(out), scratch_);
  }

  fs::path model_, clip_;
};

TEST_F(TrackPersonCli, BoxesStartAtThePersonsFirstBoxAndKeepTheVideosFrameNumbers) {
  const fs::path out = scratch_ / "person3", masks = scratch_ / "masks";
  const CliResult run = Track(
      "--boxes " + WriteBoxes().string() + " --person 3 --write-masks " + masks.string(), out);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const MarkerTable markers = ReadMarkerCsv((out / "markers.csv").string());
  EXPECT_EQ(markers.frames, (std::vector<int>{2, 3}));
  const nlohmann::json track = nlohmann::json::parse(ReadText(out / "track.json"));
  EXPECT_EQ(track["start_frame"], 2);
  ASSERT_TRUE(track.contains("person_region"));
  // The follower's and the person-box term's options, as run.
  EXPECT_EQ(track["person_follower"]["max_shift"], PersonFollowerOptions().max_shift);
  EXPECT_EQ(track["person_follower"]["colour_model"], PersonFollowerOptions().colour_model);
  EXPECT_EQ(track["person_box_term"]["weight"], PersonBoxTermOptions().weight);
  EXPECT_EQ(track["person_box_term"]["half_width"], PersonBoxTermOptions().half_width);
  ASSERT_EQ(track["frames"].size(), 2u);
  for (int f = 0; f < 2; ++f) {
    const nlohmann::json& frame = track["frames"][f];
    EXPECT_EQ(frame["frame"], 2 + f);
    EXPECT_TRUE(frame["person_present"].get<bool>()) << f;
    EXPECT_EQ(frame["pelvis_px"].size(), 2u) << f;
    EXPECT_EQ(frame["person_box_px"].size(), 4u) << f;
    EXPECT_TRUE(frame.contains("person_found")) << f;
    EXPECT_GT(frame["silhouette_iou"].get<double>(), 0.0) << f;
    EXPECT_TRUE(fs::exists(masks / ("00000" + std::to_string(2 + f) + ".png"))) << f;
  }
  // The first region is the box (10..150 x 10..110) grown by 0.1 x its height.
  EXPECT_EQ(track["frames"][0]["person_region_px"], (std::vector<int>{0, 0, 160, 120}));
  // and the first followed box is the start box itself.
  EXPECT_EQ(track["frames"][0]["person_box_px"], (std::vector<double>{10, 10, 140, 100}));
  EXPECT_TRUE(track["frames"][0]["person_found"].get<bool>());
  EXPECT_FALSE(fs::exists(masks / "000001.png"));
}

TEST_F(TrackPersonCli, BadPersonFlagsAreOneLineErrors) {
  const std::string boxes = WriteBoxes().string();
  const struct {
    std::string flags, message;
  } cases[] = {
      {"--person-box 1,2,3", "--person-box"},
      {"--person-box 1,2,3,0", "--person-box"},
      {"--person-box 1,2,x,4", "--person-box"},
      {"--boxes " + boxes, "--person"},
      {"--boxes " + boxes + " --person 9", "person 9 has no box"},
      {"--boxes " + boxes + " --person 3 --start-frame 1", "has no box in frame 1"},
      {"--boxes " + boxes + " --person 3 --person-box 1,2,3,4", "exclude each other"},
      {"--start-frame 40", "--start-frame 40"},
      {"--person-box-weight 1", "needs a person box"},
  };
  for (const auto& c : cases) {
    const CliResult run = Track(c.flags, scratch_ / "bad");
    EXPECT_EQ(run.exit_code, 2) << c.flags << ": " << run.err;
    EXPECT_NE(run.err.find(c.message), std::string::npos) << c.flags << ": " << run.err;
  }
}

}  // namespace
}  // namespace llctrack::testing
