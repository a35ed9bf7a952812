// llctrack track: track the 3-D pose in a video (output layout:
// docs/formats/track.md). Flags only, bound to TrackOptions; the work is
// TrackVideo (include/llctrack/track/track_pipeline.h).
#include <tbb/global_control.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "commands.h"
#include "flags.h"
#include "guarded_inputs.h"
#include "llctrack/body/body_model.h"
#include "llctrack/body/init_pose.h"
#include "llctrack/body/subject.h"
#include "llctrack/camera/body_in_view.h"
#include "llctrack/camera/camera.h"
#include "llctrack/eval/person_boxes.h"
#include "llctrack/mocap/asf_amc.h"
#include "llctrack/mocap/motion_io.h"
#include "llctrack/render/gl_context.h"
#include "llctrack/synth/clip_manifest.h"
#include "llctrack/track/track_options.h"
#include "llctrack/track/track_pipeline.h"
#include "llctrack/track/track_writer.h"
#include "llctrack/track/tracking_model.h"
#include "llctrack/util/error.h"
#include "llctrack/util/json_io.h"
#include "llctrack/util/output_guard.h"
#include "llctrack/util/video_io.h"
#include "track_args.h"

namespace llctrack::tools {
namespace {

namespace fs = std::filesystem;

// Flags that the other flags make unused: refused, not ignored.
void CheckUnusedFlags(const TrackArgs& args) {
  if (args.fov_given && args.camera != "auto") {
    throw Error("--fov: only with --camera auto (a calibrated camera has its own focal length)");
  }
  if (args.person_height_given && !args.subject.empty() && args.camera != "auto") {
    throw Error(
        "--person-height: not used with --subject and a calibrated --camera (the body "
        "is the subject's; the height starts the body estimate without --subject, and "
        "scales the camera estimate of --camera auto)");
  }
  if (!args.body_estimation_flag.empty() && !args.subject.empty()) {
    throw Error(args.body_estimation_flag +
                ": not used with --subject (it shapes the body estimated without one; the "
                "subject's body is tracked as given)");
  }
  if (args.person_margin_given && args.person_box.empty() && args.boxes.empty()) {
    throw Error("--person-margin: needs a person box (--person-box, or --boxes and --person)");
  }
  if (args.person_box_weight_given && args.person_box.empty() && args.boxes.empty()) {
    throw Error("--person-box-weight: needs a person box (--person-box, or --boxes and --person)");
  }
  if (args.suppress_shadows && args.keep_shadows) {
    throw Error("--suppress-shadows and --keep-shadows: give one or neither");
  }
  if (args.options.frame.likelihood_options.analytic_model != AnalyticModel::kExact &&
      args.options.frame.likelihood != "analytic") {
    throw Error("--analytic-model: only with --likelihood analytic");
  }
  if (args.noise_scale && args.options.method == TrackMethod::kMht) {
    throw Error("--noise-scale: only for a particle filter (--method pf, apf or gplvm-pf)");
  }
}

// A synthetic clip's manifest.json (beside subject.json) names the mocap
// it was made from; its ASF is the subject's skeleton. "" without a
// manifest; a malformed manifest throws llctrack::Error naming it.
std::string SkeletonFromManifest(const std::string& subject_path) {
  const fs::path manifest_path = fs::path(subject_path).parent_path() / kClipManifestFile;
  if (!fs::exists(manifest_path)) return "";
  const ClipSource source = ReadClipManifest(manifest_path.string()).source;
  std::string asf = source.asf;
  if (asf.empty() && fs::path(source.mocap).extension() == ".amc")
    asf = FindAsfForAmc(source.mocap);
  if (asf.empty() && fs::path(source.mocap).extension() == ".bvh") asf = source.mocap;
  for (const fs::path& candidate : {fs::path(asf), manifest_path.parent_path() / asf}) {
    if (!asf.empty() && fs::exists(candidate)) return candidate.string();
  }
  return "";
}

// The subject's skeleton: --skeleton (an .asf, or any mocap file whose
// skeleton is taken), else the one the clip's manifest names.
Skeleton ReadSubjectSkeleton(const TrackArgs& args) {
  std::string path = args.skeleton;
  if (path.empty()) path = SkeletonFromManifest(args.subject);
  if (path.empty()) {
    throw Error(
        "track: --skeleton is needed (the subject's .asf, or a mocap file on the subject's "
        "skeleton): no manifest.json beside " +
        args.subject + " names one");
  }
  if (fs::path(path).extension() == ".asf" || fs::path(path).extension() == ".ASF") {
    return ReadAsf(path);
  }
  return ReadMotionFile(path).skeleton;
}

// `tracked` frames of `total` so far, `elapsed_s` since this pass began.
void PrintProgress(const FrameResult& frame, int tracked, int total, double elapsed_s) {
  const double fps = elapsed_s > 0 ? tracked / elapsed_s : 0.0;
  char text[160];
  std::snprintf(text, sizeof(text), "track%s: frame %d/%d  %.1f frames/s  cost %.3f%s   ",
                frame.guided ? " (heading-guided)" : "", tracked, total, fps, frame.cost,
                frame.person_absent ? "  (person absent)" : "");
  ShowProgress(text, tracked == total);
}

// "x,y,w,h" (pixels, w and h > 0) as a box; throws llctrack::Error naming --person-box.
cv::Rect2d ParsePersonBox(const std::string& text) {
  std::vector<double> values;
  std::stringstream stream(text);
  bool numbers = true;
  for (std::string item; std::getline(stream, item, ',');) {
    size_t used = 0;
    // Decimal only: std::stod also reads hexadecimal ("0x10") and "inf".
    numbers =
        numbers && !item.empty() && item.find_first_not_of("0123456789+-.eE") == std::string::npos;
    try {
      values.push_back(std::stod(item, &used));
    } catch (const std::exception&) {
      numbers = false;
    }
    numbers = numbers && used == item.size() && std::isfinite(values.back());
  }
  if (!numbers || values.size() != 4 || text.empty() || text.back() == ',' ||
      !(values[2] > 0 && values[3] > 0)) {
    throw Error("--person-box " + text +
                ": expected x,y,w,h in pixels (four numbers, w and h > 0)");
  }
  return cv::Rect2d(values[0], values[1], values[2], values[3]);
}

// The start frame and the person's box in it from --start-frame,
// --person-box or --boxes/--person (the box file read for the start frame
// only; without --start-frame, the person's first annotated frame).
void ApplyPersonFlags(const TrackArgs& args, TrackOptions* options) {
  if (!args.person_box.empty() && !args.boxes.empty()) {
    throw Error("--person-box and --boxes exclude each other");
  }
  if (args.boxes.empty() != !args.person.has_value()) {
    throw Error("--boxes and --person go together (the box file and the person's id in it)");
  }
  options->start_frame = args.start_frame.value_or(0);
  if (!args.person_box.empty()) options->person.start_box_px = ParsePersonBox(args.person_box);
  if (args.boxes.empty()) return;
  const std::vector<PersonBox> boxes = ReadPersonBoxes(args.boxes);
  std::optional<PersonBox> first;
  for (const PersonBox& box : boxes) {
    if (box.person != *args.person) continue;
    if (args.start_frame ? box.frame == *args.start_frame : (!first || box.frame < first->frame))
      first = box;
  }
  if (!first) {
    throw Error("--boxes " + args.boxes + ": person " + std::to_string(*args.person) +
                " has no box" +
                (args.start_frame ? " in frame " + std::to_string(*args.start_frame) : ""));
  }
  options->start_frame = first->frame;
  options->person.start_box_px =
      cv::Rect2d(first->center_x_px - first->width_px / 2,
                 first->center_y_px - first->height_px / 2, first->width_px, first->height_px);
}

// The start box (--person-box, or --boxes' box of the start frame) must
// mark a person who can be tracked in the video's frames: its centre inside
// the image, at least kMinBodyHeightPx tall and 2 px wide, at most twice the
// frames' size.
void CheckPersonBoxInImage(const TrackArgs& args, const TrackOptions& options) {
  if (!options.person.start_box_px) return;
  const cv::Rect2d& box = *options.person.start_box_px;
  cv::VideoCapture video = OpenVideo(args.video);
  const double width = video.get(cv::CAP_PROP_FRAME_WIDTH);
  const double height = video.get(cv::CAP_PROP_FRAME_HEIGHT);
  const std::string what = args.person_box.empty()
                               ? "--boxes " + args.boxes + ": person " +
                                     std::to_string(args.person.value_or(0)) + "'s box in frame " +
                                     std::to_string(options.start_frame)
                               : "--person-box " + args.person_box;
  const double cx = box.x + box.width / 2, cy = box.y + box.height / 2;
  if (!(cx >= 0 && cx <= width && cy >= 0 && cy <= height)) {
    std::ostringstream text;
    text << what << ": the box's centre (" << cx << ", " << cy << ") px lies outside the " << width
         << "x" << height << " frames of " << args.video;
    throw Error(text.str());
  }
  if (!(box.width <= 2 * width && box.height <= 2 * height)) {
    std::ostringstream text;
    text << what << ": a box of " << box.width << "x" << box.height
         << " px is larger than twice the " << width << "x" << height << " frames of "
         << args.video;
    throw Error(text.str());
  }
  if (!(box.height >= kMinBodyHeightPx && box.width >= 2)) {
    std::ostringstream text;
    text << what << ": a box of " << box.width << "x" << box.height
         << " px is too small to hold a person to track (at least 2 px wide and "
         << kMinBodyHeightPx << " px tall)";
    throw Error(text.str());
  }
}

// A still image as --video (FFmpeg reads it as a video of one frame) only
// with an explicit --frames 1, a --background and a calibrated --camera:
// a background learned from that one frame, or a camera estimated from it,
// would be the person's own silhouette.
void CheckStillImage(const TrackArgs& args, const TrackOptions& options) {
  const std::string format = StillImageFormat(args.video);
  if (format.empty()) return;
  const std::string what = "--video " + args.video + ": is a still image (" + format + ")";
  if (options.max_frames != 1) {
    throw Error(what +
                ", not a video; give a video file (ffmpeg -framerate 25 -i frame_%04d.png "
                "video.mp4 makes one of numbered images), or --frames 1 to track this one image");
  }
  if (args.background.empty()) {
    throw Error(what +
                ": tracking it needs --background (no background can be learned from "
                "one image)");
  }
  if (args.camera == "auto") {
    throw Error(what +
                ": tracking it needs a calibrated --camera FILE (--camera auto is "
                "estimated from the silhouettes of many frames)");
  }
}

// Every file track reads, and the manifest and skeleton it finds beside
// the subject.
std::vector<GuardedInput> TrackInputs(const TrackArgs& args) {
  std::vector<GuardedInput> inputs = {
      {"--model", args.model},
      {"--video", args.video},
      {"--camera", args.camera == "auto" ? std::string() : args.camera},
      {"--subject", args.subject},
      {"--background", args.background},
      {"--skeleton", args.skeleton},
      {"--gplvm", args.gplvm},
      {"--priors", args.priors},
      {"--boxes", args.boxes}};
  if (args.init != "auto") inputs.push_back({"--init", args.init});
  const fs::path manifest = fs::path(args.subject).parent_path() / kClipManifestFile;
  std::error_code ec;
  if (fs::exists(manifest, ec)) inputs.push_back({"the manifest.json beside --subject", manifest});
  if (args.skeleton.empty()) {
    try {
      inputs.push_back({"the skeleton its manifest names", SkeletonFromManifest(args.subject)});
    } catch (const Error&) {  // reported when it is read
    }
  }
  return inputs;
}

void TrackWithBody(const TrackArgs& args, TrackOptions options, const TrackingModel& model,
                   const BodyModel& body, const std::optional<PoseState>& init);

void RunTrack(const TrackArgs& args) {
  OutputGuard guard("track", TrackInputs(args));
  guard.AddFolder("--out", args.out);
  guard.AddFolder("--write-masks", args.write_masks);
  PreferRasterizingOnDrawingThreads();  // before the first GL context
  std::unique_ptr<tbb::global_control> threads;
  if (args.threads > 0) {
    threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                    args.threads);
  }
  TrackOptions options = args.options;
  if (options.max_frames < 0) throw Error("--frames: must be >= 0");
  if (args.camera == "auto" && args.init != "auto") {
    throw Error(
        "--camera auto: needs --init auto (a given initial pose is in its own camera's world)");
  }
  if (options.mht_variant == MhtVariant::kPaper && options.method != TrackMethod::kMht) {
    throw Error(std::string("--mht-variant paper: needs --method mht, not ") +
                TrackMethodName(options.method));
  }
  if ((options.online || options.mht_variant == MhtVariant::kPaper) && args.background.empty()) {
    throw Error(std::string(options.online ? "--online" : "--mht-variant paper (online)") +
                ": needs --background (an image of the empty scene); a background learned from "
                "the video is learned from all of its frames, later ones included");
  }
  if ((options.online || options.mht_variant == MhtVariant::kPaper) && args.camera == "auto") {
    throw Error(std::string(options.online ? "--online" : "--mht-variant paper (online)") +
                ": needs a calibrated --camera FILE; --camera auto is estimated from the "
                "silhouettes of all of the video's frames");
  }
  CheckUnusedFlags(args);
  if (args.noise_scale) *options.methods.NoiseScale(options.method) = *args.noise_scale;
  CheckStillImage(args, options);
  ApplyPersonFlags(args, &options);
  options.silhouette.suppress_shadows =
      args.suppress_shadows || (args.camera == "auto" && !args.keep_shadows);
  options.keep_silhouettes = !args.write_masks.empty();
  if (args.init == "auto" && options.init.calibrate_subject) {
    throw Error(
        "--calibrate-subject needs --init FILE (it measures the body at that pose), "
        "not --init auto");
  }

  TrackingModelSources sources;
  sources.priors_path = args.priors;
  sources.gplvm_path = args.gplvm;
  sources.need_gplvm = options.method == TrackMethod::kGplvmParticleFilter;
  std::string note;
  const TrackingModel model = LoadTrackingModel(args.model, sources, &note);
  if (!note.empty()) std::fprintf(stderr, "track: %s\n", note.c_str());

  // The subject first: a missing subject.json is reported as such, not as
  // a skeleton that its (absent) folder's manifest does not name. Without
  // --subject, the body is the nominal one of --person-height on the
  // proportions of --skeleton, measured on frame 0 (at init.json's pose, or
  // at the pose --init auto's search finds).
  const bool estimated = args.subject.empty();
  if (estimated && args.skeleton.empty()) {
    throw Error(
        "track: without --subject, --skeleton is needed (a skeleton of the model's layout whose "
        "proportions the body estimate starts from, e.g. a training subject's .asf)");
  }
  if (estimated && options.init.calibrate_subject) {
    throw Error("--calibrate-subject: needs --subject (without it the body is estimated)");
  }
  const Subject subject = estimated ? Subject() : ReadSubjectJson(args.subject);
  const Skeleton skeleton = ReadSubjectSkeleton(args);
  std::string why;
  if (!model.pose.Matches(skeleton, &why)) {
    throw Error(args.model +
                ": the model's pose vector does not fit the subject's skeleton: " + why);
  }
  const BodyEstimate nominal =
      estimated ? NominalBody(skeleton, options.init.body_estimation.person_height_mm)
                : BodyEstimate();
  const BodyModel body(estimated ? nominal.skeleton : skeleton, model.pose,
                       estimated ? nominal.subject : subject);

  std::optional<PoseState> init;
  if (args.init != "auto") init = ReadInitJson(args.init, model.pose);
  options.init.estimate_body = estimated;
  TrackWithBody(args, options, model, body, init);
}

void TrackWithBody(const TrackArgs& args, TrackOptions options, const TrackingModel& model,
                   const BodyModel& body, const std::optional<PoseState>& init) {
  VideoInput input;
  input.video_path = args.video;
  if (args.camera == "auto") {
    input.auto_camera = args.auto_camera;
    input.auto_camera->person_height_mm = options.init.body_estimation.person_height_mm;
  } else {
    input.camera = ReadCameraYaml(args.camera);
    options.frame.ground_y_mm = HorizontalGroundY(input.camera, args.camera);
  }
  input.background_path = args.background;
  // Before the work, not in its middle.
  const int decoded = CheckVideoDecodes(
      args.video, options.max_frames > 0 ? options.start_frame + options.max_frames : 0);
  if (options.start_frame >= decoded) {
    throw Error("--start-frame " + std::to_string(options.start_frame) + ": " + args.video +
                " has " + std::to_string(decoded) + " frames");
  }
  CheckPersonBoxInImage(args, options);
  if (init) {
    Markers markers;
    body.Pose(*init, nullptr, &markers);
    CheckBodyInView(input.camera, markers.ToVector(), "--init " + args.init, args.camera);
  }

  const auto start = std::chrono::steady_clock::now();
  auto pass_start = start;
  const int start_frame = options.start_frame;
  options.progress = [&pass_start, start_frame](const FrameResult& frame, int total) {
    const int tracked = frame.frame - start_frame + 1;
    if (frame.guided && tracked == 1) {
      EndProgress();  // the first pass's line stays
      pass_start = std::chrono::steady_clock::now();
    }
    PrintProgress(
        frame, tracked, total,
        std::chrono::duration<double>(std::chrono::steady_clock::now() - pass_start).count());
  };
  const TrackResult result = TrackVideo(options, model, body, input, init);
  EndProgress();
  WriteTrackOutputs(result, body, args.out);
  if (result.auto_camera) {
    const AutoCameraEstimate& camera = *result.auto_camera;
    std::printf(
        "%s/camera.yaml: estimated, %.0f mm above the ground, tilted %.1f deg down, "
        "%.0f deg field of view, from %d whole silhouettes (crown rows %.1f px rms)\n",
        args.out.c_str(), camera.height_mm, camera.tilt_deg, camera.horizontal_fov_deg,
        camera.frames_used, camera.rms_px);
  }
  if (result.frames_before_person > 0) {
    std::printf("%s: the first %d frames show no whole person; tracked from frame %d\n",
                args.out.c_str(), result.frames_before_person, result.frames.front().frame);
  }
  if (!args.write_masks.empty()) WriteSilhouettes(result, args.write_masks);
  const double mean_ms = result.MeanMsPerFrame();
  std::printf("%s: %zu frames (%d person absent), method %s, %.1f frames/s\n", args.out.c_str(),
              result.frames.size(), result.PersonAbsentFrames(), result.method.c_str(),
              mean_ms > 0 ? 1000.0 / mean_ms : 0.0);
}

}  // namespace

void CheckTrackArguments(const std::vector<std::string>& words, const std::string& what) {
  CLI::App app;
  CLI::App* cmd = app.add_subcommand("track");
  TrackArgs args;
  AddTrackOptions(cmd, &args);
  std::vector<std::string> argv = {"llctrack", "track"};
  argv.insert(argv.end(), words.begin(), words.end());
  ParseWordsOrThrow(app, std::move(argv), what);
}

void AddTrackCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "track",
      "Track the 3-D pose of a walking person in a video (MHT in the LLC latent space, or "
      "a baseline particle filter)");
  auto args = std::make_shared<TrackArgs>();
  AddTrackOptions(cmd, args.get());
  cmd->callback([args, cmd] {
    args->fov_given = cmd->count("--fov") > 0;
    args->person_height_given = cmd->count("--person-height") > 0;
    args->person_margin_given = cmd->count("--person-margin") > 0;
    args->person_box_weight_given = cmd->count("--person-box-weight") > 0;
    for (const char* flag : {"--body-radius-margin", "--body-fit-lengths", "--body-fit-hips"}) {
      if (args->body_estimation_flag.empty() && cmd->count(flag) > 0)
        args->body_estimation_flag = flag;
    }
    RunTrack(*args);
  });
}

}  // namespace llctrack::tools
