// End-to-end: `llctrack likelihood-compare` on a clip of the test subject
// rendered by `llctrack synth` (a mesh person, not the cylinder model, and
// silhouettes from background subtraction), and its failure modes.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "cli_fixture.h"

namespace llctrack::testing {
namespace {

class LikelihoodCompareCli : public CliTest {
 protected:
  // One camera at 320x240, 12 frames of 39_05 (a clip the unit tests do not use).
  fs::path SynthClip() {
    const fs::path clip = scratch_ / "clip";
    const CliResult run =
        RunCli("synth --mocap " + AssetPath("cmu/amc/39/39_05.amc") + " --out " + clip.string() +
                   " --cameras 1 --width 320 --height 240 --frames 12 --seed 5",
               scratch_);
    EXPECT_EQ(run.exit_code, 0) << run.err;
    return clip;
  }
};

TEST_F(LikelihoodCompareCli, TruthWinsAndThePathsAgreeOnASynthClip) {
  const fs::path clip = SynthClip();
  const fs::path report = scratch_ / "out" / "R.json";
  fs::create_directories(report.parent_path());
  const CliResult run =
      RunCli("likelihood-compare --clip " + clip.string() +
                 " --camera cam0 --frames 3 --samples-per-level 8 --report " + report.string(),
             scratch_);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json json = nlohmann::json::parse(ReadText(report));
  for (const char* key : {"pearson", "spearman", "raster_hyp_per_s", "analytic_hyp_per_s",
                          "true_pose_rank_raster", "true_pose_rank_analytic", "resolution"}) {
    EXPECT_TRUE(json.contains(key)) << key;
  }
  EXPECT_EQ(json["resolution"], nlohmann::json::array({160, 120}));
  EXPECT_EQ(json["num_frames"], 3);
  EXPECT_EQ(json["num_hypotheses"], 3 * (1 + 10 * 8));  // 10 default levels
  // The acceptance thresholds.
  EXPECT_GE(json["spearman"].get<double>(), 0.9);
  EXPECT_GE(json["true_pose_rank_raster"].get<double>(), 0.95);
  EXPECT_GE(json["true_pose_rank_analytic"].get<double>(), 0.95);
  EXPECT_GT(json["raster_hyp_per_s"].get<double>(), 0.0);
  EXPECT_GT(json["analytic_hyp_per_s"].get<double>(), 0.0);
  // Costs grow with the perturbation: the largest joint-angle level (24 deg)
  // costs more than the smallest (3 deg), both ways.
  const nlohmann::json& levels = json["levels"];
  ASSERT_EQ(levels.size(), 10u);
  EXPECT_GT(levels[3]["mean_cost_raster"].get<double>(), levels[0]["mean_cost_raster"]);
  EXPECT_GT(levels[3]["mean_cost_analytic"].get<double>(), levels[0]["mean_cost_analytic"]);
  const cv::Mat plot = cv::imread((report.parent_path() / "cost_vs_perturbation.png").string());
  EXPECT_FALSE(plot.empty());
}

TEST_F(LikelihoodCompareCli, BadArgumentsAreOneLineErrors) {
  const fs::path clip = SynthClip();
  const std::string base =
      "likelihood-compare --clip " + clip.string() + " --report " + (scratch_ / "R.json").string();
  CliResult run = RunCli(base + " --camera cam9", scratch_);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("no camera 'cam9' (the clip has: cam0)"), std::string::npos) << run.err;
  run = RunCli(base + " --camera cam0 --resolution 160x160", scratch_);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("aspect"), std::string::npos) << run.err;
  run = RunCli(base + " --camera cam0 --resolution big", scratch_);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("--resolution"), std::string::npos) << run.err;
  run = RunCli("likelihood-compare --clip " + (scratch_ / "missing").string() + " --camera cam0",
               scratch_);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("manifest.json"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(scratch_ / "R.json"));
}

}  // namespace
}  // namespace llctrack::testing
