// SynthesizeClip: the clip's files (docs/formats/synth.md).
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>

#include "llctrack/body/init_pose.h"
#include "llctrack/body/pose_vector.h"
#include "llctrack/body/subject.h"
#include "llctrack/mocap/bvh.h"
#include "llctrack/mocap/motion_io.h"
#include "llctrack/synth/clip_manifest.h"
#include "llctrack/synth/synthesize.h"
#include "llctrack/util/atomic_file.h"
#include "llctrack/util/error.h"
#include "llctrack/util/output_guard.h"
#include "llctrack/util/signals.h"

#ifndef LLCTRACK_VERSION
#define LLCTRACK_VERSION "unknown"
#endif

namespace llctrack {

namespace {
namespace fs = std::filesystem;

constexpr char kTruthMarkersFile[] = "truth_markers.csv";
constexpr char kTruthPoseFile[] = "truth_pose.csv";
constexpr char kPosesBvhFile[] = "poses.bvh";
constexpr char kSubjectFile[] = "subject.json";
constexpr char kInitFile[] = "init.json";
constexpr char kCameraFile[] = "camera.yaml";
constexpr char kBackgroundFile[] = "background.png";

struct VideoCodec {
  const char* fourcc;
  const char* file;
  bool mp4;
};
// MPEG-4 part 2 first: fast to encode and decoded everywhere. MJPG in AVI is
// the fallback OpenCV can always write, even without FFmpeg.
constexpr VideoCodec kCodecs[] = {
    {"mp4v", "video.mp4", true}, {"avc1", "video.mp4", true}, {"MJPG", "video.avi", false}};

int FourCC(const char* code) { return cv::VideoWriter::fourcc(code[0], code[1], code[2], code[3]); }

// The first codec whose writer opens for this size and rate, probed on a
// scratch file in `folder` (removed again).
const VideoCodec& ChooseCodec(const fs::path& folder, const cv::Size& size, double fps) {
  for (const VideoCodec& codec : kCodecs) {
    const fs::path probe = folder / (std::string(".probe-") + codec.file);
    bool opened = false;
    {
      cv::VideoWriter writer(probe.string(), cv::CAP_FFMPEG, FourCC(codec.fourcc), fps, size);
      if (!writer.isOpened()) writer.open(probe.string(), FourCC(codec.fourcc), fps, size);
      opened = writer.isOpened();
    }
    std::error_code ec;
    fs::remove(probe, ec);
    if (opened) return codec;
  }
  ThrowFileError(folder.string(), "no video encoder could be opened (not even MJPG)");
}

void WriteBackground(const fs::path& path, const cv::Mat& background_bgr) {
  cv::Mat image;
  background_bgr.convertTo(image, CV_8UC3, 255.0);
  WriteAtomicallyWith(path, [&](const fs::path& tmp) {
    if (!cv::imwrite(tmp.string(), image)) ThrowFileError(path.string(), "cannot write PNG");
  });
}

void WriteVideo(const fs::path& path, const VideoCodec& codec, int camera_index,
                const SynthScene& scene, const SynthOptions& options, ClipRenderer* renderer) {
  const Camera& camera = scene.cameras[camera_index];
  WriteAtomicallyWith(path, [&](const fs::path& tmp) {
    const cv::Size size(camera.width, camera.height);
    cv::VideoWriter writer(tmp.string(), cv::CAP_FFMPEG, FourCC(codec.fourcc), options.fps, size);
    if (!writer.isOpened()) writer.open(tmp.string(), FourCC(codec.fourcc), options.fps, size);
    if (!writer.isOpened()) ThrowFileError(path.string(), "cannot open the video writer");
    for (int f = 0; f < scene.NumFrames(); ++f) {
      ThrowIfStopRequested();
      writer.write(renderer->RenderFrame(camera_index, f));
      if (options.progress) options.progress(camera_index, f, scene.NumFrames());
    }
    writer.release();
  });
}

// frame, pelvis, heading and every component of y (radians), one row per frame.
std::string TruthPoseCsv(const std::vector<PoseState>& states, const PoseParameterization& pose) {
  std::ostringstream out;
  out << "frame,pelvis_x_mm,pelvis_y_mm,pelvis_z_mm,heading_rad";
  for (const std::string& name : pose.ComponentNames()) out << ',' << name;
  out << '\n';
  char number[64];
  const auto put = [&](double value, const char* format) {
    std::snprintf(number, sizeof(number), format, value);
    out << ',' << number;
  };
  for (size_t f = 0; f < states.size(); ++f) {
    out << f;
    for (int i = 0; i < 3; ++i) put(states[f].pelvis_mm[i], "%.3f");
    put(states[f].heading_rad, "%.6f");
    for (int i = 0; i < states[f].y.size(); ++i) put(states[f].y[i], "%.6f");
    out << '\n';
  }
  return out.str();
}

void WriteTruthFiles(const fs::path& folder, const SynthScene& scene) {
  const Skeleton& skeleton = scene.motion.skeleton;
  WriteMarkerCsv((folder / kTruthMarkersFile).string(), TruthMarkers(scene));
  const PoseParameterization pose = PoseParameterization::ForSkeleton(skeleton);
  const std::vector<PoseState> states = pose.PoseStates(scene.motion);
  WriteFileAtomically(folder / kTruthPoseFile, TruthPoseCsv(states, pose));
  WriteInitJson((folder / kInitFile).string(), states.front(), pose);
  WriteSubjectJson((folder / kSubjectFile).string(), DefaultSubject(skeleton));
  WriteBvh((folder / kPosesBvhFile).string(), scene.motion);
}

ClipManifest MakeManifest(const SynthScene& scene, const SynthOptions& options,
                          const SynthSummary& summary, double source_fps, int source_frames) {
  ClipManifest manifest;
  manifest.llctrack_version = LLCTRACK_VERSION;
  for (size_t c = 0; c < scene.cameras.size(); ++c) {
    ClipCamera camera;
    camera.name = scene.cameras[c].name;
    camera.folder = summary.camera_folders[c];
    camera.video = summary.videos[c];
    camera.video_codec = summary.fourccs[c];
    camera.camera = camera.folder + "/" + kCameraFile;
    camera.background = camera.folder + "/" + kBackgroundFile;
    camera.width = scene.cameras[c].width;
    camera.height = scene.cameras[c].height;
    manifest.cameras.push_back(camera);
  }
  // Absolute, so the clip's users (track finds the subject's skeleton here)
  // need not run from the folder synth ran in.
  const auto absolute = [](const std::string& path) {
    return path.empty() ? path : std::filesystem::absolute(path).lexically_normal().string();
  };
  manifest.source.mocap = absolute(options.source_path);
  manifest.source.asf = absolute(options.asf_path);
  manifest.source.fps = source_fps;
  manifest.source.frames = source_frames;
  manifest.source.skeleton = scene.motion.skeleton.name;
  if (!options.source_clips.empty()) {
    for (const std::string& clip : options.source_clips)
      manifest.source.clips.push_back(absolute(clip));
    manifest.source.chain = options.chain;
  }
  manifest.fps = options.fps;
  manifest.num_frames = summary.num_frames;
  manifest.seed = options.seed;
  manifest.markers = MarkerNames();
  manifest.files = {kTruthMarkersFile, kTruthPoseFile, kPosesBvhFile, kSubjectFile, kInitFile};
  manifest.render.motion_blur = options.motion_blur;
  manifest.render.blur_samples = options.motion_blur ? options.blur_samples : 1;
  manifest.render.shutter_fraction = options.shutter_fraction;
  manifest.render.shadow = options.shadow;
  manifest.render.supersample = options.supersample;
  manifest.render.shape_jitter = options.shape_jitter;
  manifest.render.noise_sigma = options.sensor.noise_sigma;
  manifest.render.flicker_sigma = options.sensor.flicker_sigma;
  manifest.render.max_flicker = options.sensor.max_flicker;
  manifest.scene.ground_y_mm = scene.backdrop.ground_y_mm;
  manifest.scene.walk_direction = scene.walk_direction;
  manifest.scene.light_direction = scene.light_direction;
  return manifest;
}

}  // namespace

SynthSummary SynthesizeClip(const Motion& motion, const SynthOptions& options,
                            const std::string& out_dir) {
  // Everything that can fail on the input happens before the output folder exists.
  const SynthScene scene = PrepareScene(motion, options);
  if (options.warning)
    for (const std::string& name : scene.partial_view_cameras)
      options.warning(name + ": the person leaves the view in some frames");
  ClipRenderer renderer(scene, options);
  StagedDirectory staged(out_dir);
  WriteOutputMarker(staged.path(), "synth");  // the folder may be replaced by a later synth
  WriteTruthFiles(staged.path(), scene);

  SynthSummary summary;
  summary.num_frames = scene.NumFrames();
  for (size_t c = 0; c < scene.cameras.size(); ++c) {
    const Camera& camera = scene.cameras[c];
    const fs::path folder = staged.path() / camera.name;
    std::error_code ec;
    fs::create_directory(folder, ec);
    if (ec) ThrowFileError(folder.string(), "cannot create folder: " + ec.message());
    const VideoCodec& codec =
        ChooseCodec(folder, cv::Size(camera.width, camera.height), options.fps);
    if (!codec.mp4 && options.warning)
      options.warning(camera.name + ": no MP4 encoder could be opened; writing " + codec.file +
                      " (" + codec.fourcc + ") instead");
    summary.videos.push_back(camera.name + "/" + codec.file);
    summary.fourccs.push_back(codec.fourcc);
    WriteCameraYaml((folder / kCameraFile).string(), camera);
    WriteBackground(folder / kBackgroundFile, renderer.Background(static_cast<int>(c)));
    WriteVideo(folder / codec.file, codec, static_cast<int>(c), scene, options, &renderer);
    summary.camera_folders.push_back(camera.name);
  }
  WriteClipManifest((staged.path() / kClipManifestFile).string(),
                    MakeManifest(scene, options, summary, motion.fps, motion.NumFrames()));
  staged.Commit();
  return summary;
}

SynthSummary SynthesizeMocapFile(const std::string& mocap_path, const std::string& asf_path,
                                 SynthOptions options, const std::string& out_dir) {
  MotionReadOptions read;
  read.asf_path = asf_path;
  const Motion motion = ReadMotionFile(mocap_path, read);
  options.source_path = mocap_path;
  options.asf_path = asf_path;
  return SynthesizeClip(motion, options, out_dir);
}

}  // namespace llctrack
