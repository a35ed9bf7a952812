#include "llctrack/track/method_factory.h"

#include <cmath>
#include <string>

#include "llctrack/track/motion_priors.h"
#include "llctrack/track/pose_decoder.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

// Per-frame random-walk sd of the GPLVM latent point: the training
// trajectory's frame-to-frame displacement spread (about its mean).
Eigen::VectorXd GplvmLatentStepSd(const Gplvm& gplvm) {
  const LatentDynamics& d = gplvm.dynamics();
  if (d.displacement_count < 2) {
    throw Error("gplvm-pf: the GPLVM has no frame-to-frame statistics (trained on single frames)");
  }
  return d.displacement_covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
}

void CheckModel(const TrackingModel& model, const BodyModel& body) {
  const int dims = body.pose_parameterization().Dims();
  if (model.pose.ComponentNames() != body.pose_parameterization().ComponentNames()) {
    throw Error("track: the model's pose vector differs from the body model's");
  }
  if (model.latent.dim() != dims) {
    throw Error("track: the latent model has " + std::to_string(model.latent.dim()) +
                " joint angles, the pose vector " + std::to_string(dims));
  }
  CheckPriorsMatch(model.priors, model.pose, "motion priors");
}

// The plain filters' diffusion in joint angles: noise_scale x the mocap's
// frame-to-frame sd, every sample clamped into the body's joint limits.
void SetJointAngleDiffusion(double noise_scale, const MotionPriors& priors, const BodyModel& body,
                            ParticleDiffusion* diffusion) {
  diffusion->pose_step_sd = noise_scale * priors.pose_step_sd;
  diffusion->pose_limits = PoseLimitsFor(body.pose_parameterization(), body.skeleton());
}

}  // namespace

MethodEngine MakeMethodEngine(const TrackOptions& options, const TrackingModel& model,
                              const BodyModel& body, double frame_interval_s) {
  std::string error;
  if (!options.Check(&error)) throw Error(error);
  if (!(frame_interval_s > 0) || !std::isfinite(frame_interval_s)) {
    throw Error("track: the frame interval must be positive");
  }
  CheckModel(model, body);
  const int dims = body.pose_parameterization().Dims();
  const MotionPriors priors = model.priors.ForInterval(frame_interval_s);
  const TrackMethodOptions& methods = options.methods;

  std::unique_ptr<PoseDecoder> decoder;
  std::unique_ptr<Tracker> tracker;
  std::unique_ptr<MhtRedetection> redetection;
  MhtTracker* mht_tracker = nullptr;
  switch (options.method) {
    case TrackMethod::kMht: {
      // The body model lets init.json's pose be mapped to g by its markers.
      decoder = std::make_unique<LlcDecoder>(model.latent, &body);
      // Algorithm 2 learns no latent flow: its modes start at rest.
      const bool paper = options.mht_variant == MhtVariant::kPaper;
      auto mht = std::make_unique<MhtTracker>(methods.mht, model.latent.clusters(), priors.dynamics,
                                              paper ? LatentFlow() : priors.latent_flow);
      mht->SetClusterPersons(model.cluster_person);
      redetection =
          std::make_unique<MhtRedetection>(methods.redetection, mht.get(), body, model.latent,
                                           options.init.auto_init, methods.mht, priors.dynamics);
      mht_tracker = mht.get();
      tracker = std::move(mht);
      break;
    }
    case TrackMethod::kParticleFilter: {
      decoder = std::make_unique<JointAngleDecoder>(dims);
      ParticleFilterOptions pf = methods.pf;
      SetJointAngleDiffusion(methods.pf_noise_scale, priors, body, &pf.diffusion);
      tracker = std::make_unique<ParticleFilter>(pf, dims, priors.dynamics);
      break;
    }
    case TrackMethod::kAnnealedParticleFilter: {
      decoder = std::make_unique<JointAngleDecoder>(dims);
      AnnealedParticleFilterOptions apf = methods.apf;
      SetJointAngleDiffusion(methods.apf_noise_scale, priors, body, &apf.diffusion);
      tracker = std::make_unique<AnnealedParticleFilter>(apf, dims, priors.dynamics);
      break;
    }
    case TrackMethod::kGplvmParticleFilter: {
      if (model.gplvm.LatentDims() == 0) throw Error("gplvm-pf: no GPLVM model was given");
      if (model.gplvm.PoseDims() != dims) {
        throw Error("gplvm-pf: the GPLVM has " + std::to_string(model.gplvm.PoseDims()) +
                    " joint angles, the pose vector " + std::to_string(dims));
      }
      decoder = std::make_unique<GplvmDecoder>(model.gplvm);
      ParticleFilterOptions pf = methods.gplvm_pf;
      pf.diffusion.pose_step_sd = methods.gplvm_pf_noise_scale * GplvmLatentStepSd(model.gplvm);
      tracker = std::make_unique<ParticleFilter>(pf, model.gplvm.LatentDims(), priors.dynamics);
      break;
    }
  }
  MethodEngine result;
  result.mht_redetection = redetection.get();
  result.mht = mht_tracker;
  // The ground adaptation is the MHT's (TrackMethodOptions::mht_ground_adapt).
  FrameTrackerOptions frame = options.frame;
  frame.ground_adapt =
      options.method == TrackMethod::kMht ? methods.mht_ground_adapt : GroundAdaptOptions();
  result.engine = std::make_unique<FrameTracker>(frame, body, std::move(decoder),
                                                 std::move(tracker), std::move(redetection));
  return result;
}

}  // namespace llctrack
