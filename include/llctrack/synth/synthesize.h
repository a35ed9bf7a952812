// Synthetic test videos with ground truth: a mocap clip filmed by virtual
// cameras (the `llctrack synth` command; output layout in docs/formats/synth.md).
//
// Pipeline, per clip:
//  1. The motion is resampled to the video frame rate (mocap/resample.h): it is
//     the ground truth, frame k at time k / fps.
//  2. PrepareScene decides everything random, from options.seed only: the
//     person's shape (+-15 % radii) and clothes (synth/body_mesh.h), the
//     background's textures (synth/background.h), and places the cameras
//     (synth/camera_placement.h) unless options.cameras gives them.
//  3. ClipRenderer draws each frame: the person's mesh through OSMesa
//     (Lambert + ambient, supersampled), optionally averaged over sub-frames
//     within the shutter time (motion blur) and with a soft planar shadow,
//     composited over the static background, distorted when the camera has
//     distortion, then exposed (flicker + noise, synth/sensor.h).
//  4. SynthesizeClip writes videos, cameras, backgrounds and truth files into a
//     StagedDirectory, committed only when everything succeeded.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "llctrack/body/markers.h"
#include "llctrack/camera/camera.h"
#include "llctrack/eval/marker_table.h"
#include "llctrack/mocap/chain_walks.h"
#include "llctrack/mocap/skeleton.h"
#include "llctrack/synth/background.h"
#include "llctrack/synth/body_mesh.h"
#include "llctrack/synth/camera_placement.h"
#include "llctrack/synth/landmarks.h"
#include "llctrack/synth/sensor.h"

namespace llctrack {

struct SynthOptions {
  double fps = 30.0;     // video frame rate
  CameraRigOptions rig;  // placed cameras (rig.width/height = image size)
  // Cameras to use instead of placing a rig; their names become the folder
  // names (must be unique, non-empty, and valid file names).
  std::vector<Camera> cameras;
  std::uint64_t seed = 1;  // every random choice derives from it
  int max_frames = 0;      // > 0: only the first max_frames video frames
  bool motion_blur = false;
  int blur_samples = 5;           // sub-frames averaged per frame when blurring
  double shutter_fraction = 0.5;  // exposure time / frame interval (180-degree shutter)
  bool shadow = false;            // soft shadow of the person on the ground
  double shadow_strength = 0.45;  // fraction of light removed at the shadow's core
  double shape_jitter = 0.15;     // max relative change of every body radius
  int supersample = 2;            // the person is drawn at this many times the size, then averaged
  SensorOptions sensor;
  // Written to the manifest only.
  std::string source_path;
  std::string asf_path;
  // For a walk chained from clips (llctrack synth --concat): the clips, and
  // the pieces and area of mocap/chain_walks.h (written as source.clips and
  // source.chain; empty = not chained).
  std::vector<std::string> source_clips;
  ChainReport chain;
  // Called after every rendered frame (camera index, frame index, frame count).
  std::function<void(int, int, int)> progress;
  // Called with a one-line notice about a fallback (e.g. AVI instead of MP4).
  std::function<void(const std::string&)> warning;

  // False (with a reason) for a non-positive fps, bad rig or sensor options,
  // a bad blur, shutter, jitter or supersampling value, or invalid / duplicate
  // given cameras.
  bool Check(std::string* error) const;
};

// Everything about a clip that is decided before drawing it.
struct SynthScene {
  Motion motion;  // the truth at SynthOptions::fps, one row per video frame
  LandmarkJoints landmark_joints;
  SynthBodyShape shape;
  SynthAppearance look;
  std::vector<Camera> cameras;
  Backdrop backdrop;
  Eigen::Vector3d walk_direction = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d light_direction = Eigen::Vector3d::UnitY();  // unit, towards the light
  double ambient = 0.38;  // shading = ambient + (1 - ambient) * max(0, n . l)
  // Names of given cameras (SynthOptions::cameras) that do not see the whole
  // person in every frame (2-pixel margin); placed cameras always do.
  std::vector<std::string> partial_view_cameras;

  int NumFrames() const { return motion.NumFrames(); }
};

// Resamples, samples the shape, clothes and textures, places or checks the
// cameras. Throws llctrack::Error when the options fail Check, the clip has no
// frames, or the skeleton lacks a joint the mesh needs.
SynthScene PrepareScene(const Motion& motion, const SynthOptions& options);

// The posed synthetic mesh of one (possibly fractional) video frame.
void PoseSceneMesh(const SynthScene& scene, double frame, ColoredMesh* mesh);

// The 15 evaluation markers (body/markers.h) of every video frame, from the
// tracker's body model posed with the truth channels (BodyModel::PoseChannels
// with the skeleton's DefaultSubject).
MarkerTable TruthMarkers(const SynthScene& scene);

// Draws the frames of a prepared scene, which must outlive the renderer.
// Holds an OpenGL context: create and use each renderer on one thread.
class ClipRenderer {
 public:
  ClipRenderer(const SynthScene& scene, const SynthOptions& options);
  ~ClipRenderer();
  ClipRenderer(const ClipRenderer&) = delete;
  ClipRenderer& operator=(const ClipRenderer&) = delete;

  // The empty scene (no person, no shadow, no noise), CV_32FC3 BGR in [0, 1].
  const cv::Mat& Background(int camera) const;

  struct Layers {
    cv::Mat clean_bgr;  // CV_32FC3 in [0, 1]: the frame before the sensor
    cv::Mat coverage;   // CV_32FC1 in [0, 1]: the person's share of each pixel
  };
  // A frame before exposure, and where the person is.
  Layers RenderLayers(int camera, int frame);
  // The frame as filmed: CV_8UC3 BGR with flicker and noise.
  cv::Mat RenderFrame(int camera, int frame);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A whole clip in memory (for experiments and tests): about 3 bytes per pixel
// of every frame of every camera.
struct SynthClip {
  SynthScene scene;
  std::vector<cv::Mat> backgrounds;          // per camera, CV_8UC3
  std::vector<std::vector<cv::Mat>> frames;  // [camera][frame], CV_8UC3
  MarkerTable truth_markers;
};
SynthClip GenerateClip(const Motion& motion, const SynthOptions& options);

struct SynthSummary {
  int num_frames = 0;
  // Per camera, relative to the output folder: "cam0", "cam0/video.mp4"
  // ("cam0/video.avi" when no MP4 encoder opened), and the codec's fourcc.
  std::vector<std::string> camera_folders;
  std::vector<std::string> videos;
  std::vector<std::string> fourccs;
};

// Writes the clip into `out_dir` (replacing it atomically when it exists):
//   manifest.json, truth_markers.csv, truth_pose.csv, poses.bvh, subject.json,
//   init.json, and per camera <name>/video.mp4, camera.yaml, background.png.
// Throws llctrack::Error on bad options or unwritable output; nothing is
// left behind on failure. Reports through options.warning any given camera
// that does not see the whole person, and a fallback to AVI.
SynthSummary SynthesizeClip(const Motion& motion, const SynthOptions& options,
                            const std::string& out_dir);

// ReadMotionFile(mocap_path) (ASF/AMC or BVH; an empty asf_path finds the
// .asf beside the .amc) then SynthesizeClip, with options.source_path and
// options.asf_path filled in. A missing or malformed file throws
// llctrack::Error before any output folder exists.
SynthSummary SynthesizeMocapFile(const std::string& mocap_path, const std::string& asf_path,
                                 SynthOptions options, const std::string& out_dir);

}  // namespace llctrack
