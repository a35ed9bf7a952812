// llctrack camera-import: a calibration from another toolkit as camera.yaml.
#include <cstdio>

#include "commands.h"
#include "llctrack/camera/camera.h"
#include "llctrack/camera/tsai_import.h"
#include "llctrack/eval/person_boxes.h"
#include "llctrack/util/error.h"
#include "llctrack/util/output_guard.h"

namespace llctrack::tools {

void AddCameraImportCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "camera-import",
      "Convert a Tsai calibration (PETS 2009 XML) to camera.yaml: our Y-up world, OpenCV "
      "distortion fitted to Tsai's, and the ground plane");
  struct Args {
    std::string tsai, out, check_boxes;
    double person_height_mm = 1700.0;
    TsaiImportOptions options;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("--tsai", args->tsai, "Tsai calibration XML (PETS 2009 View_*.xml)")->required();
  cmd->add_option("--out", args->out, "camera.yaml to write (docs/formats/camera.md)")->required();
  cmd->add_option("--fit-step", args->options.fit_grid_step_px,
                  "pixel spacing of the grid on which the distortion is fitted")
      ->capture_default_str();
  cmd->add_option("--check-boxes", args->check_boxes,
                  "PETS box annotations (XML): compare each box's height with that of a person "
                  "of --person-height standing at its foot point");
  cmd->add_option("--person-height", args->person_height_mm,
                  "the person's height for --check-boxes, mm")
      ->capture_default_str();
  cmd->callback([args, cmd] {
    if (cmd->count("--person-height") > 0 && args->check_boxes.empty()) {
      throw Error(
          "--person-height: only with --check-boxes (the height the boxes are checked "
          "against)");
    }
    std::string problem;
    if (!args->options.Check(&problem)) throw Error("--fit-step: " + problem);
    if (!(args->person_height_mm > 0.0 && args->person_height_mm < 3000.0)) {
      throw Error("--person-height must be in (0, 3000) mm");
    }
    OutputGuard guard("camera-import",
                      {{"--tsai", args->tsai}, {"--check-boxes", args->check_boxes}});
    guard.AddFile("--out", args->out);
    // Read before the camera is written, so a bad box file leaves no --out.
    const std::vector<PersonBox> boxes =
        args->check_boxes.empty() ? std::vector<PersonBox>() : ReadPersonBoxes(args->check_boxes);
    const TsaiCamera tsai = ReadTsaiXml(args->tsai);
    TsaiImportSummary summary;
    const Camera camera = CameraFromTsai(tsai, args->tsai, args->options, &summary);
    WriteCameraYaml(args->out, camera);
    const Eigen::Vector3d center = camera.CenterInWorld();
    std::printf(
        "%s: %dx%d, fx %.2f fy %.2f px, camera %.0f mm above the ground; distortion k1 %.5f "
        "k2 %.5f k3 %.5f fitted to Tsai's kappa1 over %d pixels: RMS %.4f px, max %.4f px\n",
        args->out.c_str(), camera.width, camera.height, camera.K(0, 0), camera.K(1, 1), center.y(),
        camera.distortion[0], camera.distortion[1], camera.distortion[4], summary.fit_samples,
        summary.fit_rms_px, summary.fit_max_px);
    if (!args->check_boxes.empty()) {
      const BoxHeightCheck check = CheckBoxHeights(camera, boxes, args->person_height_mm);
      std::printf(
          "%s: %d boxes, a %.0f mm person at the foot point minus the box height: median "
          "%+.2f px, mean |.| %.2f px, 10%%-90%% [%+.2f, %+.2f] px, median ratio %.3f\n",
          args->check_boxes.c_str(), check.boxes, args->person_height_mm, check.median_error_px,
          check.mean_abs_error_px, check.p10_error_px, check.p90_error_px, check.median_ratio);
    }
  });
}

}  // namespace llctrack::tools
