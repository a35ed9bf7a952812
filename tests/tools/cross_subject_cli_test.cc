// End-to-end: `llctrack experiment --cross-subject` on two persons, one tiny
// clip each: one fold per person, a model learned without that person,
// pooled reports, and resuming.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "llctrack/experiment/cross_subject.h"
#include "tools/cli_fixture.h"

namespace llctrack {
namespace {

namespace fs = std::filesystem;
using testing::AssetPath;
using testing::ReadText;
using testing::RunCli;

class CrossSubjectCliTest : public testing::CliTest {
 protected:
  std::string Args(const fs::path& out) const {
    return "experiment --cross-subject --known-body --mocap " + AssetPath("cmu/amc/39/39_01.amc") +
           " " + AssetPath("cmu/amc/07/07_01.amc") +
           " --methods mht,pf --cameras 1 --frames 3 --seeds 1 --resolution 80x60 --jobs 2"
           " --learn-args=\"--factors 2 --em-iterations 20\" --out " +
           out.string();
  }
};

TEST(CrossSubject, GroupsClipsByTheirSkeleton) {
  const auto persons =
      GroupClipsByPerson({AssetPath("cmu/amc/39/39_03.amc"), AssetPath("cmu/amc/07/07_02.amc"),
                          AssetPath("cmu/amc/39/39_01.amc"), AssetPath("cmu/amc/39/39_02.amc"),
                          AssetPath("cmu/bvh/39_07.bvh")},
                         2);
  ASSERT_EQ(persons.size(), 2u);
  EXPECT_EQ(persons.at("07").size(), 1u);
  // Sorted by file name, cut to 2: 39_01, 39_02 (39_03 and the BVH dropped).
  ASSERT_EQ(persons.at("39").size(), 2u);
  EXPECT_EQ(fs::path(persons.at("39")[0]).filename(), "39_01.amc");
  EXPECT_EQ(fs::path(persons.at("39")[1]).filename(), "39_02.amc");
  EXPECT_EQ(PersonOfClip(AssetPath("cmu/bvh/07_01.bvh")), "07");
}

TEST(CrossSubject, QuickSubsetAndOptionErrors) {
  CrossSubjectOptions options;
  options.clips = {"a.amc", "b.amc"};
  UseQuickSubset(&options);
  EXPECT_EQ(options.clips_per_person, 3);
  EXPECT_EQ(options.cameras, 2);
  EXPECT_EQ(options.seeds, std::vector<std::uint64_t>{1});
  std::string why;
  EXPECT_TRUE(options.Check(&why)) << why;
  options.person_height_mm = 100;
  EXPECT_FALSE(options.Check(&why));
  options.person_height_mm = 1700;
  options.methods = {"mht", "nope"};
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("nope"), std::string::npos);
}

TEST_F(CrossSubjectCliTest, OneFoldPerPersonPooledAndResumable) {
  const fs::path out = scratch_ / "cross";
  const testing::CliResult run = RunCli(Args(out), scratch_);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json results = nlohmann::json::parse(ReadText(out / "results.json"));
  ASSERT_EQ(results["folds"].size(), 2u);
  EXPECT_EQ(results["folds"][0]["person"], "07");
  EXPECT_EQ(results["folds"][0]["training_persons"], nlohmann::json({"39"}));
  EXPECT_EQ(results["folds"][1]["person"], "39");
  for (const nlohmann::json& fold : results["folds"]) {
    ASSERT_EQ(fold["runs"].size(), 2u);  // 1 clip x 1 camera x 2 methods
    for (const nlohmann::json& r : fold["runs"]) EXPECT_TRUE(r["ok"].get<bool>()) << r.dump();
  }
  // Each fold's model learned from the other person's clip only.
  const nlohmann::json fold07 = nlohmann::json::parse(ReadText(out / "folds" / "07" / "fold.json"));
  ASSERT_EQ(fold07["training_clips"].size(), 1u);
  EXPECT_EQ(fs::path(fold07["training_clips"][0].get<std::string>()).filename(), "39_01.amc");
  EXPECT_TRUE(fs::exists(out / "folds" / "39" / "model.json"));
  // Pooled = every frame of both folds.
  EXPECT_EQ(results["pooled"]["mht"]["frames"], 6);
  EXPECT_EQ(results["pooled"]["pf"]["runs"], 2);
  EXPECT_EQ(results["mht_below_every_baseline"]["videos"], 2);
  EXPECT_NE(results["command"].get<std::string>().find("--cross-subject"), std::string::npos);
  EXPECT_TRUE(results["provenance"].contains("commit"));
  EXPECT_NE(ReadText(out / "summary.md").find("| pooled | all | mht |"), std::string::npos);
  // The children ran from one copy of the binary in the cross-subject folder,
  // none in the folds' folders.
  EXPECT_TRUE(ReadText(out / ".llctrack" / "bin" / "llctrack") == ReadText(testing::CliPath()))
      << "no copy of the binary in the cross-subject folder";
  EXPECT_FALSE(fs::exists(out / "folds" / "39" / "seed1" / ".llctrack"));

  // Rerun: nothing is learned or tracked again, the results are the same.
  const auto stamp = fs::last_write_time(out / "folds" / "39" / "model.json");
  const testing::CliResult again = RunCli(Args(out), scratch_);
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(fs::last_write_time(out / "folds" / "39" / "model.json"), stamp);
  EXPECT_EQ(again.err.find("experiment: track"), std::string::npos) << again.err;
  const nlohmann::json resumed = nlohmann::json::parse(ReadText(out / "results.json"));
  EXPECT_EQ(resumed["pooled"], results["pooled"]);

  // A resume with other learn arguments would reuse models learned with the
  // first ones: refused, naming the fold and the option; so are other track
  // arguments, named by the fold's seed folder.
  std::string learn = Args(out);
  learn.replace(learn.find("--em-iterations 20"), 18, "--em-iterations 30");
  const testing::CliResult relearn = RunCli(learn, scratch_);
  EXPECT_EQ(relearn.exit_code, 2) << relearn.err;
  EXPECT_NE(relearn.err.find("fold.json"), std::string::npos) << relearn.err;
  EXPECT_NE(relearn.err.find("'learn_args'"), std::string::npos) << relearn.err;
  const testing::CliResult retrack =
      RunCli(Args(out) + " --track-args=\"--mht-modes 5\"", scratch_);
  EXPECT_EQ(retrack.exit_code, 2) << retrack.err;
  EXPECT_NE(retrack.err.find("experiment.json"), std::string::npos) << retrack.err;
  EXPECT_NE(retrack.err.find("'extra_track_args'"), std::string::npos) << retrack.err;
  EXPECT_EQ(fs::last_write_time(out / "folds" / "39" / "model.json"), stamp);
}

// gplvm-pf with models learned without a GPLVM: its run of each fold fails,
// the reports list it, and the command exits 1.
TEST_F(CrossSubjectCliTest, AFailedFoldRunExitsOne) {
  const fs::path out = scratch_ / "cross";
  const testing::CliResult run =
      RunCli("experiment --cross-subject --known-body --mocap " +
                 AssetPath("cmu/amc/39/39_01.amc") + " " + AssetPath("cmu/amc/07/07_01.amc") +
                 " --methods mht,gplvm-pf --cameras 1 --frames 3 --seeds 1 --resolution 80x60"
                 " --jobs 2 --learn-args=\"--factors 2 --em-iterations 20 --no-gplvm\" --out " +
                 out.string(),
             scratch_);
  EXPECT_EQ(run.exit_code, 1) << run.err;
  EXPECT_NE(run.err.find("llctrack: error: experiment --cross-subject: 2 of 4 runs failed"),
            std::string::npos)
      << run.err;
  const std::string summary = ReadText(out / "summary.md");
  EXPECT_NE(summary.find("## Failed runs"), std::string::npos) << summary;
  EXPECT_NE(summary.find("/gplvm-pf: track"), std::string::npos) << summary;
  EXPECT_EQ(summary.find("/mht: "), std::string::npos) << summary;
}

TEST_F(CrossSubjectCliTest, OnePersonIsAnError) {
  const testing::CliResult run =
      RunCli("experiment --cross-subject --mocap " + AssetPath("cmu/amc/39/39_01.amc") + " " +
                 AssetPath("cmu/amc/39/39_02.amc") + " --out " + (scratch_ / "one").string(),
             scratch_);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("at least two"), std::string::npos) << run.err;
}

}  // namespace
}  // namespace llctrack
