// llctrack experiment: the paper's Fig. 4 comparison in one restartable
// command (layout: include/llctrack/experiment/experiment.h, docs/EXPERIMENT.md).
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "commands.h"
#include "flags.h"
#include "guarded_inputs.h"
#include "llctrack/experiment/cross_subject.h"
#include "llctrack/experiment/experiment.h"
#include "llctrack/util/atomic_file.h"
#include "llctrack/util/error.h"
#include "llctrack/util/output_guard.h"
#include "llctrack/util/subprocess.h"

namespace llctrack::tools {
namespace {

// The items of a comma-separated list given as `flag`; throws llctrack::Error
// for an empty item ("mht,,pf", "1,") or one given twice (two runs would
// share one folder).
std::vector<std::string> SplitCommas(const std::string& text, const std::string& flag) {
  std::vector<std::string> parts;
  size_t begin = 0;
  while (true) {
    const size_t comma = text.find(',', begin);
    const std::string part = text.substr(begin, comma == std::string::npos ? comma : comma - begin);
    if (part.empty()) {
      throw Error(flag + ": expected a comma-separated list without empty items, got '" + text +
                  "'");
    }
    if (std::find(parts.begin(), parts.end(), part) != parts.end())
      throw Error(flag + ": '" + part + "' is given twice in '" + text + "'");
    parts.push_back(part);
    if (comma == std::string::npos) return parts;
    begin = comma + 1;
  }
}

struct ExperimentArgs {
  ExperimentOptions options;
  std::string methods = "mht,pf,apf,gplvm-pf";
  std::string out;
  bool no_smooth = false;
  // --cross-subject and its options (experiment/cross_subject.h).
  bool cross_subject = false, quick = false, known_body = false;
  double person_height_mm = 1700;
  bool person_height_given = false;
  std::string seeds;       // comma-separated; empty: 1,2,3 (quick: 1)
  std::string learn_args;  // space-separated, passed to every learn
  std::string track_args;  // space-separated, passed to every track
  std::string command;
  std::string plan;  // --plan: write the runs to this file instead of running them
};

// Writes the plan's lines to args.plan (atomically) and says what to do next;
// fails (exit 1) after writing when a clip's synth failed.
void WritePlan(const ExperimentArgs& args, const ExperimentPlan& plan) {
  std::string text;
  for (const std::string& line : plan.lines) text += line + "\n";
  WriteFileAtomically(args.plan, text);
  std::printf(
      "%s: %zu of %d runs to do (%d finished); run its lines (e.g. parallel < %s), then this "
      "command without --plan collects the results\n",
      args.plan.c_str(), plan.lines.size(), plan.runs, plan.finished, args.plan.c_str());
  if (!plan.failed_clips.empty()) {
    std::string clips;
    for (const std::string& clip : plan.failed_clips) clips += (clips.empty() ? "" : "; ") + clip;
    throw CommandFailed("experiment --plan: synth failed, so the plan leaves out the runs of " +
                        clips);
  }
}

// This process's command line (/proc/self/cmdline), words joined by spaces,
// the program as "llctrack".
std::string CommandLine() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::string line = "llctrack";
  const size_t first = all.find('\0');
  if (first == std::string::npos) return line;
  for (char c : all.substr(first)) line += c == '\0' ? ' ' : c;
  while (!line.empty() && line.back() == ' ') line.pop_back();
  return line;
}

// Checks `words` as options that --track-args (named `flag`) adds to every
// run's track: track's own flags, none of those the experiment sets per run
// (inputs, outputs, method, seed, body, threads, likelihood, resolution,
// frames, smoothing, online). Throws llctrack::Error "FLAG: ..." otherwise.
void CheckExperimentTrackArguments(const std::vector<std::string>& words, const std::string& flag) {
  static const std::set<std::string> per_run = {
      "--model",         "--video",       "--camera",     "--background",  "--subject",
      "--init",          "--out",         "--method",     "--seed",        "--skeleton",
      "--person-height", "--threads",     "--likelihood", "--resolution",  "--no-smooth",
      "--online",        "--mht-variant", "--frames",     "--start-frame", "--gplvm"};
  for (const std::string& word : words) {
    const std::string name = word.substr(0, word.find('='));
    if (per_run.count(name)) {
      throw Error(flag + ": " + name +
                  " is not an option here (the experiment sets it for each run, or has a flag "
                  "of its own)");
    }
  }
  std::vector<std::string> argv = words;
  argv.insert(argv.end(), {"--model", "x.json", "--video", "x.mp4", "--camera", "x.yaml", "--init",
                           "x.json", "--out", "x"});
  CheckTrackArguments(argv, flag);
}

// --track-args's words, checked (CheckExperimentTrackArguments).
std::vector<std::string> TrackArgumentWords(const std::string& text) {
  std::vector<std::string> words;
  std::istringstream in(text);
  for (std::string word; in >> word;) words.push_back(word);
  CheckExperimentTrackArguments(words, "--track-args");
  return words;
}

std::vector<std::uint64_t> ParseSeeds(const std::string& text) {
  std::vector<std::uint64_t> seeds;
  const std::string why =
      "--seeds: expected comma-separated integers from 0 to 18446744073709551615, got '" + text +
      "'";
  for (const std::string& part : SplitCommas(text, "--seeds")) {
    // Digits only: std::stoull would wrap "-1" to 2^64 - 1.
    if (part.find_first_not_of("0123456789") != std::string::npos) throw Error(why);
    try {
      seeds.push_back(std::stoull(part));
    } catch (const std::exception&) {
      throw Error(why);
    }
  }
  if (seeds.empty()) throw Error(why);
  return seeds;
}

void RunCrossSubjectCommand(ExperimentArgs& args) {
  if (!args.options.model.empty())
    throw Error("--model: not used with --cross-subject, which learns one model per person");
  if (args.options.long_frames > 0) throw Error("--long: not available with --cross-subject");
  if (args.no_smooth) throw Error("--no-smooth: not available with --cross-subject");
  if (args.known_body && args.person_height_given) {
    throw Error("--person-height: not used with --known-body (the runs track the true body)");
  }
  CrossSubjectOptions options;
  options.clips = args.options.clips;
  options.methods = SplitCommas(args.methods, "--methods");
  options.cameras = args.options.cameras;
  options.frames = args.options.frames;
  options.jobs = args.options.jobs;
  options.likelihood = args.options.likelihood;
  options.resolution = args.options.resolution;
  options.known_body = args.known_body;
  options.person_height_mm = args.person_height_mm;
  if (args.quick) UseQuickSubset(&options);
  if (!args.seeds.empty()) options.seeds = ParseSeeds(args.seeds);
  std::istringstream words(args.learn_args);
  for (std::string word; words >> word;) options.learn_args.push_back(word);
  CheckLearnArguments(options.learn_args, "--learn-args");
  options.track_args = TrackArgumentWords(args.track_args);
  std::vector<GuardedInput> inputs;
  for (const std::string& clip : options.clips) AddMocapInput("--mocap", clip, &inputs);
  OutputGuard guard("experiment", inputs);
  // folds/: folders of an llctrack from before the marker.
  guard.AddFolder("--out", args.out, {"folds"});
  guard.AddFile("--plan", args.plan);
  CheckCrossSubjectPlan(options);
  options.command = args.command;
  options.provenance = ProvenanceJson();
  options.log = [](const std::string& line) {
    std::fprintf(stderr, "experiment: %s\n", line.c_str());
  };
  if (!args.plan.empty()) return WritePlan(args, PlanCrossSubject(options, args.out));
  const CrossSubjectResults results = RunCrossSubject(options, args.out);
  WriteCrossSubjectReports(options, results, args.out);
  size_t runs = 0, failed = 0;
  for (const CrossSubjectFold& fold : results.folds) {
    for (const ExperimentRun& run : fold.results.runs) failed += run.ok ? 0 : 1;
    runs += fold.results.runs.size();
  }
  std::printf("%s: %zu folds x seeds, %zu runs (%zu failed); results.json, summary.md\n",
              args.out.c_str(), results.folds.size(), runs, failed);
  if (failed > 0) {
    throw CommandFailed("experiment --cross-subject: " + std::to_string(failed) + " of " +
                        std::to_string(runs) + " runs failed (listed in " + args.out +
                        "/summary.md; each run's log.txt under folds/ says why)");
  }
}

void RunExperimentCommand(ExperimentArgs& args) {
  if (args.cross_subject) return RunCrossSubjectCommand(args);
  if (args.quick || args.known_body || !args.seeds.empty() || !args.learn_args.empty() ||
      args.person_height_given) {
    throw Error(
        "experiment: --quick, --known-body, --person-height, --seeds and --learn-args need "
        "--cross-subject");
  }
  args.options.methods = SplitCommas(args.methods, "--methods");
  args.options.smooth = !args.no_smooth;
  args.options.extra_track_args = TrackArgumentWords(args.track_args);
  std::vector<GuardedInput> inputs = {{"--model", args.options.model}};
  for (const std::string& clip : args.options.clips) AddMocapInput("--mocap", clip, &inputs);
  OutputGuard guard("experiment", inputs);
  // experiment.json: folders of an llctrack from before the marker.
  guard.AddFolder("--out", args.out, {"experiment.json"});
  guard.AddFile("--plan", args.plan);
  args.options.log = [](const std::string& line) {
    std::fprintf(stderr, "experiment: %s\n", line.c_str());
  };
  args.options.command = args.command;
  args.options.provenance = ProvenanceJson();
  if (!args.plan.empty()) return WritePlan(args, PlanExperiment(args.options, args.out));
  const ExperimentResults results = RunExperiment(args.options, args.out);
  WriteExperimentReports(results, args.out);
  int failed = 0;
  for (const ExperimentRun& run : results.runs) failed += run.ok ? 0 : 1;
  std::printf("%s: %zu runs (%d failed); results.json, summary.md, error_vs_frame.png\n",
              args.out.c_str(), results.runs.size(), failed);
  if (failed > 0) {
    throw CommandFailed("experiment: " + std::to_string(failed) + " of " +
                        std::to_string(results.runs.size()) + " runs failed (listed in " +
                        args.out + "/summary.md; each run's log.txt says why)");
  }
}

}  // namespace

void AddExperimentCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "experiment",
      "Synthesise test clips, track every camera with every method, and compare (Fig. 4)");
  auto args = std::make_shared<ExperimentArgs>();
  ExperimentOptions& options = args->options;
  cmd->add_option("--model", options.model,
                  "model file from llctrack learn (not with --cross-subject, which learns one "
                  "per person)");
  cmd->add_option("--mocap", options.clips, "test clips (.amc with .asf beside, or .bvh)")
      ->required();
  cmd->add_option("--methods", args->methods,
                  "comma-separated (default mht,pf,apf,gplvm-pf); each may end in -online "
                  "(track --online), and mht-paper is track --mht-variant paper");
  cmd->add_option("--cameras", options.cameras, "synthetic cameras per clip (default 4)")
      ->check(InRange(1, kMaxExperimentCameras));
  cmd->add_option("--frames", options.frames, "only the first N frames of each clip")
      ->check(InRange(0, 1000000));
  cmd->add_option("--long", options.long_frames,
                  "add a chained walk of each subject's clips of at least N frames (e.g. 600)")
      ->expected(0, 1)
      ->default_str("600")
      ->check(InRange(0, 1000000));
  cmd->add_option("--seed", options.seed, "seed of synth and track (default 1)")
      ->check(SeedValue());
  cmd->add_option("--jobs", options.jobs, "runs in parallel (default: one per core)")
      ->check(InRange(0, kMaxExperimentJobs));
  cmd->add_option("--likelihood", options.likelihood, "raster or analytic (track's default)");
  cmd->add_option("--resolution", options.resolution, "likelihood resolution (track's default)");
  cmd->add_flag("--no-smooth", args->no_smooth,
                "track with --no-smooth: the trackers' own per-frame pelvis, without smoothing the "
                "trajectory after tracking");
  cmd->add_flag("--cross-subject", args->cross_subject,
                "group the clips by person; track each person with a model learned from the "
                "others (seeds 1,2,3)");
  cmd->add_flag("--quick", args->quick,
                "with --cross-subject: the development subset (3 clips per person, 2 cameras, "
                "seed 1)");
  cmd->add_flag("--known-body", args->known_body,
                "with --cross-subject: track with the true skeleton and radii (default: the body "
                "estimated from --person-height)");
  cmd->add_option("--person-height", args->person_height_mm,
                  "with --cross-subject: the height (mm) track's body estimate starts from "
                  "(default 1700)")
      ->check(InRange(500.0, 2500.0));
  cmd->add_option("--seeds", args->seeds, "with --cross-subject: comma-separated seeds");
  cmd->add_option(
      "--learn-args", args->learn_args,
      "with --cross-subject: options for every learn, e.g. --learn-args=\"--factors 5\"");
  cmd->add_option("--track-args", args->track_args,
                  "options for every run's track, e.g. --track-args=\"--mht-modes 5\" (not "
                  "those the experiment sets per run: inputs, --out, --method, --seed, the body, "
                  "--threads, --likelihood, --resolution, --frames, smoothing, online)");
  cmd->add_option("--plan", args->plan,
                  "do everything up to the runs, then write FILE: one shell command per run still "
                  "to do (for GNU parallel, a Slurm array); rerun without --plan to collect")
      ->type_name("FILE");
  cmd->add_option("--out", args->out, "output folder; rerun to resume")->required();
  cmd->callback([args, cmd] {
    args->person_height_given = cmd->count("--person-height") > 0;
    args->command = CommandLine();
    RunExperimentCommand(*args);
  });
}

}  // namespace llctrack::tools
