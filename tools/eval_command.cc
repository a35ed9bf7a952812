// llctrack eval: the paper's 15-marker error of a track against the truth.
#include <cstdio>
#include <optional>

#include "commands.h"
#include "llctrack/camera/camera.h"
#include "llctrack/eval/error_decomposition.h"
#include "llctrack/eval/marker_error.h"
#include "llctrack/eval/marker_table.h"
#include "llctrack/util/json_io.h"
#include "llctrack/util/output_guard.h"

namespace llctrack::tools {

void AddEvalCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "eval",
      "Per-frame mean 3-D distance (mm) over the 15 body markers, and a summary, on the frames "
      "the truth and the estimate both have (by frame number)");
  struct Args {
    std::string truth, estimate, report, camera;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("--truth", args->truth, "truth_markers.csv (from llctrack synth)")->required();
  cmd->add_option("--estimate", args->estimate, "markers.csv (from llctrack track)")->required();
  cmd->add_option("--report", args->report, "write the summary and per-frame errors as JSON");
  cmd->add_option("--camera", args->camera,
                  "the camera that filmed the track (camera.yaml): also split the pelvis error "
                  "along the viewing ray (depth), across it and vertically, and give the pose's "
                  "own error with the pelvis aligned (report: \"decomposition\")");
  cmd->callback([args] {
    OutputGuard guard(
        "eval",
        {{"--truth", args->truth}, {"--estimate", args->estimate}, {"--camera", args->camera}});
    guard.AddFile("--report", args->report);
    const MarkerTable all_truth = ReadMarkerCsv(args->truth);
    const MarkerTable all_estimate = ReadMarkerCsv(args->estimate);
    std::optional<Camera> camera;
    if (!args->camera.empty()) camera = ReadCameraYaml(args->camera);
    const SharedFrames shared =
        KeepSharedFrames(all_truth, all_estimate, args->truth, args->estimate);
    const MarkerTable& truth = shared.truth;
    const MarkerTable& estimate = shared.estimate;
    const MarkerErrorSummary summary = CompareMarkers(truth, estimate, args->truth, args->estimate);
    std::printf(
        "frames %d  mean %.1f mm  median %.1f mm  p90 %.1f mm  max %.1f mm  >100mm %d  >200mm %d\n",
        summary.frames, summary.mean_mm, summary.median_mm, summary.p90_mm, summary.max_mm,
        summary.frames_over_100mm, summary.frames_over_200mm);
    if (truth.NumFrames() != all_truth.NumFrames() ||
        estimate.NumFrames() != all_estimate.NumFrames()) {
      std::printf("scored the %d frames (%d..%d) both have: the truth has %d, the estimate %d\n",
                  truth.NumFrames(), truth.frames.front(), truth.frames.back(),
                  all_truth.NumFrames(), all_estimate.NumFrames());
    }
    nlohmann::json report = summary.ToJson();
    // "frames" (the scored ones) and per_frame_mm are for these frame numbers.
    report["scored_frames"] = truth.frames;
    report["truth_frames"] = all_truth.NumFrames();
    report["estimate_frames"] = all_estimate.NumFrames();
    if (camera) {
      const ErrorDecomposition d = DecomposeMarkerError(truth, estimate, camera->CenterInWorld(),
                                                        args->truth, args->estimate);
      std::printf(
          "pelvis %.1f mm: along the viewing ray %+.1f (mean |.| %.1f, sd %.1f; + farther), "
          "across %.1f, vertical %+.1f; pose alone (pelvis aligned) %.1f mm, "
          "with the depth right %.1f mm\n",
          d.pelvis_mm, d.along_ray_bias_mm, d.along_ray_mm, d.along_ray_sd_mm, d.across_ray_mm,
          d.vertical_bias_mm, d.pelvis_aligned_mm, d.depth_corrected_mm);
      report["decomposition"] = d.ToJson();
    }
    if (!args->report.empty()) WriteJsonFile(args->report, report);
  });
}

}  // namespace llctrack::tools
