#include "llctrack/experiment/experiment.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "llctrack/experiment/experiment_run.h"
#include "llctrack/experiment/folder_identity.h"
#include "llctrack/likelihood/likelihood.h"
#include "llctrack/likelihood/observation.h"
#include "llctrack/mocap/motion_io.h"
#include "llctrack/synth/clip_manifest.h"
#include "llctrack/util/atomic_file.h"
#include "llctrack/util/check_failure.h"
#include "llctrack/util/error.h"
#include "llctrack/util/json_io.h"
#include "llctrack/util/output_guard.h"
#include "llctrack/util/signals.h"
#include "llctrack/util/subprocess.h"

namespace llctrack {
namespace fs = std::filesystem;
namespace {

const std::set<std::string>& TrackMethods() {
  static const std::set<std::string> methods = {"mht", "pf", "apf", "gplvm-pf"};
  return methods;
}

constexpr const char* kOnlineSuffix = "-online";
constexpr const char* kPaperMht = "mht-paper";

// `name` without its "-online" suffix; `name` when it has none.
std::string WithoutOnlineSuffix(const std::string& name) {
  const std::string suffix = kOnlineSuffix;
  if (name.size() > suffix.size() &&
      name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0)
    return name.substr(0, name.size() - suffix.size());
  return name;
}

// A clip to synthesise: its name and the synth arguments that make it.
struct ClipPlan {
  std::string name;
  std::vector<std::string> synth_args;
  bool ok = false;
  std::string error;
};

std::string Stem(const std::string& path) { return fs::path(path).stem().string(); }

// "39_07" -> "39"; a name without '_' is its own subject.
std::string SubjectOf(const std::string& clip_path) {
  const std::string stem = Stem(clip_path);
  return stem.substr(0, stem.find('_'));
}

std::vector<ClipPlan> PlanClips(const ExperimentOptions& options) {
  std::vector<ClipPlan> plans;
  std::map<std::string, std::vector<std::string>> by_subject;
  std::vector<std::string> subjects;
  const std::string seed = std::to_string(options.seed);
  const std::string cameras = std::to_string(options.cameras);
  const std::vector<std::string> names = UniqueClipNames(options.clips);
  for (size_t i = 0; i < options.clips.size(); ++i) {
    const std::string& clip = options.clips[i];
    ClipPlan plan;
    plan.name = names[i];
    plan.synth_args = {"--mocap", clip, "--cameras", cameras, "--seed", seed};
    if (options.frames > 0) {
      plan.synth_args.insert(plan.synth_args.end(), {"--frames", std::to_string(options.frames)});
    }
    plans.push_back(plan);
    const std::string subject = SubjectOf(clip);
    if (by_subject[subject].empty()) subjects.push_back(subject);
    by_subject[subject].push_back(clip);
  }
  if (options.long_frames <= 0) return plans;
  for (const std::string& subject : subjects) {
    ClipPlan plan;
    plan.name = kLongWalkPrefix + subject;
    plan.synth_args = {"--concat"};
    const std::vector<std::string>& clips = by_subject[subject];
    plan.synth_args.insert(plan.synth_args.end(), clips.begin(), clips.end());
    const std::string frames = std::to_string(options.long_frames);
    plan.synth_args.insert(plan.synth_args.end(), {"--min-frames", frames, "--frames", frames,
                                                   "--cameras", cameras, "--seed", seed});
    plans.push_back(plan);
  }
  return plans;
}

// Runs tasks 0..count-1 on `jobs` threads; stops handing out new tasks once
// a stop is requested.
void RunInParallel(size_t count, int jobs, const std::function<void(size_t)>& task) {
  jobs = static_cast<int>(std::min<size_t>(static_cast<size_t>(std::max(1, jobs)), count));
  std::atomic<size_t> next{0};
  auto worker = [&] {
    for (size_t i = next++; i < count && !StopRequested(); i = next++) task(i);
  };
  std::vector<std::thread> threads;
  for (int j = 1; j < jobs; ++j) threads.emplace_back(worker);
  worker();
  for (std::thread& thread : threads) thread.join();
}

// The options that decide the results: a resumed experiment must have
// been started with the same ones.
nlohmann::json ExperimentIdentity(const ExperimentOptions& options) {
  return {{"model", fs::absolute(options.model).lexically_normal().string()},
          {"clips", options.clips},
          {"cameras", options.cameras},
          {"frames", options.frames},
          {"long_frames", options.long_frames},
          {"seed", options.seed},
          {"likelihood", options.likelihood},
          {"resolution", options.resolution},
          {"smooth", options.smooth}};
}

void CheckOrWriteIdentity(const ExperimentOptions& options, const fs::path& out) {
  nlohmann::json identity = ExperimentIdentity(options);
  identity["known_body"] = options.known_body;
  identity["extra_track_args"] = options.extra_track_args;
  // What a folder of an older llctrack, which wrote these two only when not
  // the defaults, ran with where it lacks them.
  const nlohmann::json defaults = {{"known_body", true},
                                   {"extra_track_args", nlohmann::json::array()}};
  CheckOrWriteFolderIdentity(out / "experiment.json", identity, defaults);
}

// The clip's camera folders (its manifest's cameras), sorted.
std::vector<std::string> CameraFolders(const fs::path& clip_dir) {
  std::vector<std::string> cameras;
  for (const ClipCamera& camera : ReadClipManifest((clip_dir / kClipManifestFile).string()).cameras)
    cameras.push_back(camera.folder);
  std::sort(cameras.begin(), cameras.end());
  return cameras;
}

// The video the clip's manifest names for the camera in `folder`.
fs::path VideoIn(const fs::path& clip_dir, const std::string& folder) {
  const std::string manifest_path = (clip_dir / kClipManifestFile).string();
  for (const ClipCamera& camera : ReadClipManifest(manifest_path).cameras)
    if (camera.folder == folder) return clip_dir / camera.video;
  ThrowFileError(manifest_path, "names no camera folder '" + folder + "'");
}

class Experiment {
 public:
  Experiment(const ExperimentOptions& options, const fs::path& out) : options_(options), out_(out) {
    executable_ = options.executable.empty() ? CurrentExecutable().string() : options.executable;
    jobs_ = options.jobs > 0 ? options.jobs
                             : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    threads_per_run_ = std::max(1, cores / jobs_);
  }

  ExperimentResults Run() {
    std::vector<ClipPlan> clips = PlanClips(options_);
    SynthesizeAll(&clips);
    std::vector<ExperimentRun> runs = PlanRuns(clips);
    RunInParallel(runs.size(), jobs_, [&](size_t i) { TrackAndScore(&runs[i]); });
    ThrowIfStopRequested();
    ExperimentResults results;
    for (const ClipPlan& clip : clips) results.clips.push_back(clip.name);
    results.methods = options_.methods;
    results.runs = std::move(runs);
    results.protocol = {{"cameras", options_.cameras},       {"seed", options_.seed},
                        {"frames", options_.frames},         {"long_frames", options_.long_frames},
                        {"likelihood", options_.likelihood}, {"resolution", options_.resolution},
                        {"smooth", options_.smooth},         {"known_body", options_.known_body}};
    results.command = options_.command;
    results.provenance = options_.provenance;
    return results;
  }

  // Run() up to the tracks; the runs still to do as plan lines.
  ExperimentPlan Plan() {
    std::vector<ClipPlan> clips = PlanClips(options_);
    SynthesizeAll(&clips);
    ExperimentPlan plan;
    for (const ExperimentRun& run : PlanRuns(clips)) {
      ++plan.runs;
      if (!run.error.empty()) continue;  // its clip failed: in failed_clips
      const ExperimentRunSpec spec = SpecOf(run);
      ExperimentRun finished;
      if (ReadFinishedRun(spec, &finished)) {
        ++plan.finished;
        continue;
      }
      plan.lines.push_back(PlanLine(WithAbsolutePaths(spec)));
    }
    for (const ClipPlan& clip : clips)
      if (!clip.ok) plan.failed_clips.push_back(clip.name + ": " + clip.error);
    return plan;
  }

 private:
  void Log(const std::string& line) {
    std::lock_guard<std::mutex> lock(log_mutex_);
    if (options_.log) options_.log(line);
  }

  fs::path ClipDir(const std::string& clip) const { return out_ / "clips" / clip; }

  void SynthesizeAll(std::vector<ClipPlan>* clips) {
    fs::create_directories(out_ / "clips");
    RunInParallel(clips->size(), jobs_, [&](size_t i) {
      ClipPlan& clip = (*clips)[i];
      const fs::path dir = ClipDir(clip.name);
      if (fs::exists(dir / kClipManifestFile)) {
        clip.ok = true;
        return;
      }
      Log("synth " + clip.name);
      std::vector<std::string> argv = {executable_, "synth", "--out", dir.string()};
      argv.insert(argv.end(), clip.synth_args.begin(), clip.synth_args.end());
      const ProcessResult result = RunProcess(argv, out_ / "clips" / (clip.name + ".log"));
      clip.ok = result.Succeeded();
      if (!clip.ok) {
        clip.error = "synth " + result.Describe() + " (see clips/" + clip.name + ".log)";
        Log("synth " + clip.name + " failed: " + clip.error);
      }
    });
    ThrowIfStopRequested();
  }

  std::vector<ExperimentRun> PlanRuns(const std::vector<ClipPlan>& clips) const {
    std::vector<ExperimentRun> runs;
    for (const ClipPlan& clip : clips) {
      const std::vector<std::string> cameras =
          clip.ok ? CameraFolders(ClipDir(clip.name)) : std::vector<std::string>{"-"};
      for (const std::string& camera : cameras) {
        for (const std::string& method : options_.methods) {
          ExperimentRun run;
          run.clip = clip.name;
          run.camera = camera;
          run.method = method;
          run.error = clip.error;
          runs.push_back(run);
        }
      }
    }
    return runs;
  }

  // track's flags for the run, without --threads and --out (experiment_run.h).
  std::vector<std::string> TrackArguments(const ExperimentRun& run) const {
    const fs::path clip = ClipDir(run.clip), camera = clip / run.camera;
    std::vector<std::string> argv = {"--model",      options_.model,
                                     "--video",      VideoIn(clip, run.camera).string(),
                                     "--camera",     (camera / "camera.yaml").string(),
                                     "--background", (camera / "background.png").string(),
                                     "--subject",    (clip / "subject.json").string(),
                                     "--init",       (clip / "init.json").string(),
                                     "--method",     ExperimentTrackMethod(run.method),
                                     "--seed",       std::to_string(options_.seed)};
    if (!options_.likelihood.empty())
      argv.insert(argv.end(), {"--likelihood", options_.likelihood});
    if (!options_.resolution.empty())
      argv.insert(argv.end(), {"--resolution", options_.resolution});
    if (!options_.smooth) argv.push_back("--no-smooth");
    const std::vector<std::string> variant = ExperimentMethodTrackFlags(run.method);
    argv.insert(argv.end(), variant.begin(), variant.end());
    if (!options_.known_body) {
      const auto subject = std::find(argv.begin(), argv.end(), "--subject");
      argv.erase(subject, subject + 2);
    }
    argv.insert(argv.end(), options_.extra_track_args.begin(), options_.extra_track_args.end());
    return argv;
  }

  ExperimentRunSpec SpecOf(const ExperimentRun& run) const {
    ExperimentRunSpec spec;
    spec.experiment = out_;
    spec.clip = run.clip;
    spec.camera = run.camera;
    spec.method = run.method;
    spec.track_args = TrackArguments(run);
    spec.threads = threads_per_run_;
    spec.executable = executable_;
    return spec;
  }

  void TrackAndScore(ExperimentRun* run) {
    if (!run->error.empty()) return;  // its clip failed
    const ExperimentRunSpec spec = SpecOf(*run);
    if (ReadFinishedRun(spec, run)) return;
    Log("track " + spec.Name());
    if (!TrackAndScoreRun(spec, run)) return;  // stopped
    if (run->ok) {
      Log("done  " + spec.Name() + ": mean " + std::to_string(run->mean_mm) + " mm, " +
          std::to_string(run->fps) + " frames/s");
    } else {
      Log("failed " + spec.Name() + ": " + run->error);
    }
  }

  const ExperimentOptions& options_;
  fs::path out_;
  std::string executable_;
  int jobs_ = 1;
  int threads_per_run_ = 1;
  std::mutex log_mutex_;
};

}  // namespace

bool ExperimentOptions::Check(std::string* error) const {
  const CheckFailure fail(error, "experiment: ");
  if (model.empty()) return fail("no model given");
  if (clips.empty()) return fail("no clips given");
  if (methods.empty()) return fail("no methods given");
  for (const std::string& method : methods) {
    if (!IsExperimentMethod(method)) {
      return fail("--methods: unknown method '" + method +
                  "' (mht, pf, apf or gplvm-pf, each optionally with -online, or mht-paper)");
    }
  }
  if (cameras < 1 || cameras > kMaxExperimentCameras) {
    return fail("--cameras must be in [1, " + std::to_string(kMaxExperimentCameras) + "]");
  }
  if (frames < 0 || long_frames < 0 || jobs < 0)
    return fail("--frames, --long and --jobs must be >= 0");
  if (jobs > kMaxExperimentJobs) {
    return fail("--jobs must be at most " + std::to_string(kMaxExperimentJobs));
  }
  if (!likelihood.empty()) {
    const std::vector<std::string> names = LikelihoodNames();
    if (std::find(names.begin(), names.end(), likelihood) == names.end()) {
      return fail("--likelihood: unknown likelihood '" + likelihood + "' (raster or analytic)");
    }
  }
  if (!resolution.empty()) {
    try {
      const cv::Size size = ParseResolution(resolution, "--resolution");
      ObservationOptions observation;
      observation.width = size.width;
      observation.height = size.height;
      std::string why;
      if (!observation.Check(&why)) return fail("--resolution " + resolution + ": " + why);
      // The synthetic cameras are synth's default 640 x 480: track refuses
      // another aspect ratio.
      if (std::abs(3.0 * size.width / (4.0 * size.height) - 1.0) > 0.01) {
        return fail("--resolution " + resolution + ": must have the clips' 4:3 aspect ratio");
      }
    } catch (const Error& parse_error) {
      return fail(parse_error.what());
    }
  }
  std::set<std::string> seen;
  for (const std::string& clip : clips) {
    if (!seen.insert(fs::absolute(clip).lexically_normal().string()).second) {
      return fail("--mocap: clip " + clip + " is given twice");
    }
  }
  return true;
}

std::vector<std::string> UniqueClipNames(const std::vector<std::string>& clips) {
  std::map<std::string, int> stem_count;
  for (const std::string& clip : clips) ++stem_count[Stem(clip)];
  std::vector<std::string> names;
  std::set<std::string> taken;
  for (const std::string& clip : clips) {
    std::string name = Stem(clip);
    if (stem_count[name] > 1) {
      const std::string folder =
          fs::absolute(clip).lexically_normal().parent_path().filename().string();
      if (!folder.empty()) name = folder + "-" + name;
    }
    const std::string base = name;
    for (int suffix = 2; taken.count(name); ++suffix) name = base + "-" + std::to_string(suffix);
    taken.insert(name);
    names.push_back(name);
  }
  return names;
}

bool IsExperimentMethod(const std::string& name) {
  return name == kPaperMht || TrackMethods().count(WithoutOnlineSuffix(name)) > 0;
}

std::string ExperimentTrackMethod(const std::string& name) {
  return name == kPaperMht ? "mht" : WithoutOnlineSuffix(name);
}

std::vector<std::string> ExperimentMethodTrackFlags(const std::string& name) {
  if (name == kPaperMht) return {"--mht-variant", "paper"};
  if (WithoutOnlineSuffix(name) != name) return {"--online"};
  return {};
}

bool IsLongWalkClip(const std::string& clip) { return clip.rfind(kLongWalkPrefix, 0) == 0; }

nlohmann::json ExperimentRun::ToJson() const {
  nlohmann::json json = {{"clip", clip},
                         {"camera", camera},
                         {"method", method},
                         {"ok", ok},
                         {"frames", frames},
                         {"mean_mm", mean_mm},
                         {"median_mm", median_mm},
                         {"p90_mm", p90_mm},
                         {"max_mm", max_mm},
                         {"frames_over_200mm", frames_over_200mm},
                         {"fps", fps},
                         {"per_frame_mm", per_frame_mm}};
  if (decomposed) {
    json["decomposition"] = {{"pelvis_aligned_mm", pelvis_aligned_mm},
                             {"along_ray_bias_mm", along_ray_bias_mm},
                             {"along_ray_mm", along_ray_mm}};
  }
  if (!ok) json["error"] = error;
  return json;
}

namespace {

// The checks and the folder of RunExperiment and PlanExperiment; the folder
// as an absolute path, so that plan lines run from anywhere.
fs::path PrepareExperiment(const ExperimentOptions& options, const std::string& out_dir) {
  std::string why;
  if (!options.Check(&why)) throw Error(why);
  if (!fs::exists(options.model)) ThrowFileError(options.model, "cannot open: no such file");
  for (const std::string& clip : options.clips) {
    if (!fs::exists(clip)) ThrowFileError(clip, "cannot open: no such file");
    // Read once now: a clip synth cannot read, or with no frames, would
    // only fail every one of its runs.
    const Motion motion = ReadMotionFile(clip);
    if (motion.NumFrames() == 0) ThrowFileError(clip, "has no frames");
  }
  const fs::path out = fs::absolute(out_dir).lexically_normal();
  fs::create_directories(out);
  WriteOutputMarker(out, "experiment");
  CheckOrWriteIdentity(options, out);
  return out;
}

}  // namespace

ExperimentResults RunExperiment(const ExperimentOptions& options, const std::string& out_dir) {
  const fs::path out = PrepareExperiment(options, out_dir);
  if (!options.copy_executable) return Experiment(options, out).Run();
  ExperimentOptions pinned = options;
  pinned.executable = CopyExecutable(options.executable.empty() ? CurrentExecutable()
                                                                : fs::path(options.executable),
                                     out / kExperimentExecutable)
                          .string();
  return Experiment(pinned, out).Run();
}

ExperimentPlan PlanExperiment(const ExperimentOptions& options, const std::string& out_dir) {
  const fs::path out = PrepareExperiment(options, out_dir);
  return Experiment(options, out).Plan();
}

}  // namespace llctrack
