// Shared fixture for the likelihood tests: the test subject's body model
// (CMU subject 39, bundled), a camera looking at it, and a synthetic
// observation — the true body rendered at 640x480 with every radius 8 %
// larger than the model's (so the truth is not a pixel-exact copy of the
// model), then reduced to the likelihood resolution.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <random>
#include <vector>

#include "llctrack/body/body_model.h"
#include "llctrack/body/subject.h"
#include "llctrack/likelihood/observation.h"
#include "llctrack/likelihood/perturbation_study.h"
#include "llctrack/mocap/asf_amc.h"
#include "llctrack/render/gl_context.h"
#include "llctrack/render/renderer.h"
#include "test_paths.h"

namespace llctrack::testing {

struct LikelihoodScene {
  Motion motion;
  std::unique_ptr<BodyModel> model;

  static const LikelihoodScene& Get() {
    static std::once_flag once;
    static std::unique_ptr<LikelihoodScene> scene;
    std::call_once(once, [] {
      scene = std::make_unique<LikelihoodScene>();
      scene->motion = ReadAsfAmc(AssetPath("cmu/amc/39/39_01.amc"));
      const Skeleton& skeleton = scene->motion.skeleton;
      scene->model = std::make_unique<BodyModel>(
          skeleton, PoseParameterization::ForSkeleton(skeleton), DefaultSubject(skeleton));
    });
    return *scene;
  }

  Eigen::VectorXd Channels(int frame) const { return motion.frames.row(frame).transpose(); }

  BodyGeometry Geometry(const Eigen::VectorXd& channels) const {
    BodyGeometry geometry;
    model->PoseChannels(channels, &geometry, nullptr);
    return geometry;
  }

  // A camera 4.5 m from the pelvis, diagonally to the walking person, 640x480.
  Camera CameraFor(int frame) const {
    const std::vector<Eigen::Vector3d> joints =
        ComputeJointPositions(motion.skeleton, Channels(frame));
    const Eigen::Vector3d pelvis = joints.front();
    const Eigen::Vector3d target(pelvis.x(), pelvis.y() * 0.95, pelvis.z());
    const Eigen::Vector3d center = target + Eigen::Vector3d(3200, 400, 3200);
    return LookAtCamera(center, target, 640, 480, 50.0);
  }
};

// The geometry with every radius scaled (the "true person" is a bit wider).
inline BodyGeometry Widened(BodyGeometry geometry, double factor) {
  for (TaperedCylinder& part : geometry.parts) {
    part.start_radius_mm *= factor;
    part.end_radius_mm *= factor;
  }
  return geometry;
}

// Renders `truth` at the camera's full size and builds the observation.
inline Observation SyntheticObservation(const BodyGeometry& truth, const Camera& camera,
                                        const ObservationOptions& options) {
  GlContext context;
  Renderer renderer(context);
  const RenderedView view =
      renderer.Render(Widened(truth, 1.08), camera, camera.width, camera.height);
  return MakeObservation(view.silhouette, camera, options);
}

// The scene's observation of `frame` at width x (3/4 width) likelihood pixels.
inline Observation SceneObservation(int frame, int width) {
  const LikelihoodScene& scene = LikelihoodScene::Get();
  ObservationOptions options;
  options.width = width;
  options.height = width * 3 / 4;
  return SyntheticObservation(scene.Geometry(scene.Channels(frame)), scene.CameraFor(frame),
                              options);
}

// `body` with every part moved by `shift` (mm).
inline BodyGeometry Translated(BodyGeometry body, const Eigen::Vector3d& shift) {
  for (TaperedCylinder& part : body.parts) {
    part.start_mm += shift;
    part.end_mm += shift;
  }
  return body;
}

// Hypotheses for checking an analytic kernel against another computation at
// `frame` of the scene: `count` perturbations of the true pose from mild to
// gross (limbs across the torso, parts leaving the image), then the true body
// shifted across the image border (4 bodies), with every other part squeezed
// to zero radius, and moved 90 % of the way to the camera.
inline std::vector<BodyGeometry> AnalyticCheckHypotheses(int frame, int count, std::uint64_t seed) {
  const LikelihoodScene& scene = LikelihoodScene::Get();
  std::mt19937_64 rng(seed);
  std::vector<BodyGeometry> batch;
  const PerturbationLevel levels[] = {{4, 10}, {12, 60}, {30, 200}, {60, 600}};
  for (const PerturbationLevel& level : levels) {
    for (const Eigen::VectorXd& channels :
         PerturbChannels(scene.Channels(frame), *scene.model, level, count / 4, &rng)) {
      batch.push_back(scene.Geometry(channels));
    }
  }
  const BodyGeometry truth = scene.Geometry(scene.Channels(frame));
  const Camera camera = scene.CameraFor(frame);
  const Eigen::Vector3d right = camera.R.row(0).transpose();
  const Eigen::Vector3d forward = camera.R.row(2).transpose();
  for (double shift_mm : {-2600.0, -1900.0, 1800.0, 2500.0}) {
    batch.push_back(Translated(truth, shift_mm * right));
  }
  BodyGeometry thin = truth;
  for (size_t i = 0; i < thin.parts.size(); i += 2) {
    thin.parts[i].start_radius_mm = 0.0;
    thin.parts[i].end_radius_mm = 0.0;
  }
  batch.push_back(thin);
  const Eigen::Vector3d to_camera = camera.CenterInWorld() - truth.parts.front().start_mm;
  batch.push_back(Translated(truth, 0.9 * to_camera + 100.0 * forward));
  return batch;
}

}  // namespace llctrack::testing
