// End-to-end: `llctrack synth` on a small clip, and its failure modes.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>
#include <string>

#include "test_paths.h"

namespace {

namespace fs = std::filesystem;
using llctrack::testing::AssetPath;
using llctrack::testing::CliPath;

struct CliResult {
  int exit_code = -1;
  std::string err;
};

// Runs the CLI with `args` (shell-quoted by the caller), capturing stderr.
CliResult RunCli(const std::string& args, const fs::path& scratch) {
  const fs::path err_file = scratch / "stderr.txt";
  const std::string command = CliPath() + " " + args + " >/dev/null 2>" + err_file.string();
  const int status = std::system(command.c_str());
  CliResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(err_file);
  std::stringstream text;
  text << in.rdbuf();
  result.err = text.str();
  return result;
}

class SynthCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    scratch_ = fs::temp_directory_path() / ("llctrack_synth_cli_" + std::to_string(::getpid()));
    fs::remove_all(scratch_);
    fs::create_directories(scratch_);
  }
  void TearDown() override { fs::remove_all(scratch_); }
  fs::path scratch_;
};

TEST_F(SynthCliTest, RendersASmallClip) {
  const fs::path out = scratch_ / "clip";
  const CliResult run =
      RunCli("synth --mocap " + AssetPath("cmu/amc/39/39_01.amc") + " --out " + out.string() +
                 " --cameras 2 --width 160 --height 120 --frames 5 --seed 3 --shadow",
             scratch_);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.err.find("frame 5/5\n"), std::string::npos) << run.err;  // progress, last frame
  EXPECT_EQ(run.err.find('\r'), std::string::npos) << run.err;  // not a terminal: whole lines
  for (const char* file :
       {"manifest.json", "truth_markers.csv", "truth_pose.csv", "poses.bvh", "subject.json",
        "init.json", "cam0/camera.yaml", "cam0/background.png", "cam1/camera.yaml"})
    EXPECT_TRUE(fs::exists(out / file)) << file;
  std::ifstream manifest_file(out / "manifest.json");
  const nlohmann::json manifest = nlohmann::json::parse(manifest_file);
  ASSERT_EQ(manifest["cameras"].size(), 2u);
  EXPECT_EQ(manifest["render"]["shadow"], true);
  cv::VideoCapture video((out / manifest["cameras"][1]["video"].get<std::string>()).string());
  ASSERT_TRUE(video.isOpened());
  int frames = 0;
  for (cv::Mat frame; video.read(frame);) ++frames;
  EXPECT_EQ(frames, 5);
}

TEST_F(SynthCliTest, GivenCamerasAreNamedByTheirFile) {
  const fs::path first = scratch_ / "first";
  ASSERT_EQ(RunCli("synth --mocap " + AssetPath("cmu/bvh/39_07.bvh") + " --out " + first.string() +
                       " --cameras 1 --width 96 --height 72 --frames 2",
                   scratch_)
                .exit_code,
            0);
  fs::copy_file(first / "cam0/camera.yaml", scratch_ / "left.yaml");
  const fs::path second = scratch_ / "second";
  const CliResult run =
      RunCli("synth --mocap " + AssetPath("cmu/bvh/39_07.bvh") + " --out " + second.string() +
                 " --camera " + (scratch_ / "left.yaml").string() + " --frames 2",
             scratch_);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_TRUE(fs::exists(second / "left/camera.yaml"));
  EXPECT_FALSE(fs::exists(second / "cam0"));
}

TEST_F(SynthCliTest, MalformedInputIsOneLineAndExitTwoWithoutOutput) {
  const fs::path bvh = scratch_ / "broken.bvh";
  std::ofstream(bvh) << "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 zero\n";
  const fs::path amc_dir = scratch_ / "amc";
  fs::create_directories(amc_dir);
  fs::copy_file(AssetPath("cmu/amc/39/39.asf"), amc_dir / "39.asf");
  std::ofstream(amc_dir / "39_01.amc") << ":FULLY-SPECIFIED\n:DEGREES\n1\nroot 1 2 3\nlfemur x\n";
  for (const fs::path& input :
       {bvh, amc_dir / "39_01.amc", scratch_ / "missing.amc", scratch_ / "clip.txt"}) {
    const fs::path out = scratch_ / "out";
    const CliResult run =
        RunCli("synth --mocap " + input.string() + " --out " + out.string(), scratch_);
    EXPECT_EQ(run.exit_code, 2) << input;
    EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
    EXPECT_NE(run.err.find(input.filename().string()), std::string::npos) << run.err;
    EXPECT_FALSE(fs::exists(out)) << input;
  }
  // The scratch folder holds only what the test made: no staging leftovers.
  for (const auto& entry : fs::directory_iterator(scratch_))
    EXPECT_EQ(entry.path().filename().string().find(".out"), std::string::npos) << entry.path();
}

}  // namespace
