#include "llctrack/experiment/experiment_run.h"

#include <filesystem>
#include <set>

#include "llctrack/camera/camera.h"
#include "llctrack/eval/error_decomposition.h"
#include "llctrack/eval/marker_error.h"
#include "llctrack/eval/marker_table.h"
#include "llctrack/experiment/folder_identity.h"
#include "llctrack/util/atomic_file.h"
#include "llctrack/util/error.h"
#include "llctrack/util/json_io.h"
#include "llctrack/util/subprocess.h"

namespace llctrack {
namespace fs = std::filesystem;
namespace {

ExperimentRun RunFromJson(const nlohmann::json& json, const fs::path& source) {
  try {
    ExperimentRun run;
    run.clip = json.at("clip");
    run.camera = json.at("camera");
    run.method = json.at("method");
    run.ok = json.at("ok");
    run.frames = json.at("frames");
    run.mean_mm = json.at("mean_mm");
    run.median_mm = json.at("median_mm");
    run.p90_mm = json.at("p90_mm");
    run.max_mm = json.at("max_mm");
    run.frames_over_200mm = json.at("frames_over_200mm");
    run.fps = json.at("fps");
    run.per_frame_mm = json.at("per_frame_mm").get<std::vector<double>>();
    if (json.contains("decomposition")) {
      const nlohmann::json& d = json.at("decomposition");
      run.decomposed = true;
      run.pelvis_aligned_mm = d.at("pelvis_aligned_mm");
      run.along_ray_bias_mm = d.at("along_ray_bias_mm");
      run.along_ray_mm = d.at("along_ray_mm");
    }
    return run;
  } catch (const nlohmann::json::exception& error) {
    ThrowFileError(source.string(), std::string("malformed run record: ") + error.what());
  }
}

// Scores the track in `dir`/track against the clip's truth, seen from the
// run's camera.
void Score(const ExperimentRunSpec& spec, const fs::path& dir, ExperimentRun* run) {
  const fs::path track = dir / "track";
  const std::string truth_path = (spec.ClipDir() / "truth_markers.csv").string();
  const std::string estimate_path = (track / "markers.csv").string();
  const MarkerTable truth = ReadMarkerCsv(truth_path);
  const MarkerTable estimate = ReadMarkerCsv(estimate_path);
  const MarkerErrorSummary summary = CompareMarkers(truth, estimate, truth_path, estimate_path);
  const Camera camera = ReadCameraYaml((spec.ClipDir() / spec.camera / "camera.yaml").string());
  const ErrorDecomposition decomposition =
      DecomposeMarkerError(truth, estimate, camera.CenterInWorld(), truth_path, estimate_path);
  const nlohmann::json track_json = ReadJsonFile((track / "track.json").string());
  run->ok = true;
  run->frames = summary.frames;
  run->mean_mm = summary.mean_mm;
  run->median_mm = summary.median_mm;
  run->p90_mm = summary.p90_mm;
  run->max_mm = summary.max_mm;
  run->frames_over_200mm = summary.frames_over_200mm;
  run->per_frame_mm = summary.per_frame_mm;
  run->decomposed = true;
  run->pelvis_aligned_mm = decomposition.pelvis_aligned_mm;
  run->along_ray_bias_mm = decomposition.along_ray_bias_mm;
  run->along_ray_mm = decomposition.along_ray_mm;
  run->fps = track_json.value("timing", nlohmann::json::object()).value("frames_per_second", 0.0);
}

// The run's identity (run.json): the track arguments it ran with, the
// files as absolute paths (a plan line's and the experiment's agree).
nlohmann::json RunIdentity(const ExperimentRunSpec& spec) {
  return {{"track_args", WithAbsolutePaths(spec).track_args}};
}

}  // namespace

ExperimentRunSpec WithAbsolutePaths(ExperimentRunSpec spec) {
  static const std::set<std::string> file_flags = {
      "--model", "--video", "--camera", "--background", "--subject", "--init", "--skeleton"};
  for (size_t i = 0; i + 1 < spec.track_args.size(); ++i) {
    if (file_flags.count(spec.track_args[i])) {
      std::string& path = spec.track_args[i + 1];
      path = fs::absolute(path).lexically_normal().string();
    }
  }
  return spec;
}

bool ReadFinishedRun(const ExperimentRunSpec& spec, ExperimentRun* run) {
  const fs::path record = spec.RunDir() / "eval.json";
  if (!fs::exists(record)) return false;
  // A run folder of an older llctrack has no run.json: it resumes as it is.
  const fs::path identity = spec.RunDir() / kRunIdentityFile;
  if (fs::exists(identity)) CheckOrWriteFolderIdentity(identity, RunIdentity(spec));
  *run = RunFromJson(ReadJsonFile(record.string()), record);
  run->resumed = true;
  return true;
}

bool TrackAndScoreRun(const ExperimentRunSpec& spec, ExperimentRun* run) {
  run->clip = spec.clip;
  run->camera = spec.camera;
  run->method = spec.method;
  if (ReadFinishedRun(spec, run)) return true;
  StagedDirectory staged(spec.RunDir());
  WriteJsonFile((staged.path() / kRunIdentityFile).string(), RunIdentity(spec));
  std::vector<std::string> argv = {spec.executable, "track"};
  argv.insert(argv.end(), spec.track_args.begin(), spec.track_args.end());
  argv.insert(argv.end(), {"--threads", std::to_string(spec.threads), "--out",
                           (staged.path() / "track").string()});
  const ProcessResult result = RunProcess(argv, staged.path() / "log.txt");
  if (result.stopped) return false;
  try {
    if (!result.Succeeded()) throw Error("track " + result.Describe() + " (see log.txt)");
    Score(spec, staged.path(), run);
    WriteJsonFile((staged.path() / "eval.json").string(), run->ToJson());
  } catch (const Error& error) {
    run->ok = false;
    run->error = error.what();
    WriteJsonFile((staged.path() / "failed.json").string(), run->ToJson());
  }
  // Another runner of the same line may have finished first: keep its record.
  ExperimentRun finished;
  if (ReadFinishedRun(spec, &finished)) {
    *run = finished;
    return true;
  }
  staged.Commit();
  return true;
}

std::string ShellQuote(const std::string& word) {
  bool plain = !word.empty();
  for (const char c : word) {
    const bool safe = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      std::string("-_./:=,+@%").find(c) != std::string::npos;
    plain = plain && safe;
  }
  if (plain) return word;
  std::string quoted = "'";
  for (const char c : word) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

std::string PlanLine(const ExperimentRunSpec& spec) {
  const std::vector<std::string> head = {spec.executable,          "experiment-run", "--out",
                                         spec.experiment.string(), "--run",          spec.Name()};
  std::string line;
  auto add = [&](const std::string& word) {
    if (word.find('\n') != std::string::npos || word.find('\r') != std::string::npos ||
        word.find('\0') != std::string::npos) {
      throw Error("experiment --plan: '" + word.substr(0, word.find_first_of("\r\n")) +
                  "...' holds a line break, which a plan line cannot carry");
    }
    line += (line.empty() ? "" : " ") + ShellQuote(word);
  };
  for (const std::string& word : head) add(word);
  line += " --";
  for (const std::string& word : spec.track_args) add(word);
  return line;
}

}  // namespace llctrack
