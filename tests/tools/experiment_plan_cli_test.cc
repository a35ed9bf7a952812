// End-to-end: `llctrack experiment --plan` on a tiny clip, its lines run by
// GNU parallel (and one by scripts/slurm_plan.sh as a Slurm array task), then
// collected by `llctrack experiment`: the same results.json as a plain
// experiment of the same options, timings aside.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tools/cli_fixture.h"

namespace llctrack {
namespace {

namespace fs = std::filesystem;
using testing::AssetPath;
using testing::ReadText;
using testing::RunCli;

// The timing keys of results.json (tracking speed), removed before comparing.
void EraseTimings(nlohmann::json* json) {
  if (json->is_object()) {
    json->erase("fps");
    for (auto& [key, value] : json->items()) EraseTimings(&value);
  } else if (json->is_array()) {
    for (nlohmann::json& value : *json) EraseTimings(&value);
  }
}

std::vector<std::string> Lines(const fs::path& file) {
  std::vector<std::string> lines;
  std::istringstream in(ReadText(file));
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// Hidden entries (staging folders, locks) anywhere under `folder`.
std::vector<std::string> HiddenEntries(const fs::path& folder) {
  std::vector<std::string> hidden;
  for (const auto& entry : fs::recursive_directory_iterator(folder)) {
    const std::string name = entry.path().filename().string();
    if (name[0] == '.' && name.rfind(".llctrack-", 0) != 0) hidden.push_back(entry.path());
  }
  return hidden;
}

class ExperimentPlanCliTest : public testing::CliTest {
 protected:
  // One clip of 39, one camera, 4 frames at 80x60, mht and pf: 2 runs.
  std::string Args(const fs::path& out) const {
    return "experiment --model " + model_.string() + " --mocap " +
           AssetPath("cmu/amc/39/39_01.amc") +
           " --methods mht,pf --cameras 1 --frames 4 --resolution 80x60 --jobs 2 --out " +
           out.string();
  }
  // Runs `script` with bash in the scratch folder; its exit status.
  int Bash(const std::string& script) const {
    const fs::path file = scratch_ / "script.sh";
    testing::WriteText(file, "cd " + scratch_.string() + " || exit 99\n" + script + "\n");
    const int status = std::system(("bash " + file.string()).c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  // results.json of `out` without its timing keys, as text.
  static std::string ResultsWithoutTimings(const fs::path& out) {
    nlohmann::json results = nlohmann::json::parse(ReadText(out / "results.json"));
    EraseTimings(&results);
    // The command lines differ in --out only.
    EXPECT_EQ(results.value("command", std::string()).find("llctrack experiment --model"), 0u);
    results.erase("command");
    return results.dump(1);
  }
  // The plain experiment of the same options, in its own folder.
  std::string PlainResults() const {
    const fs::path plain = scratch_ / "plain";
    const testing::CliResult run = RunCli(Args(plain), scratch_);
    EXPECT_EQ(run.exit_code, 0) << run.err;
    return ResultsWithoutTimings(plain);
  }
  fs::path RunDir(const fs::path& out, const std::string& method) const {
    return out / "runs" / "39_01" / "cam0" / method;
  }

  void SetUp() override {
    testing::CliTest::SetUp();
    model_ = LearnTinyModel();
  }
  fs::path model_;
};

TEST_F(ExperimentPlanCliTest, PlanRunByGnuParallelGivesThePlainExperimentsResults) {
  ASSERT_EQ(std::system("parallel --version >/dev/null 2>&1"), 0)
      << "GNU parallel is missing (Debian package parallel; scripts/bootstrap.sh installs it)";
  const fs::path out = scratch_ / "planned", plan = scratch_ / "plan.txt";
  const testing::CliResult planned = RunCli(Args(out) + " --plan " + plan.string(), scratch_);
  ASSERT_EQ(planned.exit_code, 0) << planned.err;
  EXPECT_NE(planned.out.find("2 of 2 runs to do (0 finished)"), std::string::npos) << planned.out;
  // Everything up to the runs is done; no run is.
  EXPECT_TRUE(fs::exists(out / "clips" / "39_01" / "cam0" / "video.mp4"));
  EXPECT_FALSE(fs::exists(out / "runs"));
  EXPECT_FALSE(fs::exists(out / "results.json"));
  const std::vector<std::string> lines = Lines(plan);
  ASSERT_EQ(lines.size(), 2u);
  for (const std::string& line : lines) {
    EXPECT_EQ(line.rfind(testing::CliPath() + " experiment-run --out " + out.string(), 0), 0u)
        << line;
  }

  // From another folder, as a remote machine would run them.
  ASSERT_EQ(Bash("cd / && parallel --will-cite -j 2 --halt now,fail=1 < " + plan.string()), 0);
  for (const char* method : {"mht", "pf"}) {
    EXPECT_TRUE(fs::exists(RunDir(out, method) / "eval.json")) << method;
    EXPECT_TRUE(fs::exists(RunDir(out, method) / "track" / "markers.csv")) << method;
  }
  EXPECT_EQ(HiddenEntries(out / "runs"), std::vector<std::string>{});
  const auto finished_at = fs::last_write_time(RunDir(out, "mht") / "eval.json");

  // Collecting re-runs nothing.
  const testing::CliResult collected = RunCli(Args(out), scratch_);
  ASSERT_EQ(collected.exit_code, 0) << collected.err;
  EXPECT_EQ(collected.err.find("experiment: track "), std::string::npos) << collected.err;
  EXPECT_EQ(fs::last_write_time(RunDir(out, "mht") / "eval.json"), finished_at);

  const std::string plain = PlainResults();
  EXPECT_EQ(ResultsWithoutTimings(out), plain);
  for (const char* method : {"mht", "pf"}) {
    EXPECT_EQ(ReadText(RunDir(out, method) / "track" / "markers.csv"),
              ReadText(RunDir(scratch_ / "plain", method) / "track" / "markers.csv"))
        << method;
  }
}

// One line run (by the Slurm array script, as task 1), the plan rewritten
// with the other only, and the experiment collects the first and runs the
// second itself.
TEST_F(ExperimentPlanCliTest, APartlyRunPlanResumes) {
  const fs::path out = scratch_ / "planned", plan = scratch_ / "plan.txt";
  ASSERT_EQ(RunCli(Args(out) + " --plan " + plan.string(), scratch_).exit_code, 0);
  const std::vector<std::string> lines = Lines(plan);
  ASSERT_EQ(lines.size(), 2u);
  ASSERT_EQ(Bash("SLURM_ARRAY_TASK_ID=1 SLURM_CPUS_PER_TASK=2 bash " +
                 testing::SourcePath("scripts/slurm_plan.sh") + " " + plan.string()),
            0);
  EXPECT_TRUE(fs::exists(RunDir(out, "mht") / "eval.json"));
  EXPECT_FALSE(fs::exists(RunDir(out, "pf")));
  const auto finished_at = fs::last_write_time(RunDir(out, "mht") / "eval.json");
  // The task past the plan's end is an error, not a silent success.
  EXPECT_EQ(Bash("SLURM_ARRAY_TASK_ID=3 bash " + testing::SourcePath("scripts/slurm_plan.sh") +
                 " " + plan.string() + " 2>/dev/null"),
            2);

  const testing::CliResult replanned = RunCli(Args(out) + " --plan " + plan.string(), scratch_);
  ASSERT_EQ(replanned.exit_code, 0) << replanned.err;
  EXPECT_NE(replanned.out.find("1 of 2 runs to do (1 finished)"), std::string::npos)
      << replanned.out;
  EXPECT_EQ(Lines(plan), std::vector<std::string>{lines[1]});

  const testing::CliResult collected = RunCli(Args(out), scratch_);
  ASSERT_EQ(collected.exit_code, 0) << collected.err;
  EXPECT_NE(collected.err.find("experiment: track 39_01/cam0/pf"), std::string::npos)
      << collected.err;
  EXPECT_EQ(collected.err.find("experiment: track 39_01/cam0/mht"), std::string::npos)
      << collected.err;
  EXPECT_EQ(fs::last_write_time(RunDir(out, "mht") / "eval.json"), finished_at);
  EXPECT_EQ(ResultsWithoutTimings(out), PlainResults());
  // A line of a finished run does nothing.
  ASSERT_EQ(Bash(lines[0] + " > line.out"), 0);
  EXPECT_NE(ReadText(scratch_ / "line.out").find("(finished before)"), std::string::npos);
  EXPECT_EQ(fs::last_write_time(RunDir(out, "mht") / "eval.json"), finished_at);
}

// --cross-subject: the plan learns each fold's model, then lists the runs of
// every fold; the collected results.json is the plain protocol's (its command
// line, which names the folder, and the timings aside).
TEST_F(ExperimentPlanCliTest, CrossSubjectPlanGivesThePlainProtocolsResults) {
  const std::string args =
      "experiment --cross-subject --known-body --mocap " + AssetPath("cmu/amc/39/39_01.amc") + " " +
      AssetPath("cmu/amc/07/07_01.amc") +
      " --methods mht,pf --cameras 1 --frames 3 --seeds 1 --resolution 80x60 --jobs 2"
      " --learn-args=\"--factors 2 --em-iterations 20\" --out ";
  const fs::path out = scratch_ / "planned", plan = scratch_ / "plan.txt";
  const testing::CliResult planned =
      RunCli(args + out.string() + " --plan " + plan.string(), scratch_);
  ASSERT_EQ(planned.exit_code, 0) << planned.err;
  EXPECT_TRUE(fs::exists(out / "folds" / "07" / "model.json"));
  EXPECT_TRUE(fs::exists(out / "folds" / "39" / "model.json"));
  ASSERT_EQ(Lines(plan).size(), 4u);  // 2 folds x 1 clip x 1 camera x 2 methods
  EXPECT_NE(Lines(plan)[0].find(" --out " + (out / "folds" / "07" / "seed1").string() + " "),
            std::string::npos);
  ASSERT_EQ(Bash("cd / && parallel --will-cite -j 2 --halt now,fail=1 < " + plan.string()), 0);

  const testing::CliResult collected = RunCli(args + out.string(), scratch_);
  ASSERT_EQ(collected.exit_code, 0) << collected.err;
  EXPECT_EQ(collected.err.find("experiment: track "), std::string::npos) << collected.err;
  EXPECT_EQ(collected.err.find("experiment: learn "), std::string::npos) << collected.err;
  const fs::path plain = scratch_ / "plain";
  ASSERT_EQ(RunCli(args + plain.string(), scratch_).exit_code, 0);
  auto results = [](const fs::path& folder) {
    nlohmann::json json = nlohmann::json::parse(ReadText(folder / "results.json"));
    json.erase("command");
    EraseTimings(&json);
    return json.dump(1);
  };
  EXPECT_EQ(results(out), results(plain));
}

// experiment-run refuses a folder that is no experiment's, a malformed
// --run, track arguments that override the run's own and a LLCTRACK_THREADS
// out of range; the plan refuses
// to overwrite an input.
TEST_F(ExperimentPlanCliTest, RefusesBadRunsAndAPlanOverAnInput) {
  const fs::path out = scratch_ / "planned", plan = scratch_ / "plan.txt";
  testing::ExpectOneLineError(
      RunCli("experiment-run --out " + scratch_.string() + " --run 39_01/cam0/mht -- --method mht",
             scratch_),
      scratch_, "not an experiment folder");
  testing::ExpectOneLineError(RunCli(Args(out) + " --plan " + model_.string(), scratch_), model_,
                              "--plan");
  EXPECT_FALSE(fs::exists(out));
  ASSERT_EQ(RunCli(Args(out) + " --plan " + plan.string(), scratch_).exit_code, 0);
  const std::string base = "experiment-run --out " + out.string() + " --run ";
  testing::ExpectOneLineError(RunCli(base + "39_01/mht -- --method mht", scratch_), "--run",
                              "expected <clip>/<camera>/<method>");
  testing::ExpectOneLineError(RunCli(base + "39_01/cam7/mht -- --method mht", scratch_),
                              fs::path("camera.yaml"), "names no camera");
  testing::ExpectOneLineError(
      RunCli(base + "39_01/cam0/mht -- --method mht --out " + (scratch_ / "x").string(), scratch_),
      "--out", "the track arguments give --out");
  testing::ExpectOneLineError(RunCli(base + "39_01/cam0/mht -- --method pf", scratch_), "--method",
                              "--method is not the run's 'mht'");
  // The threads come from the environment of the machine that runs a line.
  ::setenv("LLCTRACK_THREADS", "0", 1);
  const testing::CliResult no_threads = RunCli(base + "39_01/cam0/mht -- --method mht", scratch_);
  ::unsetenv("LLCTRACK_THREADS");
  testing::ExpectOneLineError(no_threads, "--threads", "--threads");
  EXPECT_FALSE(fs::exists(out / "runs"));
}

}  // namespace
}  // namespace llctrack
