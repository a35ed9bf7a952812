#include "llctrack/synth/synthesize.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <set>

#include "llctrack/body/body_model.h"
#include "llctrack/body/pose_vector.h"
#include "llctrack/body/subject.h"
#include "llctrack/mocap/resample.h"
#include "llctrack/synth/mesh_renderer.h"
#include "llctrack/util/check_failure.h"
#include "llctrack/util/error.h"
#include "llctrack/util/signals.h"

namespace llctrack {

namespace {

// Placement uses every kPlacementStride-th mesh vertex: neighbouring vertices
// are a few mm apart, far below the image margin.
constexpr int kPlacementStride = 2;
constexpr double kShadowLiftMm = 1.0;

std::string SourceLabel(const SynthOptions& options) {
  return options.source_path.empty() ? std::string("mocap clip") : options.source_path;
}

bool IsValidFolderName(const std::string& name) {
  return !name.empty() && name != "." && name != ".." &&
         name.find_first_of("/\\") == std::string::npos;
}

// The sun: above, a little in front of and to the side of the walker, so
// both the shading and the shadow have some direction.
Eigen::Vector3d LightDirection(const Eigen::Vector3d& walk) {
  const Eigen::Vector3d side = Eigen::Vector3d::UnitY().cross(walk);
  return (0.35 * side + 1.0 * Eigen::Vector3d::UnitY() + 0.45 * walk).normalized();
}

// The mesh flattened onto the ground along the light (a planar shadow).
void FlattenOntoGround(const ColoredMesh& mesh, const Eigen::Vector3d& light, double ground_y,
                       ColoredMesh* shadow) {
  *shadow = mesh;
  const Eigen::Vector3f l = light.cast<float>();
  const float plane = static_cast<float>(ground_y + kShadowLiftMm);
  for (Eigen::Vector3f& p : shadow->positions) p -= l * ((p.y() - plane) / l.y());
}

// Sub-frame offsets (in frames) spread evenly over the open shutter,
// centred on the frame time.
std::vector<double> SubFrameOffsets(const SynthOptions& options) {
  if (!options.motion_blur) return {0.0};
  std::vector<double> offsets;
  for (int k = 0; k < options.blur_samples; ++k)
    offsets.push_back(options.shutter_fraction * ((k + 0.5) / options.blur_samples - 0.5));
  return offsets;
}

// For each pixel of the distorted image, where to read the pinhole image.
struct DistortionMap {
  cv::Mat map_x, map_y;  // CV_32FC1; empty when the camera has no distortion
};

DistortionMap MakeDistortionMap(const Camera& camera) {
  DistortionMap map;
  if (!camera.HasDistortion()) return map;
  map.map_x.create(camera.height, camera.width, CV_32FC1);
  map.map_y.create(camera.height, camera.width, CV_32FC1);
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const Eigen::Vector2d ideal = camera.Undistort(Eigen::Vector2d(u, v));
      map.map_x.at<float>(v, u) = static_cast<float>(ideal.x());
      map.map_y.at<float>(v, u) = static_cast<float>(ideal.y());
    }
  }
  return map;
}

cv::Mat Distorted(const cv::Mat& pinhole, const DistortionMap& map) {
  if (map.map_x.empty()) return pinhole;
  cv::Mat out;
  cv::remap(pinhole, out, map.map_x, map.map_y, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  return out;
}

struct ClipExtent {
  std::vector<Eigen::Vector3d> body_points;  // subsampled mesh vertices and markers, all frames
  std::vector<Eigen::Vector3d> pelvis;       // per frame
  double lowest_y = 0.0;                     // the lowest mesh point of the clip
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
};

ClipExtent MeasureClip(const SynthScene& scene, const MarkerTable& markers) {
  ClipExtent extent;
  extent.lowest_y = std::numeric_limits<double>::infinity();
  ColoredMesh mesh;
  for (int f = 0; f < scene.NumFrames(); ++f) {
    const std::vector<Eigen::Isometry3d> transforms = JointTransformsAt(scene.motion, f);
    const BodyLandmarks body = EvaluateLandmarks(scene.landmark_joints, transforms);
    BuildBodyMesh(body, scene.shape, scene.look, &mesh);
    extent.pelvis.push_back(body.pelvis);
    for (size_t i = 0; i < mesh.positions.size(); ++i) {
      const Eigen::Vector3d p = mesh.positions[i].cast<double>();
      extent.lowest_y = std::min(extent.lowest_y, p.y());
      if (i % kPlacementStride == 0) extent.body_points.push_back(p);
    }
    for (const Eigen::Vector3d& m : markers.positions[f]) extent.body_points.push_back(m);
  }
  Eigen::Vector3d low = extent.body_points.front(), high = low;
  for (const Eigen::Vector3d& p : extent.body_points) {
    low = low.cwiseMin(p);
    high = high.cwiseMax(p);
  }
  extent.center = 0.5 * (low + high);
  return extent;
}

}  // namespace

bool SynthOptions::Check(std::string* error) const {
  const CheckFailure fail(error);
  if (!(fps > 0.0 && std::isfinite(fps))) return fail("the video frame rate must be positive");
  if (max_frames < 0) return fail("the frame count must not be negative");
  std::string why;
  if (cameras.empty() && !rig.Check(&why)) return fail(why);
  if (!sensor.Check(&why)) return fail(why);
  if (motion_blur && !(blur_samples >= 2 && blur_samples <= 64))
    return fail("motion blur needs 2 to 64 sub-frames");
  if (!(shutter_fraction > 0.0 && shutter_fraction <= 1.0))
    return fail("the shutter fraction must be in (0, 1]");
  if (!(shape_jitter >= 0.0 && shape_jitter < 0.5))
    return fail("the shape jitter must be in [0, 0.5)");
  if (!(shadow_strength >= 0.0 && shadow_strength <= 1.0))
    return fail("the shadow strength must be in [0, 1]");
  if (supersample < 1 || supersample > 4) return fail("supersampling must be 1 to 4");
  std::set<std::string> names;
  for (const Camera& camera : cameras) {
    if (!IsValidFolderName(camera.name))
      return fail("camera name '" + camera.name + "' cannot be a folder name");
    if (!names.insert(camera.name).second)
      return fail("two cameras are named '" + camera.name + "'");
    try {
      camera.Validate(camera.name);
    } catch (const Error& e) {
      return fail(e.what());
    }
  }
  return true;
}

SynthScene PrepareScene(const Motion& motion, const SynthOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw Error("synth: " + why);
  if (motion.NumFrames() == 0) ThrowFileError(SourceLabel(options), "the clip has no frames");
  SynthScene scene;
  scene.motion = ResampleMotion(motion, options.fps);
  if (options.max_frames > 0 && options.max_frames < scene.motion.NumFrames())
    scene.motion.frames.conservativeResize(options.max_frames, Eigen::NoChange);
  scene.landmark_joints = FindLandmarkJoints(motion.skeleton, SourceLabel(options));

  std::mt19937_64 rng(options.seed);
  const BodyLandmarks first =
      EvaluateLandmarks(scene.landmark_joints, JointTransformsAt(scene.motion, 0));
  scene.shape = SampleBodyShape(first, options.shape_jitter, &rng);
  scene.look = SampleAppearance(&rng);

  const ClipExtent extent = MeasureClip(scene, TruthMarkers(scene));
  scene.walk_direction = EstimateWalkDirection(extent.pelvis);
  scene.cameras = options.cameras.empty()
                      ? PlaceCamerasAroundWalk(extent.body_points, extent.pelvis, options.rig)
                      : options.cameras;
  scene.backdrop =
      LayoutBackdrop(scene.cameras, extent.center, scene.walk_direction, extent.lowest_y, rng());
  scene.light_direction = LightDirection(scene.walk_direction);
  for (const Camera& camera : options.cameras)
    if (!AllPointsInView(camera, extent.body_points, 2.0))
      scene.partial_view_cameras.push_back(camera.name);
  return scene;
}

void PoseSceneMesh(const SynthScene& scene, double frame, ColoredMesh* mesh) {
  const BodyLandmarks body =
      EvaluateLandmarks(scene.landmark_joints, JointTransformsAt(scene.motion, frame));
  BuildBodyMesh(body, scene.shape, scene.look, mesh);
}

MarkerTable TruthMarkers(const SynthScene& scene) {
  const Skeleton& skeleton = scene.motion.skeleton;
  const BodyModel model(skeleton, PoseParameterization::ForSkeleton(skeleton),
                        DefaultSubject(skeleton));
  MarkerTable table;
  table.marker_names = MarkerNames();
  Markers markers;
  for (int f = 0; f < scene.NumFrames(); ++f) {
    model.PoseChannels(scene.motion.frames.row(f).transpose(), nullptr, &markers);
    table.AddFrame(f, markers.ToVector());
  }
  return table;
}

struct ClipRenderer::Impl {
  const SynthScene& scene;
  SynthOptions options;
  std::vector<double> offsets;
  std::vector<cv::Mat> pinhole_backgrounds;  // CV_32FC3
  std::vector<cv::Mat> backgrounds;          // distorted like the frames
  std::vector<DistortionMap> distortion;
  MeshRenderer renderer;
  ColoredMesh mesh, shadow_mesh;

  Impl(const SynthScene& s, const SynthOptions& o) : scene(s), options(o) {
    offsets = SubFrameOffsets(options);
    for (const Camera& camera : scene.cameras) {
      ThrowIfStopRequested();  // each backdrop takes a while; up to 64 cameras
      pinhole_backgrounds.push_back(RenderBackdrop(camera, scene.backdrop));
      distortion.push_back(MakeDistortionMap(camera));
      backgrounds.push_back(Distorted(pinhole_backgrounds.back(), distortion.back()));
    }
  }

  // Person (premultiplied BGR + coverage) and shadow coverage, averaged over
  // the sub-frames, at the camera's size.
  void DrawPerson(const Camera& camera, int frame, cv::Mat* person, cv::Mat* shadow) {
    const int s = options.supersample;
    const Camera big = s == 1 ? camera : ScaleCamera(camera, camera.width * s, camera.height * s);
    *person = cv::Mat::zeros(camera.height, camera.width, CV_32FC4);
    *shadow = cv::Mat::zeros(camera.height, camera.width, CV_32FC1);
    cv::Mat small;
    for (double offset : offsets) {
      PoseSceneMesh(scene, frame + offset, &mesh);
      cv::resize(renderer.Render(mesh, big, scene.light_direction, scene.ambient), small,
                 person->size(), 0, 0, cv::INTER_AREA);
      *person += small;
      if (!options.shadow) continue;
      FlattenOntoGround(mesh, scene.light_direction, scene.backdrop.ground_y_mm, &shadow_mesh);
      cv::resize(renderer.Render(shadow_mesh, big, scene.light_direction, 1.0), small,
                 person->size(), 0, 0, cv::INTER_AREA);
      cv::Mat coverage;
      cv::extractChannel(small, coverage, 3);
      *shadow += coverage;
    }
    *person /= static_cast<double>(offsets.size());
    *shadow /= static_cast<double>(offsets.size());
    if (options.shadow) {
      // A soft edge, as from a light of some extent.
      const double sigma = 0.006 * camera.width;
      cv::GaussianBlur(*shadow, *shadow, cv::Size(), sigma);
    }
  }

  Layers Render(int camera_index, int frame) {
    LLCTRACK_CHECK(camera_index >= 0 && camera_index < static_cast<int>(scene.cameras.size()));
    LLCTRACK_CHECK(frame >= 0 && frame < scene.NumFrames());
    const Camera& camera = scene.cameras[camera_index];
    cv::Mat person, shadow;
    DrawPerson(camera, frame, &person, &shadow);
    std::vector<cv::Mat> channels;
    cv::split(person, channels);
    cv::Mat coverage = channels[3];
    cv::Mat premultiplied;
    cv::merge(std::vector<cv::Mat>{channels[0], channels[1], channels[2]}, premultiplied);

    cv::Mat behind = pinhole_backgrounds[camera_index].clone();
    if (options.shadow) {
      cv::Mat light = 1.0 - options.shadow_strength * shadow;
      cv::Mat light3;
      cv::merge(std::vector<cv::Mat>{light, light, light}, light3);
      behind = behind.mul(light3);
    }
    cv::Mat uncovered = 1.0 - coverage;
    cv::Mat uncovered3;
    cv::merge(std::vector<cv::Mat>{uncovered, uncovered, uncovered}, uncovered3);
    Layers layers;
    layers.clean_bgr = premultiplied + behind.mul(uncovered3);
    layers.clean_bgr = Distorted(layers.clean_bgr, distortion[camera_index]);
    layers.coverage = Distorted(coverage, distortion[camera_index]);
    return layers;
  }
};

ClipRenderer::ClipRenderer(const SynthScene& scene, const SynthOptions& options)
    : impl_(std::make_unique<Impl>(scene, options)) {}
ClipRenderer::~ClipRenderer() = default;

const cv::Mat& ClipRenderer::Background(int camera) const {
  LLCTRACK_CHECK(camera >= 0 && camera < static_cast<int>(impl_->backgrounds.size()));
  return impl_->backgrounds[camera];
}

ClipRenderer::Layers ClipRenderer::RenderLayers(int camera, int frame) {
  return impl_->Render(camera, frame);
}

cv::Mat ClipRenderer::RenderFrame(int camera, int frame) {
  return ExposeFrame(RenderLayers(camera, frame).clean_bgr, impl_->options.sensor,
                     FrameSeed(impl_->options.seed, camera, frame));
}

SynthClip GenerateClip(const Motion& motion, const SynthOptions& options) {
  SynthClip clip;
  clip.scene = PrepareScene(motion, options);
  clip.truth_markers = TruthMarkers(clip.scene);
  ClipRenderer renderer(clip.scene, options);
  const int num_cameras = static_cast<int>(clip.scene.cameras.size());
  clip.frames.resize(num_cameras);
  for (int c = 0; c < num_cameras; ++c) {
    cv::Mat background;
    renderer.Background(c).convertTo(background, CV_8UC3, 255.0);
    clip.backgrounds.push_back(background);
    for (int f = 0; f < clip.scene.NumFrames(); ++f) {
      ThrowIfStopRequested();
      clip.frames[c].push_back(renderer.RenderFrame(c, f));
      if (options.progress) options.progress(c, f, clip.scene.NumFrames());
    }
  }
  return clip;
}

}  // namespace llctrack
