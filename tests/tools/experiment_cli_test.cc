// End-to-end: `llctrack experiment` on a tiny clip — its reports, a failing
// run recorded while the others go on, and kill-and-resume.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "tools/cli_fixture.h"

namespace llctrack {
namespace {

namespace fs = std::filesystem;
using testing::AssetPath;
using testing::ReadText;
using testing::RunCli;

class ExperimentCliTest : public testing::CliTest {
 protected:
  // Two 39 clips, one camera, 4 frames, at 80x60: 2 x methods runs.
  std::string Args(const fs::path& model, const fs::path& out, const std::string& methods) const {
    return "experiment --model " + model.string() + " --mocap " +
           AssetPath("cmu/amc/39/39_01.amc") + " " + AssetPath("cmu/amc/39/39_02.amc") +
           " --methods " + methods + " --cameras 1 --frames 4 --resolution 80x60 --jobs 2 --out " +
           out.string();
  }
  static nlohmann::json Results(const fs::path& out) {
    return nlohmann::json::parse(ReadText(out / "results.json"));
  }
};

TEST_F(ExperimentCliTest, WritesResultsSummaryAndPlot) {
  const fs::path model = LearnTinyModel();
  const fs::path out = scratch_ / "exp";
  const testing::CliResult run = RunCli(Args(model, out, "mht,pf"), scratch_);
  ASSERT_EQ(run.exit_code, 0) << run.err;

  const nlohmann::json results = Results(out);
  ASSERT_EQ(results["runs"].size(), 4u);
  for (const nlohmann::json& r : results["runs"]) {
    EXPECT_TRUE(r["ok"].get<bool>()) << r.dump();
    EXPECT_EQ(r["frames"], 4);
    EXPECT_GT(r["mean_mm"].get<double>(), 0.0);
    EXPECT_GT(r["fps"].get<double>(), 0.0);
    EXPECT_TRUE(fs::exists(out / "runs" / r["clip"].get<std::string>() /
                           r["camera"].get<std::string>() / r["method"].get<std::string>() /
                           "track" / "markers.csv"));
  }
  for (const char* method : {"mht", "pf"}) {
    EXPECT_EQ(results["summary"][method]["runs"], 2) << method;
    EXPECT_GT(results["summary"][method]["mean_mm"].get<double>(), 0.0) << method;
  }
  EXPECT_NE(ReadText(out / "summary.md").find("| 39_02 | pf |"), std::string::npos);
  const cv::Mat plot = cv::imread((out / "error_vs_frame.png").string());
  EXPECT_FALSE(plot.empty());
}

// The online and paper variants run as methods of their own: each track
// gets its flags (track.json says so), the default method's track does not,
// and results.json records the protocol and command.
TEST_F(ExperimentCliTest, OnlineAndPaperVariantsRunAsMethods) {
  const fs::path model = LearnTinyModel();
  const fs::path out = scratch_ / "exp";
  const testing::CliResult run = RunCli(Args(model, out, "mht,mht-online,mht-paper"), scratch_);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json results = Results(out);
  ASSERT_EQ(results["runs"].size(), 6u);
  for (const nlohmann::json& r : results["runs"]) {
    EXPECT_TRUE(r["ok"].get<bool>()) << r.dump();
    const std::string method = r["method"];
    const nlohmann::json track = nlohmann::json::parse(
        ReadText(out / "runs" / r["clip"].get<std::string>() / r["camera"].get<std::string>() /
                 method / "track" / "track.json"));
    EXPECT_EQ(track["method"], "mht");
    EXPECT_EQ(track.value("online", false), method != "mht") << method;
    EXPECT_EQ(track.value("mht_variant", std::string("ours")),
              method == "mht-paper" ? "paper" : "ours");
  }
  EXPECT_EQ(results["methods"], nlohmann::json({"mht", "mht-online", "mht-paper"}));
  EXPECT_EQ(results["protocol"]["cameras"], 1);
  EXPECT_EQ(results["protocol"]["seed"], 1);
  EXPECT_NE(results["command"].get<std::string>().find("--methods mht,mht-online,mht-paper"),
            std::string::npos);
  EXPECT_TRUE(results["provenance"].contains("commit"));
}

// --track-args reach every run's track: 2 modes of 3 seeds each (the
// track.json of every run lists at most 2 modes, and a measured frame scores
// at most 2 x (3 seeds + the local search's 3 x 8) hypotheses, the
// re-detections replacing modes; 10 x 40 at the defaults); the experiment
// records them, and a resume with other track arguments is refused.
TEST_F(ExperimentCliTest, TrackArgsReachEveryRunsTrack) {
  const fs::path model = LearnTinyModel();
  const fs::path out = scratch_ / "exp";
  const std::string args =
      Args(model, out, "mht") + " --track-args=\"--mht-modes 2 --mht-seeds 3\"";
  const testing::CliResult run = RunCli(args, scratch_);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json results = Results(out);
  ASSERT_EQ(results["runs"].size(), 2u);
  for (const nlohmann::json& r : results["runs"]) {
    const nlohmann::json track = nlohmann::json::parse(ReadText(
        out / "runs" / r["clip"].get<std::string>() / "cam0" / "mht" / "track" / "track.json"));
    ASSERT_EQ(track["frames"].size(), 4u);
    for (const nlohmann::json& frame : track["frames"]) {
      EXPECT_LE(frame["modes"].size(), 2u) << frame.dump();
      if (!frame.value("initial", false)) {
        EXPECT_LE(frame["evaluations"].get<int>(), 2 * (3 + 3 * 8)) << frame.dump();
      }
    }
  }
  EXPECT_NE(ReadText(out / "experiment.json").find("--mht-seeds"), std::string::npos);
  const testing::CliResult other =
      RunCli(Args(model, out, "mht") + " --track-args=\"--mht-modes 3\"", scratch_);
  EXPECT_EQ(other.exit_code, 2) << other.err;
  EXPECT_NE(other.err.find("extra_track_args"), std::string::npos) << other.err;
  // Nor without them (none is other arguments too), and each run records its own.
  const testing::CliResult none = RunCli(Args(model, out, "mht"), scratch_);
  EXPECT_EQ(none.exit_code, 2) << none.err;
  EXPECT_NE(none.err.find("extra_track_args"), std::string::npos) << none.err;
  const nlohmann::json run_identity =
      nlohmann::json::parse(ReadText(out / "runs" / "39_01" / "cam0" / "mht" / "run.json"));
  const std::vector<std::string> words = run_identity.at("track_args");
  EXPECT_NE(std::find(words.begin(), words.end(), "--mht-seeds"), words.end());
}

// Each run's error decomposition is the one `llctrack eval --camera` gives
// for the same files.
TEST_F(ExperimentCliTest, RunsCarryTheErrorDecompositionOfEval) {
  const fs::path model = LearnTinyModel();
  const fs::path out = scratch_ / "exp";
  ASSERT_EQ(RunCli(Args(model, out, "mht"), scratch_).exit_code, 0);
  const nlohmann::json run = Results(out)["runs"][1];
  ASSERT_TRUE(run.contains("decomposition")) << run.dump();
  const fs::path clip = out / "clips" / run["clip"].get<std::string>();
  const fs::path report = scratch_ / "eval.json";
  const testing::CliResult eval =
      RunCli("eval --truth " + (clip / "truth_markers.csv").string() + " --estimate " +
                 (out / "runs" / run["clip"].get<std::string>() / run["camera"].get<std::string>() /
                  "mht" / "track" / "markers.csv")
                     .string() +
                 " --camera " + (clip / run["camera"].get<std::string>() / "camera.yaml").string() +
                 " --report " + report.string(),
             scratch_);
  ASSERT_EQ(eval.exit_code, 0) << eval.err;
  EXPECT_NE(eval.out.find("along the viewing ray"), std::string::npos) << eval.out;
  const nlohmann::json d = nlohmann::json::parse(ReadText(report))["decomposition"];
  for (const char* key : {"pelvis_aligned_mm", "along_ray_bias_mm", "along_ray_mm"}) {
    EXPECT_DOUBLE_EQ(run["decomposition"][key].get<double>(), d[key].get<double>()) << key;
  }
  EXPECT_GT(d["pelvis_aligned_mm"].get<double>(), 0.0);
  EXPECT_NE(ReadText(out / "summary.md").find("| pose mm | depth mm (bias) |"), std::string::npos);
}

// gplvm-pf needs a GPLVM the tiny model lacks: those runs fail with the
// track's own message; the MHT runs are unaffected.
TEST_F(ExperimentCliTest, AFailedRunIsRecordedAndTheRestGoOn) {
  const fs::path model = LearnTinyModel();
  const fs::path out = scratch_ / "exp";
  const testing::CliResult run = RunCli(Args(model, out, "gplvm-pf,mht"), scratch_);
  // The command fails (exit 1), its reports written all the same.
  EXPECT_EQ(run.exit_code, 1) << run.err;
  EXPECT_NE(run.err.find("llctrack: error: experiment: 2 of 4 runs failed"), std::string::npos)
      << run.err;
  const nlohmann::json results = Results(out);
  ASSERT_EQ(results["runs"].size(), 4u);
  for (const nlohmann::json& r : results["runs"]) {
    const bool gplvm = r["method"] == "gplvm-pf";
    EXPECT_EQ(r["ok"].get<bool>(), !gplvm) << r.dump();
    if (gplvm) {
      EXPECT_NE(r["error"].get<std::string>().find("exit code 2"), std::string::npos);
    }
  }
  EXPECT_EQ(results["summary"]["gplvm-pf"]["failed"], 2);
  EXPECT_NE(ReadText(out / "summary.md").find("Failed runs"), std::string::npos);
}

// Killed with SIGTERM once the first run has finished, then rerun: the
// finished runs are kept, the rest are done, and the results equal those of
// an uninterrupted experiment (tracking speed aside).
TEST_F(ExperimentCliTest, ResumesAfterAKillWithoutRedoingFinishedRuns) {
  const fs::path model = LearnTinyModel();
  const fs::path killed = scratch_ / "killed", whole = scratch_ / "whole";
  const std::string args = Args(model, killed, "mht,pf");
  const std::string script =
      "cd " + scratch_.string() + " && (" + testing::CliPath() + " " + args +
      " >/dev/null 2>&1 & pid=$!; "
      "for i in $(seq 600); do [ -n \"$(find killed/runs -name eval.json 2>/dev/null)\" ] && "
      "break; "
      "sleep 0.1; done; kill -TERM $pid; wait $pid; echo $? > killed_status)";
  ASSERT_EQ(std::system(("bash -c '" + script + "'").c_str()), 0);
  EXPECT_NE(ReadText(scratch_ / "killed_status"), "0\n");  // it was stopped, not finished
  EXPECT_FALSE(fs::exists(killed / "results.json"));
  std::vector<fs::path> finished;
  for (const auto& entry : fs::recursive_directory_iterator(killed / "runs")) {
    if (entry.path().filename() == "eval.json") finished.push_back(entry.path());
  }
  ASSERT_FALSE(finished.empty());
  ASSERT_LT(finished.size(), 4u);
  const auto first_time = fs::last_write_time(finished[0]);

  ASSERT_EQ(RunCli(args, scratch_).exit_code, 0);
  EXPECT_EQ(fs::last_write_time(finished[0]), first_time);  // not redone
  ASSERT_EQ(RunCli(Args(model, whole, "mht,pf"), scratch_).exit_code, 0);

  nlohmann::json resumed = Results(killed), uninterrupted = Results(whole);
  for (nlohmann::json* results : {&resumed, &uninterrupted}) {
    for (nlohmann::json& r : (*results)["runs"]) r.erase("fps");
    (*results).erase("summary");
    // The command lines differ in --out only.
    EXPECT_EQ((*results)["command"].get<std::string>().find("llctrack experiment --model"), 0u);
    (*results).erase("command");
  }
  EXPECT_EQ(resumed, uninterrupted);
}

// The children run from the experiment's own copy of the binary
// (.llctrack/bin/llctrack, made before the first child starts): replacing the
// binary the experiment was started from, once the copy is there, changes
// no run. A resume copies the binary it runs from again.
TEST_F(ExperimentCliTest, ChildrenRunFromTheExperimentsCopyOfTheBinary) {
  const fs::path model = LearnTinyModel();
  const fs::path bin = scratch_ / "bin", out = scratch_ / "exp";
  fs::create_directories(bin);
  fs::copy_file(testing::CliPath(), bin / "llctrack");
  // What the started binary's path holds once the copy exists: a program
  // that fails every child started from that path.
  testing::WriteText(bin / "broken", "#!/bin/sh\nexit 3\n");
  fs::permissions(bin / "broken", fs::perms(0755));
  const std::string args = Args(model, out, "mht");
  const std::string script =
      "cd " + scratch_.string() + " && (bin/llctrack " + args +
      " >/dev/null 2>&1 & pid=$!; "
      "for i in $(seq 600); do [ -f exp/.llctrack/bin/llctrack ] && break; sleep 0.05; done; "
      "mv -f bin/broken bin/llctrack; wait $pid; echo $? > status)";
  ASSERT_EQ(std::system(("bash -c '" + script + "'").c_str()), 0);
  EXPECT_EQ(ReadText(scratch_ / "status"), "0\n");
  const fs::path copy = out / ".llctrack" / "bin" / "llctrack";
  ASSERT_TRUE(fs::is_regular_file(copy));
  EXPECT_TRUE(ReadText(copy) == ReadText(testing::CliPath())) << "the copy is not the binary";
  EXPECT_EQ(fs::status(copy).permissions(), fs::perms(0755));
  const nlohmann::json results = Results(out);
  ASSERT_EQ(results["runs"].size(), 2u);
  for (const nlohmann::json& r : results["runs"]) EXPECT_TRUE(r["ok"].get<bool>()) << r.dump();
  EXPECT_EQ(testing::Listing(copy.parent_path()), std::set<std::string>{"llctrack"});

  // Resume after removing a run: the copy is made anew (over a stale one),
  // and the run comes back the same.
  fs::remove_all(out / "runs" / "39_02");
  testing::WriteText(copy, "stale");
  ASSERT_EQ(RunCli(args, scratch_).exit_code, 0);
  EXPECT_TRUE(ReadText(copy) == ReadText(testing::CliPath())) << "the stale copy stayed";
  nlohmann::json resumed = Results(out), first = results;
  for (nlohmann::json* r : {&resumed, &first}) {
    for (nlohmann::json& run : (*r)["runs"]) run.erase("fps");
    r->erase("summary");
    r->erase("command");
  }
  EXPECT_EQ(resumed, first);
}

// --long adds the subject's clips chained into one walk of the given length.
TEST_F(ExperimentCliTest, LongAddsTheChainedWalkOfEachSubject) {
  const fs::path model = LearnTinyModel();
  const fs::path out = scratch_ / "exp";
  const testing::CliResult run = RunCli(Args(model, out, "mht") + " --long 6", scratch_);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json results = Results(out);
  ASSERT_EQ(results["runs"].size(), 3u);
  const nlohmann::json& chained = results["runs"][2];
  EXPECT_EQ(chained["clip"], "long-39");
  EXPECT_TRUE(chained["ok"].get<bool>()) << chained.dump();
  EXPECT_EQ(chained["frames"], 6);
  const std::string manifest = ReadText(out / "clips" / "long-39" / "manifest.json");
  EXPECT_NE(manifest.find("39_02.amc"), std::string::npos);
  // The pooled row is over the two clips only; the long walk has its own.
  const std::string summary = ReadText(out / "summary.md");
  EXPECT_NE(summary.find("| **all clips** | mht | 2 |"), std::string::npos) << summary;
  EXPECT_NE(summary.find("| long-39 | mht | 1 |"), std::string::npos) << summary;
}

TEST_F(ExperimentCliTest, ResumingWithOtherOptionsIsRefused) {
  const fs::path model = LearnTinyModel();
  const fs::path out = scratch_ / "exp";
  ASSERT_EQ(RunCli(Args(model, out, "mht"), scratch_).exit_code, 0);
  const testing::CliResult again = RunCli(Args(model, out, "mht") + " --seed 9", scratch_);
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.err.find("experiment.json"), std::string::npos) << again.err;
  EXPECT_NE(again.err.find("'seed'"), std::string::npos) << again.err;
}

}  // namespace
}  // namespace llctrack
