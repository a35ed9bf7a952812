// WriteCrossSubjectReports (experiment/cross_subject.h): the check that the
// MHT is below every baseline, on hand-made runs.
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
                             const std::vector<std::string>& methods, std::string* summary) {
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
  return json.at("mht_below_every_baseline");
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
// below it (the online variant, above the baseline on cam0, does not matter).
TEST(CrossSubjectReport, CountsVideosWhereTheMhtIsBelowTheBaselines) {
  std::string summary;
  const nlohmann::json check = BaselineCheck(
      {MakeRun("cam0", "mht", 80), MakeRun("cam0", "mht-online", 200), MakeRun("cam0", "pf", 150),
       MakeRun("cam1", "mht", 160), MakeRun("cam1", "mht-online", 90), MakeRun("cam1", "pf", 120)},
      {"mht", "mht-online", "pf"}, &summary);
  EXPECT_EQ(check.at("videos"), 2);
  EXPECT_EQ(check.at("held"), 1);
  EXPECT_NE(summary.find("MHT below every baseline on 1 of 2 videos"), std::string::npos)
      << summary;
}

}  // namespace
}  // namespace llctrack
