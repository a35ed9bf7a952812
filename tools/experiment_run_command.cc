// llctrack experiment-run: one line of a plan written by `llctrack experiment
// --plan` — one run of an experiment, tracked and scored into its run folder
// (include/llctrack/experiment/experiment_run.h, docs/EXPERIMENT.md "Plans").
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "flags.h"
#include "llctrack/experiment/experiment.h"
#include "llctrack/experiment/experiment_run.h"
#include "llctrack/util/error.h"
#include "llctrack/util/output_guard.h"
#include "llctrack/util/signals.h"
#include "llctrack/util/subprocess.h"

namespace llctrack::tools {
namespace {

namespace fs = std::filesystem;

// Bound of --threads (track's worker threads).
constexpr int kMaxRunThreads = 4096;

struct ExperimentRunArgs {
  std::string out;
  std::string run;  // <clip>/<camera>/<method>
  int threads = 1;
  std::vector<std::string> track_args;
};

// The run's spec from the flags; throws llctrack::Error for a folder that is
// no experiment's, a --run that is not <clip>/<camera>/<method> of one of its
// cameras, or track arguments that name the run's own --out, --threads or
// another method.
ExperimentRunSpec SpecFromArgs(const ExperimentRunArgs& args) {
  ExperimentRunSpec spec;
  spec.experiment = fs::absolute(args.out).lexically_normal();
  if (!fs::exists(spec.experiment / OutputMarkerName("experiment"))) {
    throw Error("--out " + args.out + ": not an experiment folder (no " +
                OutputMarkerName("experiment") + "; llctrack experiment --plan writes one)");
  }
  std::vector<std::string> parts;
  for (size_t start = 0;;) {
    const size_t slash = args.run.find('/', start);
    parts.push_back(args.run.substr(start, slash - start));
    if (slash == std::string::npos) break;
    start = slash + 1;
  }
  for (const std::string& part : parts) {
    if (parts.size() != 3 || part.empty() || part == "." || part == "..") {
      throw Error("--run '" + args.run + "': expected <clip>/<camera>/<method>");
    }
  }
  spec.clip = parts[0];
  spec.camera = parts[1];
  spec.method = parts[2];
  if (!IsExperimentMethod(spec.method)) {
    throw Error("--run '" + args.run + "': unknown method '" + spec.method +
                "' (mht, pf, apf or gplvm-pf, each optionally with -online, or mht-paper)");
  }
  const fs::path camera = spec.ClipDir() / spec.camera / "camera.yaml";
  if (!fs::exists(camera)) {
    ThrowFileError(camera.string(),
                   "no such file: --run names no camera of a clip of the experiment");
  }
  for (size_t i = 0; i < args.track_args.size(); ++i) {
    const std::string& word = args.track_args[i];
    if (word == "--out" || word == "--threads" || word.rfind("--out=", 0) == 0 ||
        word.rfind("--threads=", 0) == 0) {
      throw Error("experiment-run: the track arguments give " + word.substr(0, word.find('=')) +
                  ", which is the run's own (its folder, --threads)");
    }
    // The run's method names its track method ("pf-online": pf, experiment.h).
    if (word == "--method" && (i + 1 == args.track_args.size() ||
                               args.track_args[i + 1] != ExperimentTrackMethod(spec.method))) {
      throw Error("experiment-run: the track arguments' --method is not the run's '" + spec.method +
                  "'");
    }
  }
  spec.track_args = args.track_args;
  spec.threads = args.threads;
  spec.executable = CurrentExecutable().string();
  return spec;
}

void RunExperimentRunCommand(const ExperimentRunArgs& args) {
  const ExperimentRunSpec spec = SpecFromArgs(args);
  // Arguments that track would refuse are the plan line's error, not a failed run.
  std::vector<std::string> words = spec.track_args;
  words.insert(words.end(), {"--threads", "1", "--out", "run"});
  CheckTrackArguments(words, "experiment-run: the track arguments");
  ExperimentRun run;
  if (!TrackAndScoreRun(spec, &run)) ThrowIfStopRequested();
  if (!run.ok) {
    throw CommandFailed("experiment-run " + spec.Name() + ": " + run.error + " (runs/" +
                        spec.Name() + "/failed.json)");
  }
  std::printf("%s: mean %.1f mm over %d frames%s\n", spec.Name().c_str(), run.mean_mm, run.frames,
              run.resumed ? " (finished before)" : "");
}

}  // namespace

void AddExperimentRunCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "experiment-run",
      "One run of an experiment plan (a line of llctrack experiment --plan): track and score "
      "into the run's folder");
  auto args = std::make_shared<ExperimentRunArgs>();
  cmd->add_option("--out", args->out, "the experiment's folder (of llctrack experiment --plan)")
      ->required();
  cmd->add_option("--run", args->run, "the run: <clip>/<camera>/<method>")->required();
  cmd->add_option("--threads", args->threads,
                  "track's worker threads (default: $LLCTRACK_THREADS, else 1)")
      ->envname("LLCTRACK_THREADS")
      ->check(InRange(1, kMaxRunThreads));
  cmd->add_option("track-args", args->track_args,
                  "after --: track's options for the run, without --out and --threads");
  cmd->callback([args] { RunExperimentRunCommand(*args); });
}

}  // namespace llctrack::tools
