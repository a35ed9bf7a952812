// WriteCrossSubjectReports (experiment/cross_subject.h): the check that the
// MHT (offline, and online against the online baselines) is below every
// baseline, on hand-made runs.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "llctrack/experiment/cross_subject.h"

namespace llctrack {
namespace {

namespace fs = std::filesystem;

ExperimentRun MakeRun(const std::string& camera, const std::string& method, double mean_mm) {
  ExperimentRun run;
  run.clip = "39_01";
  run.camera = camera;
  run.method = method;
  run.ok = true;
  run.frames = 1;
  run.mean_mm = run.median_mm = mean_mm;
  run.per_frame_mm = {mean_mm};
  return run;
}

nlohmann::json BaselineCheck(const std::vector<ExperimentRun>& runs,
                             const std::vector<std::string>& methods, std::string* summary,
                             const std::string& check = "mht_below_every_baseline") {
  CrossSubjectResults results;
  results.methods = methods;
  CrossSubjectFold fold;
  fold.person = "39";
  fold.training_persons = {"07"};
  fold.results.methods = methods;
  fold.results.runs = runs;
  results.folds.push_back(fold);
  CrossSubjectOptions options;
  options.methods = methods;
  const fs::path out = fs::temp_directory_path() /
                       ("llctrack_cross_subject_report_" + std::to_string(methods.size()));
  fs::remove_all(out);
  fs::create_directories(out);
  WriteCrossSubjectReports(options, results, out.string());
  std::ifstream json_file(out / "results.json");
  const nlohmann::json json = nlohmann::json::parse(json_file);
  std::ifstream md_file(out / "summary.md");
  std::stringstream md;
  md << md_file.rdbuf();
  *summary = md.str();
  fs::remove_all(out);
  return json.at(check);
}

// The MHT's other variants are no baselines: without one nothing is compared.
TEST(CrossSubjectReport, NoBaselineComparesNothing) {
  std::string summary;
  const nlohmann::json check =
      BaselineCheck({MakeRun("cam0", "mht", 80), MakeRun("cam0", "mht-online", 100)},
                    {"mht", "mht-online"}, &summary);
  EXPECT_EQ(check.at("videos"), 0);
  EXPECT_EQ(check.at("held"), 0);
  EXPECT_NE(summary.find("No baseline was run"), std::string::npos) << summary;
}

// With a baseline, each video counts once, and holds only where the MHT is
// below it (the online variant, above the baseline on cam0, does not matter;
// nor does an online baseline, pf-online, below the offline MHT on cam0).
TEST(CrossSubjectReport, CountsVideosWhereTheMhtIsBelowTheBaselines) {
  std::string summary;
  const nlohmann::json check = BaselineCheck(
      {MakeRun("cam0", "mht", 80), MakeRun("cam0", "mht-online", 200), MakeRun("cam0", "pf", 150),
       MakeRun("cam0", "pf-online", 70), MakeRun("cam1", "mht", 160),
       MakeRun("cam1", "mht-online", 90), MakeRun("cam1", "pf", 120)},
      {"mht", "mht-online", "pf", "pf-online"}, &summary);
  EXPECT_EQ(check.at("videos"), 2);
  EXPECT_EQ(check.at("held"), 1);
  EXPECT_NE(summary.find("MHT below every baseline on 1 of 2 videos"), std::string::npos)
      << summary;
}

// The online MHT against the online baselines only: cam0 has one, and the
// online MHT is above it; cam1 has none (its offline pf is not compared).
TEST(CrossSubjectReport, ComparesTheOnlineMhtWithTheOnlineBaselines) {
  std::string summary;
  const std::vector<ExperimentRun> runs = {
      MakeRun("cam0", "mht", 80),        MakeRun("cam0", "mht-online", 200),
      MakeRun("cam0", "pf-online", 150), MakeRun("cam0", "pf", 300),
      MakeRun("cam1", "mht-online", 90), MakeRun("cam1", "pf", 120)};
  const std::vector<std::string> methods = {"mht", "mht-online", "pf", "pf-online"};
  const nlohmann::json online =
      BaselineCheck(runs, methods, &summary, "mht_online_below_every_online_baseline");
  EXPECT_EQ(online.at("videos"), 1);
  EXPECT_EQ(online.at("held"), 0);
  EXPECT_NE(summary.find("Online MHT below every online baseline on 0 of 1 videos"),
            std::string::npos)
      << summary;
  const nlohmann::json offline = BaselineCheck(runs, methods, &summary);
  EXPECT_EQ(offline.at("videos"), 1);
  EXPECT_EQ(offline.at("held"), 1);
}

}  // namespace
}  // namespace llctrack
