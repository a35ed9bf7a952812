// Shared fixture for the likelihood tests: the test subject's body model
// (CMU subject 39, bundled), a camera looking at it, and a synthetic
// observation — the true body rendered at 640x480 with every radius 8 %
// larger than the model's (so the truth is not a pixel-exact copy of the
// model), then reduced to the likelihood resolution.
#pragma once

#include <memory>
#include <mutex>

#include "llctrack/body/body_model.h"
#include "llctrack/body/subject.h"
#include "llctrack/likelihood/observation.h"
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

}  // namespace llctrack::testing
