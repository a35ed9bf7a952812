// llctrack eval: the paper's 15-marker error of a track against the truth.
#include <cstdio>

#include "commands.h"
#include "llctrack/eval/marker_error.h"
#include "llctrack/eval/marker_table.h"
#include "llctrack/util/json_io.h"

namespace llctrack::tools {

void AddEvalCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "eval", "Per-frame mean 3-D distance (mm) over the 15 body markers, and a summary");
  struct Args {
    std::string truth, estimate, report;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("--truth", args->truth, "truth_markers.csv (from llctrack synth)")->required();
  cmd->add_option("--estimate", args->estimate, "markers.csv (from llctrack track)")->required();
  cmd->add_option("--report", args->report, "write the summary and per-frame errors as JSON");
  cmd->callback([args] {
    const MarkerTable truth = ReadMarkerCsv(args->truth);
    const MarkerTable estimate = ReadMarkerCsv(args->estimate);
    const MarkerErrorSummary summary = CompareMarkers(truth, estimate, args->truth, args->estimate);
    std::printf("frames %d  mean %.1f mm  median %.1f mm  p90 %.1f mm  max %.1f mm  >100mm %d  >200mm %d\n",
                summary.frames, summary.mean_mm, summary.median_mm, summary.p90_mm, summary.max_mm,
                summary.frames_over_100mm, summary.frames_over_200mm);
    if (!args->report.empty()) WriteJsonFile(args->report, summary.ToJson());
  });
}

}  // namespace llctrack::tools
