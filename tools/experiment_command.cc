// llctrack experiment: the paper's Fig. 4 comparison in one restartable
// command (layout: include/llctrack/experiment/experiment.h, docs/EXPERIMENT.md).
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "commands.h"
#include "llctrack/experiment/experiment.h"
#include "llctrack/util/error.h"

namespace llctrack::tools {
namespace {

std::vector<std::string> SplitCommas(const std::string& text) {
  std::vector<std::string> parts;
  std::stringstream in(text);
  for (std::string part; std::getline(in, part, ',');) {
    if (!part.empty()) parts.push_back(part);
  }
  return parts;
}

struct ExperimentArgs {
  ExperimentOptions options;
  std::string methods = "mht,pf,apf,gplvm-pf";
  std::string out;
  bool no_smooth = false;
};

void RunExperimentCommand(ExperimentArgs& args) {
  args.options.methods = SplitCommas(args.methods);
  args.options.smooth = !args.no_smooth;
  args.options.log = [](const std::string& line) {
    std::fprintf(stderr, "experiment: %s\n", line.c_str());
  };
  const ExperimentResults results = RunExperiment(args.options, args.out);
  WriteExperimentReports(results, args.out);
  int failed = 0;
  for (const ExperimentRun& run : results.runs) failed += run.ok ? 0 : 1;
  std::printf("%s: %zu runs (%d failed); results.json, summary.md, error_vs_frame.png\n",
              args.out.c_str(), results.runs.size(), failed);
}

}  // namespace

void AddExperimentCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "experiment",
      "Synthesise test clips, track every camera with every method, and compare (Fig. 4)");
  auto args = std::make_shared<ExperimentArgs>();
  ExperimentOptions& options = args->options;
  cmd->add_option("--model", options.model, "model file from llctrack learn")->required();
  cmd->add_option("--mocap", options.clips, "test clips (.amc with .asf beside, or .bvh)")
      ->required();
  cmd->add_option("--methods", args->methods, "comma-separated (default mht,pf,apf,gplvm-pf)");
  cmd->add_option("--cameras", options.cameras, "synthetic cameras per clip (default 4)");
  cmd->add_option("--frames", options.frames, "only the first N frames of each clip");
  cmd->add_option("--long", options.long_frames,
                  "add a chained walk of each subject's clips of at least N frames (e.g. 600)")
      ->expected(0, 1)
      ->default_str("600");
  cmd->add_option("--seed", options.seed, "seed of synth and track (default 1)");
  cmd->add_option("--jobs", options.jobs, "runs in parallel (default: one per core)");
  cmd->add_option("--likelihood", options.likelihood, "raster or analytic (track's default)");
  cmd->add_option("--resolution", options.resolution, "likelihood resolution (track's default)");
  cmd->add_flag("--no-smooth", args->no_smooth,
                "track with --no-smooth: the trackers' own per-frame pelvis, without smoothing the "
                "trajectory after tracking");
  cmd->add_option("--out", args->out, "output folder; rerun to resume")->required();
  cmd->callback([args] { RunExperimentCommand(*args); });
}

}  // namespace llctrack::tools
