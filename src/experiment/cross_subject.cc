#include "llctrack/experiment/cross_subject.h"

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <thread>

#include "llctrack/body/body_proportions.h"
#include "llctrack/experiment/folder_identity.h"
#include "llctrack/mocap/asf_amc.h"
#include "llctrack/mocap/motion_io.h"
#include "llctrack/util/build_info.h"
#include "llctrack/util/check_failure.h"
#include "llctrack/util/error.h"
#include "llctrack/util/json_io.h"
#include "llctrack/util/output_guard.h"
#include "llctrack/util/signals.h"
#include "llctrack/util/subprocess.h"

namespace llctrack {
namespace fs = std::filesystem;
namespace {

bool HasExtension(const std::string& path, const std::string& extension) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == extension;
}

// Whether a method tracks with the GPLVM (gplvm-pf, online or not).
bool NeedsGplvm(const std::vector<std::string>& methods) {
  return std::any_of(methods.begin(), methods.end(), [](const std::string& method) {
    return ExperimentTrackMethod(method) == "gplvm-pf";
  });
}

// The options that decide a fold's results: a resumed fold must have the same.
nlohmann::json FoldIdentity(const CrossSubjectOptions& options, const std::string& person,
                            const std::vector<std::string>& training,
                            const std::vector<std::string>& test) {
  return {{"person", person},
          {"training_clips", training},
          {"test_clips", test},
          {"known_body", options.known_body},
          {"person_height_mm", options.known_body ? 0.0 : options.person_height_mm},
          {"learn_gplvm", NeedsGplvm(options.methods)},
          {"learn_args", options.learn_args}};
}

void CheckOrWriteFold(const nlohmann::json& identity, const fs::path& dir) {
  // A fold of an older llctrack, without learn_args, learned without any.
  CheckOrWriteFolderIdentity(dir / "fold.json", identity,
                             {{"learn_args", nlohmann::json::array()}});
}

}  // namespace

bool CrossSubjectOptions::Check(std::string* error) const {
  const CheckFailure fail(error, "experiment --cross-subject: ");
  if (clips.size() < 2) return fail("needs the clips of at least two persons");
  if (methods.empty()) return fail("no methods given");
  for (const std::string& method : methods)
    if (!IsExperimentMethod(method)) return fail("unknown method '" + method + "'");
  if (cameras < 1) return fail("cameras must be >= 1");
  if (seeds.empty()) return fail("no seeds given");
  if (clips_per_person < 0 || frames < 0 || jobs < 0)
    return fail("clips per person, frames and jobs must be >= 0");
  if (!known_body && !(person_height_mm >= 500 && person_height_mm <= 2500))
    return fail("the person height must be in [500, 2500] mm");
  return true;
}

void UseQuickSubset(CrossSubjectOptions* options) {
  options->clips_per_person = 3;
  options->cameras = 2;
  options->seeds = {1};
}

std::string PersonOfClip(const std::string& clip) {
  if (HasExtension(clip, ".amc")) return fs::path(FindAsfForAmc(clip)).stem().string();
  const std::string stem = fs::path(clip).stem().string();
  return stem.substr(0, stem.find('_'));
}

std::map<std::string, std::vector<std::string>> GroupClipsByPerson(
    const std::vector<std::string>& clips, int clips_per_person) {
  std::map<std::string, std::vector<std::string>> persons;
  for (const std::string& clip : clips) persons[PersonOfClip(clip)].push_back(clip);
  for (auto& [person, list] : persons) {
    std::sort(list.begin(), list.end(), [](const std::string& a, const std::string& b) {
      return fs::path(a).filename() < fs::path(b).filename();
    });
    list.erase(std::unique(list.begin(), list.end()), list.end());
    if (clips_per_person > 0 && static_cast<int>(list.size()) > clips_per_person)
      list.resize(clips_per_person);
  }
  return persons;
}

void CheckCrossSubjectPlan(const CrossSubjectOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw Error(why);
  // What every fold's experiment checks (likelihood, resolution, a clip
  // given twice, ...), with its model still to be learned.
  ExperimentOptions experiment;
  experiment.model = "model.json";
  experiment.clips = options.clips;
  experiment.methods = options.methods;
  experiment.cameras = options.cameras;
  experiment.frames = options.frames;
  experiment.jobs = options.jobs;
  experiment.likelihood = options.likelihood;
  experiment.resolution = options.resolution;
  if (!experiment.Check(&why)) throw Error(why);
  for (const std::string& clip : options.clips) {
    if (!fs::exists(clip)) ThrowFileError(clip, "cannot open: no such file");
    // Read once now: a clip learn or synth cannot read would fail its fold
    // only after the folds before it ran.
    if (ReadMotionFile(clip).NumFrames() == 0) ThrowFileError(clip, "has no frames");
  }
  const auto persons = GroupClipsByPerson(options.clips, options.clips_per_person);
  if (persons.size() < 2) {
    throw Error("experiment --cross-subject: the clips are of one person ('" +
                persons.begin()->first + "'); the protocol needs at least two");
  }
}

namespace {

// One (fold, seed) experiment: its options, its folder, and its fold record
// without results.
using FoldExperimentVisitor = std::function<void(
    const ExperimentOptions& experiment, const std::string& seed_dir, CrossSubjectFold fold)>;

// Checks the options, learns each fold's model (and writes its proportions)
// unless done before, and visits every fold's experiment of every seed,
// person-major, then seed. `copy`: every child runs from the folder's copy of
// the binary (CrossSubjectOptions::copy_executable), made first.
void VisitFoldExperiments(const CrossSubjectOptions& options, const std::string& out_dir, bool copy,
                          const FoldExperimentVisitor& visit) {
  CheckCrossSubjectPlan(options);
  const auto persons = GroupClipsByPerson(options.clips, options.clips_per_person);
  fs::create_directories(out_dir);
  WriteOutputMarker(out_dir, "experiment");
  std::string executable =
      options.executable.empty() ? CurrentExecutable().string() : options.executable;
  if (copy) {
    executable = CopyExecutable(executable, fs::absolute(out_dir) / kExperimentExecutable).string();
  }
  const bool gplvm = NeedsGplvm(options.methods);

  for (const auto& [person, test_clips] : persons) {
    std::vector<std::string> training_clips, training_persons;
    for (const auto& [other, clips] : persons) {
      if (other == person) continue;
      training_persons.push_back(other);
      training_clips.insert(training_clips.end(), clips.begin(), clips.end());
    }
    const fs::path dir = fs::path(out_dir) / "folds" / person;
    fs::create_directories(dir);
    CheckOrWriteFold(FoldIdentity(options, person, training_clips, test_clips), dir);

    const fs::path model = dir / "model.json";
    if (!fs::exists(model)) {
      if (options.log) options.log("learn " + person + " (from the other persons' clips)");
      std::vector<std::string> argv = {executable, "learn", "--out", model.string(), "--mocap"};
      argv.insert(argv.end(), training_clips.begin(), training_clips.end());
      if (!gplvm) argv.push_back("--no-gplvm");
      argv.insert(argv.end(), options.learn_args.begin(), options.learn_args.end());
      const ProcessResult learned = RunProcess(argv, dir / "learn.log");
      ThrowIfStopRequested();
      if (!learned.Succeeded()) {
        ThrowFileError((dir / "learn.log").string(),
                       "learn for fold '" + person + "' " + learned.Describe());
      }
    }
    std::vector<std::string> track_args;
    if (!options.known_body) {
      const fs::path proportions = dir / "proportions.asf";
      if (!fs::exists(proportions)) {
        std::vector<Skeleton> references;
        for (const std::string& other : training_persons)
          references.push_back(ReadMotionFile(persons.at(other).front()).skeleton);
        WriteAsf(proportions.string(), AverageSkeleton(references));
      }
      track_args = {"--skeleton", proportions.string(), "--person-height",
                    std::to_string(options.person_height_mm)};
    }
    for (const std::uint64_t seed : options.seeds) {
      ExperimentOptions experiment;
      experiment.model = model.string();
      experiment.clips = test_clips;
      experiment.methods = options.methods;
      experiment.cameras = options.cameras;
      experiment.frames = options.frames;
      experiment.seed = seed;
      experiment.jobs = options.jobs;
      experiment.likelihood = options.likelihood;
      experiment.resolution = options.resolution;
      experiment.executable = executable;
      experiment.copy_executable = false;  // runs the cross-subject folder's copy
      experiment.known_body = options.known_body;
      experiment.extra_track_args = track_args;
      experiment.extra_track_args.insert(experiment.extra_track_args.end(),
                                         options.track_args.begin(), options.track_args.end());
      experiment.log = options.log;
      const std::string seed_dir = (dir / ("seed" + std::to_string(seed))).string();
      CrossSubjectFold fold;
      fold.person = person;
      fold.training_persons = training_persons;
      fold.seed = seed;
      visit(experiment, seed_dir, std::move(fold));
    }
  }
}

}  // namespace

CrossSubjectResults RunCrossSubject(const CrossSubjectOptions& options,
                                    const std::string& out_dir) {
  CrossSubjectResults results;
  results.methods = options.methods;
  VisitFoldExperiments(
      options, out_dir, options.copy_executable,
      [&](const ExperimentOptions& experiment, const std::string& seed_dir, CrossSubjectFold fold) {
        fold.results = RunExperiment(experiment, seed_dir);
        WriteExperimentReports(fold.results, seed_dir);
        results.folds.push_back(std::move(fold));
      });
  return results;
}

ExperimentPlan PlanCrossSubject(const CrossSubjectOptions& options, const std::string& out_dir) {
  ExperimentPlan plan;
  VisitFoldExperiments(
      options, out_dir, /*copy=*/false,
      [&](const ExperimentOptions& experiment, const std::string& seed_dir, CrossSubjectFold fold) {
        const ExperimentPlan part = PlanExperiment(experiment, seed_dir);
        plan.lines.insert(plan.lines.end(), part.lines.begin(), part.lines.end());
        plan.runs += part.runs;
        plan.finished += part.finished;
        const std::string where = "folds/" + fold.person + "/seed" + std::to_string(fold.seed);
        for (const std::string& clip : part.failed_clips)
          plan.failed_clips.push_back(where + " " + clip);
      });
  return plan;
}

nlohmann::json ProvenanceJson() {
  nlohmann::json json;
  const BuildInfo& build = CurrentBuild();
  json["version"] = build.version;
  json["commit"] = build.commit;
  json["dirty"] = build.dirty;
  char host[256] = {};
  gethostname(host, sizeof(host) - 1);
  std::string cpu;
  std::ifstream cpuinfo("/proc/cpuinfo");
  for (std::string line; std::getline(cpuinfo, line);) {
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  }
  json["machine"] = std::string(host) + (cpu.empty() ? "" : ", " + cpu);
  json["cores"] = std::max(1u, std::thread::hardware_concurrency());
  return json;
}

}  // namespace llctrack
