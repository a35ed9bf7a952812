// llctrack likelihood-compare: the raster and analytic likelihoods on a
// synthetic clip (from `llctrack synth`), scored on perturbations of the truth.
#include <cstdio>
#include <filesystem>
#include <opencv2/videoio.hpp>

#include "commands.h"
#include "flags.h"
#include "llctrack/body/body_model.h"
#include "llctrack/body/subject.h"
#include "llctrack/camera/camera.h"
#include "llctrack/likelihood/analytic_likelihood.h"
#include "llctrack/likelihood/background_source.h"
#include "llctrack/likelihood/perturbation_study.h"
#include "llctrack/likelihood/raster_likelihood.h"
#include "llctrack/mocap/bvh.h"
#include "llctrack/synth/clip_manifest.h"
#include "llctrack/util/error.h"
#include "llctrack/util/json_io.h"
#include "llctrack/util/output_guard.h"
#include "llctrack/util/signals.h"
#include "llctrack/util/video_io.h"

namespace llctrack::tools {
namespace {
namespace fs = std::filesystem;

struct CompareArgs {
  std::string clip, camera, resolution = "160x120", report = "likelihood_compare.json";
  std::string background = "auto";
  int frames = 8;
  int samples_per_level = 12;
  int truncation_px = 10;
  int threads = 0;
  double silhouette_weight = 0.0;
  std::uint64_t seed = 1;
};

// --background auto: the clip's background.png when it exists, else MOG2.
BackgroundSource Background(const CompareArgs& args, const std::string& background_path) {
  BackgroundSource source;
  if (args.background == "image" || (args.background == "auto" && fs::exists(background_path))) {
    source.image_path = background_path;
  } else {
    const std::string kind = args.background == "auto" ? "mog2" : args.background;
    source.learned = ParseBackgroundModelKind(kind, "--background");
  }
  return source;
}

// `count` frame indices spread evenly over [0, total).
std::vector<int> SpreadFrames(int total, int count) {
  std::vector<int> indices;
  for (int i = 0; i < count; ++i) {
    const int index = count == 1 ? total / 2 : static_cast<int>((total - 1) * i / (count - 1.0));
    if (indices.empty() || indices.back() != index) indices.push_back(index);
  }
  return indices;
}

std::vector<StudyFrame> LoadStudyFrames(const CompareArgs& args, const Motion& truth,
                                        const Camera& camera, const std::string& video_path,
                                        SilhouetteExtractor* extractor,
                                        const ObservationOptions& observation_options) {
  const std::vector<int> wanted = SpreadFrames(truth.NumFrames(), args.frames);
  VideoReader video(video_path);
  std::vector<StudyFrame> frames;
  cv::Mat image;
  size_t next = 0;
  for (int index = 0; next < wanted.size(); ++index) {
    ThrowIfStopRequested();
    if (!video.Read(&image)) {
      ThrowFileError(video_path, "has " + std::to_string(index) + " frames, the truth " +
                                     std::to_string(truth.NumFrames()));
    }
    if (index != wanted[next]) continue;
    if (image.cols != camera.width || image.rows != camera.height) {
      ThrowFileError(video_path, "frame size differs from the camera's");
    }
    StudyFrame frame;
    frame.index = index;
    frame.truth_channels = truth.frames.row(index).transpose();
    frame.observation = MakeObservation(extractor->Extract(image), camera, observation_options);
    frames.push_back(std::move(frame));
    ++next;
  }
  return frames;
}

// The clip folder and every file in it (the report must not replace one).
std::vector<GuardedInput> ClipInputs(const std::string& clip) {
  std::vector<GuardedInput> inputs = {{"--clip", clip}};
  std::error_code ec;
  for (fs::recursive_directory_iterator it(clip, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->is_regular_file(ec)) inputs.push_back({"--clip", it->path()});
  }
  return inputs;
}

void RunCompare(const CompareArgs& args) {
  OutputGuard guard("likelihood-compare", ClipInputs(args.clip));
  guard.AddFile("--report", args.report);
  guard.AddFile("--report", fs::path(args.report).parent_path() / "cost_vs_perturbation.png");
  const cv::Size resolution = ParseResolution(args.resolution, "--resolution");
  ObservationOptions observation_options;
  observation_options.width = resolution.width;
  observation_options.height = resolution.height;
  observation_options.truncation_px = args.truncation_px;
  std::string why;
  if (!observation_options.Check(&why)) throw Error("--resolution " + args.resolution + ": " + why);
  if (args.frames < 1) throw Error("--frames must be at least 1");
  if (args.background != "auto" && args.background != "image" && args.background != "mog2" &&
      args.background != "median") {
    throw Error("--background: expected auto, image, mog2 or median, got '" + args.background +
                "'");
  }
  const std::string manifest_path = (fs::path(args.clip) / kClipManifestFile).string();
  const ClipManifest manifest = ReadClipManifest(manifest_path);
  const ClipCamera& entry = manifest.FindCamera(args.camera, manifest_path);
  const Camera camera = ReadCameraYaml(ClipFilePath(args.clip, entry.camera, manifest_path));
  const std::string video_path = ClipFilePath(args.clip, entry.video, manifest_path);
  const std::string background_path = (fs::path(args.clip) / entry.background).string();
  BvhReadOptions bvh_options;
  bvh_options.unit_mm = 1.0;  // WriteBvh writes millimetres
  Motion truth =
      ReadBvh(ClipFilePath(args.clip, manifest.files.poses_bvh, manifest_path), bvh_options);
  // BVH has no skeleton name; the manifest records the source skeleton's,
  // which the subject file was made for.
  truth.skeleton.name = manifest.source.skeleton;
  const Subject subject =
      ReadSubjectJson(ClipFilePath(args.clip, manifest.files.subject, manifest_path));
  const BodyModel model(truth.skeleton, PoseParameterization::ForSkeleton(truth.skeleton), subject);

  SilhouetteExtractor extractor =
      MakeSilhouetteExtractor(video_path, Background(args, background_path), {});
  const std::vector<StudyFrame> frames =
      LoadStudyFrames(args, truth, camera, video_path, &extractor, observation_options);

  LikelihoodOptions likelihood_options;
  likelihood_options.num_threads = args.threads;
  likelihood_options.silhouette_weight = args.silhouette_weight;
  RasterLikelihood raster(likelihood_options);
  AnalyticLikelihood analytic(likelihood_options);
  PerturbationStudyOptions study_options;
  study_options.samples_per_level = args.samples_per_level;
  study_options.seed = args.seed;
  const PerturbationStudyReport report =
      RunPerturbationStudy(frames, model, study_options, &raster, &analytic);

  nlohmann::json json = report.ToJson();
  json["clip"] = args.clip;
  json["camera"] = args.camera;
  json["frames"] = nlohmann::json::array();
  for (const StudyFrame& frame : frames) json["frames"].push_back(frame.index);
  WriteJsonFile(args.report, json);
  const fs::path plot_path = fs::path(args.report).parent_path() / "cost_vs_perturbation.png";
  CostVsPerturbationFigure(report).SavePng(plot_path);
  std::printf(
      "%dx%d  %d frames  %d hypotheses per path  spearman %.3f  pearson %.3f\n"
      "true-pose rank  raster %.3f  analytic %.3f\n"
      "hypotheses/s    raster %.0f  analytic %.0f\n",
      resolution.width, resolution.height, report.num_frames, report.num_hypotheses,
      report.spearman, report.pearson, report.true_pose_rank_raster, report.true_pose_rank_analytic,
      report.raster_hyp_per_s, report.analytic_hyp_per_s);
}

}  // namespace

void AddLikelihoodCompareCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "likelihood-compare",
      "Score perturbations of a synthetic clip's true poses with the raster and the analytic "
      "likelihood; report their agreement, the true pose's rank and their speed");
  auto args = std::make_shared<CompareArgs>();
  cmd->add_option("--clip", args->clip, "clip folder written by `llctrack synth`")->required();
  cmd->add_option("--camera", args->camera, "camera name in the clip (e.g. cam0)")->required();
  cmd->add_option("--resolution", args->resolution, "likelihood resolution WxH")
      ->capture_default_str();
  cmd->add_option("--report", args->report,
                  "JSON report; cost_vs_perturbation.png is written beside it")
      ->capture_default_str();
  cmd->add_option("--frames", args->frames, "frames studied, spread over the clip")
      ->check(InRange(1, 10000))
      ->capture_default_str();
  cmd->add_option("--samples-per-level", args->samples_per_level,
                  "perturbations per size level and frame")
      ->check(InRange(1, 10000))
      ->capture_default_str();
  cmd->add_option("--truncation", args->truncation_px, "chamfer truncation (likelihood pixels)")
      ->check(InRange(1, 1000))
      ->capture_default_str();
  cmd->add_option("--silhouette-weight", args->silhouette_weight,
                  "weight of the 1 - IoU silhouette term (0 = off)")
      ->check(InRange(0.0, 1e6))
      ->capture_default_str();
  cmd->add_option("--background", args->background,
                  "auto (the clip's background.png, else MOG2), image, mog2 or median")
      ->capture_default_str();
  cmd->add_option("--threads", args->threads, "CPU threads (0 = all cores)")
      ->check(InRange(0, 1024))
      ->capture_default_str();
  cmd->add_option("--seed", args->seed, "seed of the perturbations")
      ->check(SeedValue())
      ->capture_default_str();
  cmd->callback([args] { RunCompare(*args); });
}

}  // namespace llctrack::tools
