// The cross-subject reports: results.json and summary.md
// (experiment/cross_subject.h).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>

#include "llctrack/eval/marker_error.h"
#include "llctrack/experiment/cross_subject.h"
#include "llctrack/util/atomic_file.h"
#include "llctrack/util/json_io.h"

namespace llctrack {
namespace fs = std::filesystem;
namespace {

// One method over a set of runs.
struct Row {
  std::vector<double> frames_mm;  // every frame of every successful run
  int runs = 0, failed = 0, frames_over_200mm = 0;
  double worst_run_percent_over_200mm = 0;

  void Add(const ExperimentRun& run) {
    if (!run.ok) {
      ++failed;
      return;
    }
    ++runs;
    frames_mm.insert(frames_mm.end(), run.per_frame_mm.begin(), run.per_frame_mm.end());
    frames_over_200mm += run.frames_over_200mm;
    if (run.frames > 0) {
      worst_run_percent_over_200mm =
          std::max(worst_run_percent_over_200mm, 100.0 * run.frames_over_200mm / run.frames);
    }
  }

  nlohmann::json ToJson() const {
    nlohmann::json json = {{"frames", frames_mm.size()},
                           {"runs", runs},
                           {"failed", failed},
                           {"worst_run_percent_over_200mm", worst_run_percent_over_200mm}};
    if (!frames_mm.empty()) {
      const MarkerErrorSummary summary = SummarizeErrors(frames_mm);
      json["mean_mm"] = summary.mean_mm;
      json["median_mm"] = summary.median_mm;
      json["percent_frames_over_200mm"] = 100.0 * frames_over_200mm / frames_mm.size();
    }
    return json;
  }
};

using Rows = std::map<std::string, Row>;  // by method

// Videos (fold, seed, clip, camera) -> method -> mean, mm.
using VideoMeans = std::map<std::string, std::map<std::string, double>>;

bool IsOnlineMethod(const std::string& method) {
  const std::string suffix = "-online";
  return method.size() > suffix.size() &&
         method.compare(method.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// {"videos", "held"}: the videos with a run of `mht` and of at least one
// baseline of its mode (online baselines for "mht-online", offline ones for
// "mht"; the MHT's variants are no baselines), and those where its mean is
// below every such baseline's.
nlohmann::json BelowEveryBaseline(const VideoMeans& videos, const std::string& mht) {
  int held = 0, compared = 0;
  for (const auto& [video, means] : videos) {
    if (!means.count(mht)) continue;
    int baselines = 0;
    bool below = true;
    for (const auto& [method, mean] : means) {
      if (ExperimentTrackMethod(method) == "mht" || IsOnlineMethod(method) != IsOnlineMethod(mht))
        continue;
      ++baselines;
      if (!(means.at(mht) < mean)) below = false;
    }
    if (baselines == 0) continue;
    ++compared;
    held += below ? 1 : 0;
  }
  return {{"videos", compared}, {"held", held}};
}

// summary.md's line for a BelowEveryBaseline check; `none` (may be empty)
// when it compared no video.
std::string BelowEveryBaselineLine(const nlohmann::json& check, const std::string& mht,
                                   const std::string& baseline, const std::string& none) {
  const int videos = check.at("videos").get<int>();
  if (videos == 0) return none.empty() ? "" : "\n" + none + "\n";
  return "\n" + mht + " below every " + baseline + " on " +
         std::to_string(check.at("held").get<int>()) + " of " + std::to_string(videos) +
         " videos (fold, seed, clip, camera).\n";
}

nlohmann::json RowsToJson(const Rows& rows, const std::vector<std::string>& methods) {
  nlohmann::json json = nlohmann::json::object();
  for (const std::string& method : methods)
    if (rows.count(method)) json[method] = rows.at(method).ToJson();
  return json;
}

std::string Cell(const nlohmann::json& row, const char* key, const char* format) {
  if (!row.contains(key)) return "-";
  char text[32];
  std::snprintf(text, sizeof(text), format, row.at(key).get<double>());
  return text;
}

nlohmann::json ProtocolJson(const CrossSubjectOptions& options) {
  return {{"clips", options.clips},
          {"methods", options.methods},
          {"cameras", options.cameras},
          {"seeds", options.seeds},
          {"clips_per_person", options.clips_per_person},
          {"frames", options.frames},
          {"learn_args", options.learn_args},
          {"track_args", options.track_args},
          {"known_body", options.known_body},
          {"person_height_mm", options.known_body ? 0.0 : options.person_height_mm},
          {"likelihood", options.likelihood},
          {"resolution", options.resolution}};
}

}  // namespace

void WriteCrossSubjectReports(const CrossSubjectOptions& options,
                              const CrossSubjectResults& results, const std::string& out_dir) {
  Rows pooled;
  nlohmann::json folds = nlohmann::json::array();
  VideoMeans videos;
  for (const CrossSubjectFold& fold : results.folds) {
    Rows rows;
    nlohmann::json runs = nlohmann::json::array();
    for (const ExperimentRun& run : fold.results.runs) {
      rows[run.method].Add(run);
      pooled[run.method].Add(run);
      runs.push_back(run.ToJson());
      if (run.ok) {
        videos[fold.person + "/" + std::to_string(fold.seed) + "/" + run.clip + "/" + run.camera]
              [run.method] = run.mean_mm;
      }
    }
    folds.push_back({{"person", fold.person},
                     {"training_persons", fold.training_persons},
                     {"seed", fold.seed},
                     {"summary", RowsToJson(rows, results.methods)},
                     {"runs", runs}});
  }
  nlohmann::json json = {
      {"protocol", ProtocolJson(options)},
      {"command", options.command},
      {"provenance", options.provenance},
      {"folds", folds},
      {"pooled", RowsToJson(pooled, results.methods)},
      {"mht_below_every_baseline", BelowEveryBaseline(videos, "mht")},
      {"mht_online_below_every_online_baseline", BelowEveryBaseline(videos, "mht-online")}};
  const fs::path out(out_dir);
  WriteJsonFile((out / "results.json").string(), json);

  std::string md = "# Cross-subject results\n\n";
  md += std::string("Each person tracked with a model learned from the others; body: ") +
        (options.known_body
             ? "the true skeleton and radii (--known-body)"
             : "estimated from a height of " +
                   std::to_string(static_cast<int>(options.person_height_mm)) + " mm") +
        ". Cameras per clip: " + std::to_string(options.cameras) + "; clips per person: " +
        (options.clips_per_person > 0 ? std::to_string(options.clips_per_person) : "all") +
        ".\n\nCommand: `" + options.command + "`\n\n";
  md += "| fold | seed | method | mean mm | median mm | % frames > 200 mm | runs | failed |\n";
  md += "|---|---|---|---|---|---|---|---|\n";
  auto add_rows = [&](const std::string& fold, const std::string& seed,
                      const nlohmann::json& summary) {
    for (const std::string& method : results.methods) {
      if (!summary.contains(method)) continue;
      const nlohmann::json& row = summary.at(method);
      md += "| " + fold + " | " + seed + " | " + method + " | " + Cell(row, "mean_mm", "%.1f") +
            " | " + Cell(row, "median_mm", "%.1f") + " | " +
            Cell(row, "percent_frames_over_200mm", "%.1f") + " | " +
            std::to_string(row.at("runs").get<int>()) + " | " +
            std::to_string(row.at("failed").get<int>()) + " |\n";
    }
  };
  for (const nlohmann::json& fold : folds)
    add_rows(fold.at("person").get<std::string>(), std::to_string(fold.at("seed").get<int>()),
             fold.at("summary"));
  add_rows("pooled", "all", json.at("pooled"));
  md += BelowEveryBaselineLine(json.at("mht_below_every_baseline"), "MHT", "baseline",
                               "No baseline was run: the MHT is not compared.");
  md += BelowEveryBaselineLine(json.at("mht_online_below_every_online_baseline"), "Online MHT",
                               "online baseline", "");
  std::string failed_runs;
  for (const CrossSubjectFold& fold : results.folds) {
    for (const ExperimentRun& run : fold.results.runs) {
      if (run.ok) continue;
      failed_runs += "- folds/" + fold.person + "/seed" + std::to_string(fold.seed) + "/runs/" +
                     run.clip + "/" + run.camera + "/" + run.method + ": " + run.error + "\n";
    }
  }
  if (!failed_runs.empty()) md += "\n## Failed runs\n\n" + failed_runs;
  WriteFileAtomically(out / "summary.md", md);
}

}  // namespace llctrack
