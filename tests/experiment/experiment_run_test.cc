#include "llctrack/experiment/experiment_run.h"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "llctrack/util/error.h"
#include "llctrack/util/json_io.h"
#include "test_paths.h"

namespace llctrack {
namespace {

namespace fs = std::filesystem;

std::string TempPath(const std::string& name) {
  static const testing::ProcessScratch scratch("llctrack_experiment_run_test");
  return scratch.File(name);
}

// Runs `script` with /bin/sh (dash on Debian: POSIX, no bash extensions) and
// returns its stdout split into lines.
std::vector<std::string> ShellLines(const std::string& script) {
  const std::string file = TempPath("script.sh"), out = TempPath("script.out");
  std::ofstream(file) << script << "\n";
  const int status = std::system(("/bin/sh " + file + " > " + out).c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << script;
  std::ifstream in(out);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// Words a path or argument may hold: spaces, quotes, $, backquotes,
// backslashes, globs, a leading dash, nothing at all.
const std::vector<std::string> kAwkwardWords = {
    "plain/path.amc", "with space", "it's", "\"double\"", "$HOME", "`id`", "back\\slash",
    "*.amc",          "--flag",     "",     "a'b'c",      "~",     "x;y",  "tab\there"};

TEST(ShellQuoteTest, TheShellReadsBackEveryWord) {
  std::string script = "for w in";
  for (const std::string& word : kAwkwardWords) script += " " + ShellQuote(word);
  script += "; do printf '%s\\n' \"$w\"; done";
  EXPECT_EQ(ShellLines(script), kAwkwardWords);
  // Plain words stay readable.
  EXPECT_EQ(ShellQuote("/a/b-c_d.e:f=g,h+i@j%"), "/a/b-c_d.e:f=g,h+i@j%");
  EXPECT_EQ(ShellQuote("it's"), "'it'\\''s'");
}

// A plan line is the experiment-run command with exactly the spec's words.
TEST(PlanLineTest, TheShellRunsTheRunsExactArguments) {
  const std::string echo = TempPath("print args");  // a space in the program's path too
  std::ofstream(echo) << "#!/bin/sh\nfor a in \"$@\"; do printf '%s\\n' \"$a\"; done\n";
  fs::permissions(echo, fs::perms::owner_all);
  ExperimentRunSpec spec;
  spec.experiment = "/data/my exp";
  spec.clip = "39_01";
  spec.camera = "cam0";
  spec.method = "mht";
  spec.track_args = kAwkwardWords;
  spec.executable = echo;
  std::vector<std::string> expected = {"experiment-run", "--out",          "/data/my exp",
                                       "--run",          "39_01/cam0/mht", "--"};
  expected.insert(expected.end(), kAwkwardWords.begin(), kAwkwardWords.end());
  EXPECT_EQ(ShellLines(PlanLine(spec)), expected);
  EXPECT_EQ(PlanLine(spec).find('\n'), std::string::npos);
}

TEST(PlanLineTest, RefusesAWordWithALineBreak) {
  ExperimentRunSpec spec;
  spec.experiment = "/data/exp";
  spec.clip = "39_01";
  spec.camera = "cam0";
  spec.method = "mht";
  spec.executable = "/bin/llctrack";
  spec.track_args = {"--model", "/data/two\nlines.json"};
  try {
    PlanLine(spec);
    FAIL() << "no error";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("line break"), std::string::npos) << error.what();
  }
  spec.track_args = {};
  spec.experiment = "/data/e\rxp";
  EXPECT_THROW(PlanLine(spec), Error);
}

// A finished run resumes with the track arguments it ran with (run.json; a
// file named relative to the working folder or absolute is the same file);
// with others it stops with one line naming run.json and both values. A
// run folder without run.json (an older llctrack's) resumes as it is.
TEST(ReadFinishedRunTest, ResumesOnlyWithTheTrackArgumentsItRanWith) {
  ExperimentRunSpec spec;
  spec.experiment = TempPath("resumed");
  spec.clip = "39_01";
  spec.camera = "cam0";
  spec.method = "mht";
  spec.track_args = {"--video", "clips/v.mp4", "--mht-modes", "5"};
  fs::create_directories(spec.RunDir());
  ExperimentRun record;
  record.clip = spec.clip;
  record.camera = spec.camera;
  record.method = spec.method;
  record.ok = true;
  record.frames = 2;
  record.mean_mm = 1.5;
  record.per_frame_mm = {1.0, 2.0};
  WriteJsonFile((spec.RunDir() / "eval.json").string(), record.ToJson());
  ExperimentRun run;
  ASSERT_TRUE(ReadFinishedRun(spec, &run));  // no run.json
  EXPECT_EQ(run.mean_mm, 1.5);
  const std::string video = (fs::current_path() / "clips" / "v.mp4").string();
  const std::string identity = (spec.RunDir() / kRunIdentityFile).string();
  WriteJsonFile(identity, {{"track_args", {"--video", video, "--mht-modes", "5"}}});
  run = ExperimentRun();
  ASSERT_TRUE(ReadFinishedRun(spec, &run));
  EXPECT_TRUE(run.resumed);
  EXPECT_EQ(run.frames, 2);
  ExperimentRunSpec absolute = spec;
  absolute.track_args[1] = video;
  EXPECT_TRUE(ReadFinishedRun(absolute, &run));
  for (const std::vector<std::string>& other :
       {std::vector<std::string>{"--video", "clips/v.mp4", "--mht-modes", "10"},
        std::vector<std::string>{"--video", "clips/v.mp4"},
        std::vector<std::string>{"--video", "clips/w.mp4", "--mht-modes", "5"}}) {
    ExperimentRunSpec changed = spec;
    changed.track_args = other;
    try {
      ReadFinishedRun(changed, &run);
      FAIL() << "resumed with other track arguments";
    } catch (const Error& error) {
      const std::string what = error.what();
      EXPECT_NE(what.find(identity), std::string::npos) << what;
      EXPECT_NE(what.find("'track_args'"), std::string::npos) << what;
      EXPECT_NE(what.find("\"5\""), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  }
}

}  // namespace
}  // namespace llctrack
