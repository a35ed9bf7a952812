// Shared by the CLI end-to-end tests (errors_cli_test.cc,
// determinism_cli_test.cc): running the real `llctrack` binary, and a tiny
// learned model plus a tiny synthetic clip to feed it.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include "test_paths.h"

namespace llctrack::testing {

namespace fs = std::filesystem;

struct CliResult {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

inline std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

inline void WriteText(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// Runs `llctrack <args>` (arguments shell-quoted by the caller) with stdout
// and stderr captured through files in `scratch`.
inline CliResult RunCli(const std::string& args, const fs::path& scratch) {
  const fs::path out_file = scratch / ".cli_stdout", err_file = scratch / ".cli_stderr";
  const std::string command =
      CliPath() + " " + args + " >" + out_file.string() + " 2>" + err_file.string();
  const int status = std::system(command.c_str());
  CliResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.out = ReadText(out_file);
  result.err = ReadText(err_file);
  fs::remove(out_file);
  fs::remove(err_file);
  return result;
}

// Names in `folder` (not recursive), to check a failed run left nothing.
inline std::set<std::string> Listing(const fs::path& folder) {
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(folder)) names.insert(entry.path().filename());
  return names;
}

// What a user error must look like: one line "llctrack: error: ..." that
// names `file` (its file name, at least), and exit code 2.
inline void ExpectOneLineError(const CliResult& run, const fs::path& file,
                               const std::string& problem) {
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
  EXPECT_EQ(run.err.rfind("llctrack: error: ", 0), 0u) << run.err;
  EXPECT_NE(run.err.find(file.filename().string()), std::string::npos) << run.err;
  EXPECT_NE(run.err.find(problem), std::string::npos)
      << "expected '" << problem << "' in " << run.err;
}

// Every file under `folder` (recursive) with its contents, to check that a
// failed run changed no input and left nothing behind.
inline std::map<std::string, std::string> Snapshot(const fs::path& folder) {
  std::map<std::string, std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(folder)) {
    const std::string name = fs::relative(entry.path(), folder).string();
    files[name] = entry.is_regular_file() ? ReadText(entry.path()) : std::string("<folder>");
  }
  return files;
}

// A per-process scratch folder, removed afterwards (ctest -j2 runs tests of
// one binary in parallel processes).
class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    scratch_ =
        fs::temp_directory_path() / ("llctrack_cli_" + test + "_" + std::to_string(::getpid()));
    fs::remove_all(scratch_);
    fs::create_directories(scratch_);
  }
  void TearDown() override { fs::remove_all(scratch_); }

  // A model learned by `llctrack learn` from one training clip of subject
  // 07 (2 factors, few EM iterations, no GPLVM: about half a second).
  fs::path LearnTinyModel() {
    const fs::path model = scratch_ / "model" / "model.json";
    fs::create_directories(model.parent_path());
    const CliResult run = RunCli("learn --mocap " + AssetPath("cmu/amc/07/07_01.amc") + " --out " +
                                     model.string() + " --factors 2 --em-iterations 20 --no-gplvm",
                                 scratch_);
    EXPECT_EQ(run.exit_code, 0) << run.err;
    return model;
  }

  // A clip of the test subject 39 rendered by `llctrack synth`: one camera,
  // 160 x 120, `frames` frames.
  fs::path SynthTinyClip(int frames = 3, const std::string& name = "clip") {
    const fs::path clip = scratch_ / name;
    const CliResult run =
        RunCli("synth --mocap " + AssetPath("cmu/amc/39/39_01.amc") + " --out " + clip.string() +
                   " --cameras 1 --width 160 --height 120 --frames " + std::to_string(frames) +
                   " --seed 5",
               scratch_);
    EXPECT_EQ(run.exit_code, 0) << run.err;
    return clip;
  }

  fs::path scratch_;
};

// `llctrack track`'s inputs; each test replaces the one it breaks.
struct TrackInputs {
  fs::path model, video, camera, subject, init, background, skeleton;
  int frames = 3;
  int threads = 1;
  std::string resolution = "80x60";
  std::string extra;  // further flags

  // From a clip written by SynthTinyClip and a model from LearnTinyModel.
  static TrackInputs ForClip(const fs::path& model, const fs::path& clip) {
    TrackInputs inputs;
    inputs.model = model;
    inputs.video = clip / "cam0" / "video.mp4";
    inputs.camera = clip / "cam0" / "camera.yaml";
    inputs.subject = clip / "subject.json";
    inputs.init = clip / "init.json";
    inputs.background = clip / "cam0" / "background.png";
    return inputs;
  }

  std::string Args(const fs::path& out) const {
    std::string args =
        "track --model " + model.string() + " --video " + video.string() + " --camera " +
        camera.string() + (subject.empty() ? "" : " --subject " + subject.string()) + " --init " +
        init.string() + " --frames " + std::to_string(frames) + " --threads " +
        std::to_string(threads) + " --resolution " + resolution + " --out " + out.string();
    if (!background.empty()) args += " --background " + background.string();
    if (!skeleton.empty()) args += " --skeleton " + skeleton.string();
    return args + " " + extra;
  }
};

}  // namespace llctrack::testing
