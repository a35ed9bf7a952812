// manifest.json of a synthetic clip (`llctrack synth`): what the clip folder holds and how it
// was made. The format is docs/formats/synth.md ("manifest.json"); SynthesizeClip writes it,
// every reader of a clip reads it through ReadClipManifest.
//
// Paths of the clip's own files are relative to the clip folder; the source paths (mocap, asf,
// clips) are absolute.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "llctrack/mocap/chain_walks.h"

namespace llctrack {

inline constexpr char kClipManifestFile[] = "manifest.json";
inline constexpr char kClipManifestFormat[] = "llctrack-synth";
inline constexpr int kClipManifestVersion = 1;

// One camera (manifest "cameras"), its paths relative to the clip folder.
struct ClipCamera {
  std::string name;         // e.g. "cam0"
  std::string folder;       // the camera's folder, e.g. "cam0"
  std::string video;        // "cam0/video.mp4", or "cam0/video.avi" without an MP4 encoder
  std::string video_codec;  // fourcc used: "mp4v", "avc1" or "MJPG"
  std::string camera;       // calibration, "cam0/camera.yaml"
  std::string background;   // empty scene without noise, "cam0/background.png"
  int width = 0;            // image size, pixels
  int height = 0;
};

// What was filmed (manifest "source").
struct ClipSource {
  std::string mocap;     // absolute path of the clip; "" for a chained walk
  std::string asf;       // absolute path of the skeleton file; "" when found beside the .amc
  double fps = 0.0;      // the source's frame rate (Hz)
  int frames = 0;        // the source's frame count at that rate
  std::string skeleton;  // the source skeleton's name
  // A walk chained from clips (`synth --concat`), else empty: the clips (absolute) and how they
  // were put together. The segments' `clip` index is not stored: it reads back as -1.
  std::vector<std::string> clips;
  ChainReport chain;
};

// The clip's truth files (manifest "files"), relative to the clip folder.
struct ClipFiles {
  std::string truth_markers;  // "truth_markers.csv"
  std::string truth_pose;     // "truth_pose.csv"
  std::string poses_bvh;      // "poses.bvh"
  std::string subject;        // "subject.json"
  std::string init;           // "init.json"
};

// How the frames were drawn (manifest "render"; SynthOptions and SensorOptions).
struct ClipRender {
  bool motion_blur = false;
  int blur_samples = 1;  // sub-frames per frame; 1 without motion blur
  double shutter_fraction = 0.0;
  bool shadow = false;
  int supersample = 1;
  double shape_jitter = 0.0;
  double noise_sigma = 0.0;
  double flicker_sigma = 0.0;
  double max_flicker = 0.0;
};

// The scene (manifest "scene"), world frame (Y up).
struct ClipScene {
  double ground_y_mm = 0.0;
  Eigen::Vector3d walk_direction = Eigen::Vector3d::Zero();   // unit, horizontal
  Eigen::Vector3d light_direction = Eigen::Vector3d::Zero();  // unit
};

struct ClipManifest {
  std::string llctrack_version;  // of the build that wrote it
  ClipSource source;
  double fps = 0.0;    // video frame rate (Hz)
  int num_frames = 0;  // video frames, the same in every camera and truth file
  std::uint64_t seed = 0;
  std::vector<ClipCamera> cameras;
  std::vector<std::string> markers;  // names of the truth markers, in column order
  ClipFiles files;
  ClipRender render;
  ClipScene scene;

  // The camera named `name`; otherwise throws llctrack::Error
  // "<manifest_path>: no camera 'NAME' (the clip has: cam0, cam1)".
  const ClipCamera& FindCamera(const std::string& name, const std::string& manifest_path) const;

  // The manifest's JSON, format and version included. FromJson throws llctrack::Error
  // "<source>: ..." naming the key when one is missing or of the wrong type, and when the
  // format or version is not this one.
  nlohmann::json ToJson() const;
  static ClipManifest FromJson(const nlohmann::json& json, const std::string& source);
};

// Reads `path` (a clip folder's manifest.json); a missing, malformed or incomplete file throws
// llctrack::Error naming it.
ClipManifest ReadClipManifest(const std::string& path);
// Writes the manifest to `path` atomically (util/json_io.h: pretty-printed, no NaN).
void WriteClipManifest(const std::string& path, const ClipManifest& manifest);

// `clip_dir` / `relative`, a file the manifest names; throws llctrack::Error
// "<path>: missing (named by <manifest_path>)" when it does not exist.
std::string ClipFilePath(const std::string& clip_dir, const std::string& relative,
                         const std::string& manifest_path);

}  // namespace llctrack
