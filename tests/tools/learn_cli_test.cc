// End-to-end: `llctrack learn` on the bundled CMU clips, and its failure modes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "llctrack/track/tracking_model.h"
#include "tools/cli_fixture.h"

namespace llctrack {
namespace {

namespace fs = std::filesystem;
using testing::AssetPath;
using testing::RunCli;

class LearnCliTest : public testing::CliTest {};

TEST_F(LearnCliTest, WritesModelReportAndLatentPictures) {
  const fs::path model = scratch_ / "model.json";
  const fs::path report = scratch_ / "report.json";
  const testing::CliResult run =
      RunCli("learn --mocap " + AssetPath("cmu/amc/07/07_01.amc") + " " +
                 AssetPath("cmu/amc/07/07_02.amc") + " --validate " +
                 AssetPath("cmu/amc/39/39_01.amc") + " --out " + model.string() + " --report " +
                 report.string() + " --no-gplvm --factors 6 --seed 2",
             scratch_);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.err.find("EM iteration"), std::string::npos) << run.err;  // progress
  // Not a terminal: whole lines, none redrawn in place.
  EXPECT_EQ(run.err.find('\r'), std::string::npos) << run.err;

  std::ifstream in(report);
  const nlohmann::json json = nlohmann::json::parse(in);
  EXPECT_EQ(json["dims"], 28);
  EXPECT_EQ(json["factors"], 6);
  const int frames = json["frames"];
  EXPECT_GT(frames, 100);
  for (const char* part : {"train", "validate"}) {
    for (const char* key : {"recon_rms_deg", "recon_marker_mm", "eq6_recon_marker_mm"}) {
      ASSERT_TRUE(json[part][key].is_number()) << part << "." << key;
      EXPECT_GT(json[part][key].get<double>(), 0.0) << part << "." << key;
    }
  }
  EXPECT_LT(json["train"]["recon_marker_mm"].get<double>(),
            json["validate"]["recon_marker_mm"].get<double>());
  EXPECT_TRUE(std::isfinite(json["loglik_per_frame"].get<double>()));

  // The model carries everything the trackers read.
  const TrackingModel loaded = LoadTrackingModel(model.string(), {});
  EXPECT_EQ(loaded.latent.num_components(), 6);
  EXPECT_EQ(loaded.priors.pose_step_sd.size(), 28);
  // The latent flow: every training frame but the last of each of the two
  // clips (resampled to the tracking rate: one frame per step), moving.
  const LatentFlow& flow = loaded.priors.latent_flow;
  EXPECT_EQ(flow.dims(), loaded.latent.latent_dim());
  EXPECT_EQ(flow.size(), frames - 2);
  EXPECT_GT(flow.steps().colwise().norm().mean(), 0.05);

  // latent.csv: a header and one row per training frame; latent.png: three
  // panels.
  std::ifstream csv(scratch_ / "latent.csv");
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "frame,clip,cluster,g1,g2,g3");
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, frames);
  const cv::Mat plot = cv::imread((scratch_ / "latent.png").string());
  ASSERT_FALSE(plot.empty());
  EXPECT_GT(plot.cols, 2 * plot.rows);
}

TEST_F(LearnCliTest, SameSeedGivesTheSameModel) {
  const std::string clips = AssetPath("cmu/amc/07/07_01.amc");
  for (const char* name : {"a.json", "b.json"}) {
    const testing::CliResult run = RunCli(
        "learn --mocap " + clips + " --out " + (scratch_ / name).string() + " --no-gplvm --seed 5",
        scratch_);
    ASSERT_EQ(run.exit_code, 0) << run.err;
  }
  // The whole file, byte for byte: no timings, no paths of the output.
  EXPECT_EQ(testing::ReadText(scratch_ / "a.json"), testing::ReadText(scratch_ / "b.json"));
}

TEST_F(LearnCliTest, BadInputIsOneLineExitTwoAndNoModel) {
  const fs::path model = scratch_ / "model.json";
  const fs::path truncated = scratch_ / "07_01.amc";
  {
    std::ifstream in(AssetPath("cmu/amc/07/07_01.amc"));
    std::ofstream out(truncated);
    std::string line;
    for (int n = 0; n < 200 && std::getline(in, line); ++n) out << line << '\n';
    out << "lfemur 1.0 nan 3\n";
  }
  fs::copy_file(AssetPath("cmu/amc/07/07.asf"), scratch_ / "07.asf");
  const std::string cases[] = {
      "--mocap " + (scratch_ / "missing.amc").string(),
      "--mocap " + truncated.string(),
      "--mocap " + AssetPath("cmu/amc/07/07_01.amc") + " --factors 0",
  };
  for (const std::string& args : cases) {
    const testing::CliResult run =
        RunCli("learn " + args + " --no-gplvm --out " + model.string(), scratch_);
    EXPECT_EQ(run.exit_code, 2) << args << "\n" << run.err;
    EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
    EXPECT_FALSE(fs::exists(model)) << args;
  }
}

}  // namespace
}  // namespace llctrack
