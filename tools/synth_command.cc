// llctrack synth: film a mocap clip with virtual cameras, with ground truth
// (output layout: docs/formats/synth.md).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "flags.h"
#include "guarded_inputs.h"
#include "llctrack/camera/camera.h"
#include "llctrack/mocap/asf_amc.h"
#include "llctrack/mocap/chain_walks.h"
#include "llctrack/synth/synthesize.h"
#include "llctrack/util/error.h"
#include "llctrack/util/output_guard.h"

namespace llctrack::tools {

namespace {

// Bounds of the flags: more cameras than a studio rig, longer than an hour.
constexpr int kMaxCameras = 64;
constexpr int kMaxFrames = 1000000;

struct SynthArgs {
  std::string mocap, out, asf;
  std::vector<std::string> concat;  // clips to chain into one walk
  ChainOptions chain;
  int num_cameras = 4;
  std::vector<std::string> camera_files;
  double fps = 30.0;
  int width = 640, height = 480;
  double fov_deg = 55.0;
  std::uint64_t seed = 1;
  bool motion_blur = false, shadow = false;
  int frames = 0;
};

// Given cameras are named after their file's stem (their folder name).
std::vector<Camera> ReadCameras(const std::vector<std::string>& files) {
  std::vector<Camera> cameras;
  for (const std::string& file : files) {
    Camera camera = ReadCameraYaml(file);
    camera.name = std::filesystem::path(file).stem().string();
    cameras.push_back(camera);
  }
  return cameras;
}

std::vector<GuardedInput> SynthInputs(const SynthArgs& args) {
  std::vector<GuardedInput> inputs = {{"--asf", args.asf}};
  if (!args.mocap.empty()) AddMocapInput("--mocap", args.mocap, &inputs);
  for (const std::string& clip : args.concat) AddMocapInput("--concat", clip, &inputs);
  for (const std::string& camera : args.camera_files) inputs.push_back({"--camera", camera});
  return inputs;
}

void RunSynth(const SynthArgs& args) {
  if (args.mocap.empty() == args.concat.empty())
    throw Error("synth: give either --mocap CLIP or --concat CLIP...");
  if (args.camera_files.size() > static_cast<size_t>(kMaxCameras))
    throw Error("--camera: at most " + std::to_string(kMaxCameras) + " cameras");
  OutputGuard guard("synth", SynthInputs(args));
  guard.AddFolder("--out", args.out);
  SynthOptions options;
  options.fps = args.fps;
  options.rig.num_cameras = args.num_cameras;
  options.rig.width = args.width;
  options.rig.height = args.height;
  options.rig.horizontal_fov_deg = args.fov_deg;
  options.cameras = ReadCameras(args.camera_files);
  for (size_t i = 0; i < options.cameras.size(); ++i) {
    for (size_t j = 0; j < i; ++j) {
      if (options.cameras[i].name == options.cameras[j].name) {
        throw Error("--camera " + args.camera_files[i] + ": has the file name '" +
                    options.cameras[i].name + "' of " + args.camera_files[j] +
                    " (each camera's folder in the clip is named after its file)");
      }
    }
  }
  options.seed = args.seed;
  options.motion_blur = args.motion_blur;
  options.shadow = args.shadow;
  options.max_frames = args.frames;
  options.progress = [](int camera, int frame, int count) {
    ShowProgress("synth: camera " + std::to_string(camera) + ": frame " +
                     std::to_string(frame + 1) + "/" + std::to_string(count),
                 frame + 1 == count);
  };
  options.warning = [](const std::string& message) {
    std::fprintf(stderr, "synth: %s\n", message.c_str());
  };
  SynthSummary summary;
  if (!args.concat.empty()) {
    MotionReadOptions read;
    read.asf_path = args.asf;
    ChainOptions chain = args.chain;
    chain.fps = args.fps;  // chained at the video rate: the truth is the walk itself
    const Motion walk = ReadAndChainWalks(args.concat, read, chain, &options.chain);
    options.source_clips = args.concat;
    // There is no one .amc to find the .asf beside: name it, for `llctrack track`.
    options.asf_path = args.asf.empty() && HasAmcExtension(args.concat.front())
                           ? FindAsfForAmc(args.concat.front())
                           : args.asf;
    std::fprintf(stderr, "synth: %zu clips chained into %d frames (%zu pieces, area %.1f m wide)\n",
                 args.concat.size(), walk.NumFrames(), options.chain.segments.size(),
                 2e-3 * options.chain.area_half_size_mm);
    summary = SynthesizeClip(walk, options, args.out);
  } else {
    summary = SynthesizeMocapFile(args.mocap, args.asf, options, args.out);
  }
  std::printf("%s: %zu cameras, %d frames at %g fps\n", args.out.c_str(),
              summary.camera_folders.size(), summary.num_frames, args.fps);
}

}  // namespace

void AddSynthCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "synth", "Render a mocap clip (BVH or ASF/AMC) as camera videos with ground truth");
  auto args = std::make_shared<SynthArgs>();
  auto* mocap = cmd->add_option("--mocap", args->mocap,
                                "motion clip: .bvh, or .amc (its .asf found beside it)");
  auto* concat = cmd->add_option("--concat", args->concat,
                                 "clips of one subject chained into one long walk around a "
                                 "square (instead of --mocap; see docs/formats/synth.md)");
  concat->excludes(mocap);
  auto* min_frames = cmd->add_option("--min-frames", args->chain.min_frames,
                                     "with --concat: cycle through the clips until the walk has at "
                                     "least N frames (0: each once)")
                         ->check(InRange(0, kMaxFrames));
  auto* transition = cmd->add_option("--transition", args->chain.transition_s,
                                     "with --concat: blend time at each junction, s (0.4)")
                         ->check(InRange(0.0, 10.0));
  auto* turn = cmd->add_option("--turn", args->chain.turn_deg,
                               "with --concat: preferred turn at each junction, deg, + = left (90)")
                   ->check(InRange(-180.0, 180.0));
  auto* area = cmd->add_option("--area", args->chain.area_half_size_mm,
                               "with --concat: half-size of the square walked in, mm (0: auto)")
                   ->check(InRange(0.0, 1e5));
  for (CLI::Option* option : {min_frames, transition, turn, area}) option->needs(concat);
  cmd->add_option("--out", args->out, "output folder (replaced atomically)")->required();
  cmd->add_option("--asf", args->asf, "ASF skeleton for .amc clips");
  auto* count = cmd->add_option("--cameras", args->num_cameras,
                                "number of cameras placed around the walk (default 4)")
                    ->check(InRange(1, kMaxCameras));
  auto* given =
      cmd->add_option("--camera", args->camera_files,
                      "camera.yaml to film with instead (repeatable; folder = file stem)");
  cmd->add_option("--fps", args->fps, "video frame rate (default 30)")->check(InRange(1.0, 1000.0));
  auto* width = cmd->add_option("--width", args->width, "image width of placed cameras (640)")
                    ->check(InRange(16, 8192));
  auto* height = cmd->add_option("--height", args->height, "image height of placed cameras (480)")
                     ->check(InRange(16, 8192));
  auto* fov = cmd->add_option("--fov", args->fov_deg,
                              "horizontal field of view of placed cameras, degrees (55)")
                  ->check(InRange(1.0, 170.0));
  given->excludes(count)->excludes(width)->excludes(height)->excludes(fov);
  cmd->add_option("--seed", args->seed, "seed of every random choice (default 1)")
      ->check(SeedValue());
  cmd->add_flag("--motion-blur", args->motion_blur, "average sub-frames over the shutter time");
  cmd->add_flag("--shadow", args->shadow, "draw a soft shadow of the person on the ground");
  cmd->add_option("--frames", args->frames, "render only the first N video frames")
      ->check(InRange(0, kMaxFrames));
  cmd->callback([args] { RunSynth(*args); });
}

}  // namespace llctrack::tools
