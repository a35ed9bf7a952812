#include "llctrack/track/track_options.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "llctrack/util/check_failure.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

// Outline samples about as many per hypothesis as 1 pixel apart at 160 x 120.
double SampleSpacingForWidth(int width_px) { return std::max(1.0, width_px / 160.0); }
// The fast analytic model's side step scaled the same way from its
// LikelihoodOptions default (at 160 pixels wide).
double FastSideStepForWidth(int width_px) {
  return std::min(10.0, LikelihoodOptions().fast_side_step_px * SampleSpacingForWidth(width_px));
}

}  // namespace

ParticleFilterOptions TrackMethodOptions::DefaultPfOptions() {
  ParticleFilterOptions options;
  options.method = "pf";
  options.particles = 2000;  // paper Sec. 4
  return options;
}

ParticleFilterOptions TrackMethodOptions::DefaultGplvmPfOptions() {
  ParticleFilterOptions options;
  options.method = "gplvm-pf";
  options.particles = 200;  // paper Sec. 4
  return options;
}

double* TrackMethodOptions::NoiseScale(TrackMethod method) {
  return const_cast<double*>(std::as_const(*this).NoiseScale(method));
}

const double* TrackMethodOptions::NoiseScale(TrackMethod method) const {
  switch (method) {
    case TrackMethod::kParticleFilter:
      return &pf_noise_scale;
    case TrackMethod::kAnnealedParticleFilter:
      return &apf_noise_scale;
    case TrackMethod::kGplvmParticleFilter:
      return &gplvm_pf_noise_scale;
    case TrackMethod::kMht:
      break;
  }
  return nullptr;
}

bool TrackMethodOptions::Check(std::string* error) const {
  const CheckFailure fail(error, "track: ");
  if (!mht.Check(error) || !redetection.Check(error)) return false;
  if (!mht_ground_adapt.Check(error)) return false;
  // Pose dims are only known with the model; the diffusion is filled in then.
  if (pf.particles < 1 || gplvm_pf.particles < 1) {
    return fail("particles must be >= 1");
  }
  if (!(pf.temperature > 0) || !(gplvm_pf.temperature > 0)) {
    return fail("particle filter temperatures must be > 0");
  }
  if (apf.layers < 1 || apf.particles < 2 || !(apf.survival_rate > 0 && apf.survival_rate < 1)) {
    return fail("apf needs layers >= 1, particles >= 2 and survival_rate in (0, 1)");
  }
  if (!(pf_noise_scale >= 0) || !(apf_noise_scale >= 0) || !(gplvm_pf_noise_scale >= 0) ||
      !std::isfinite(pf_noise_scale + apf_noise_scale + gplvm_pf_noise_scale)) {
    return fail("noise scales must be finite and >= 0");
  }
  return true;
}

bool TrackInitOptions::Check(std::string* error) const {
  if (calibrate_subject && estimate_body) {
    if (error != nullptr) *error = "track: calibrate_subject and estimate_body exclude each other";
    return false;
  }
  if (search_border_margin_px < 0) {
    return CheckFailure(error, "track: ")("search_border_margin_px must be >= 0");
  }
  return auto_init.Check(error) && calibration.Check(error) && body_estimation.Check(error);
}

bool TrackPassOptions::Check(std::string* error) const {
  return heading_guide.Check(error) && smoother.Check(error) && online_filter.Check(error) &&
         pose_smoother.Check(error);
}

FrameTrackerOptions TrackOptions::DefaultFrameOptions() {
  FrameTrackerOptions options;
  options.likelihood_options.sample_spacing_px = SampleSpacingForWidth(DefaultObservation().width);
  options.likelihood_options.fast_side_step_px = FastSideStepForWidth(DefaultObservation().width);
  return options;
}

ObservationOptions TrackOptions::DefaultObservation() {
  ObservationOptions options;
  options.width = 320;
  options.height = 240;
  return options;
}

void TrackOptions::SetResolution(int width_px, int height_px) {
  observation.width = width_px;
  observation.height = height_px;
  frame.likelihood_options.sample_spacing_px = SampleSpacingForWidth(width_px);
  frame.likelihood_options.fast_side_step_px = FastSideStepForWidth(width_px);
}

const char* MhtVariantName(MhtVariant variant) {
  return variant == MhtVariant::kPaper ? "paper" : "ours";
}

MhtVariant ParseMhtVariant(const std::string& name, const std::string& source) {
  for (MhtVariant variant : {MhtVariant::kOurs, MhtVariant::kPaper}) {
    if (name == MhtVariantName(variant)) return variant;
  }
  ThrowFileError(source, "unknown MHT variant '" + name + "' (expected ours or paper)");
}

void UsePaperMht(TrackOptions* options) {
  options->mht_variant = MhtVariant::kPaper;
  options->online = true;
  MhtOptions& mht = options->methods.mht;
  mht.centre_initial_modes = true;  // Sec. 3.3: the cluster centres as the initial modes
  mht.flow_blend = 0.0;             // Algorithm 2: a constant-velocity predictor
  mht.velocity_damping = 1.0;
  mht.motion_gain = 0.0;  // Sec. 4: the learned linear dynamics of the translation
  mht.mean_pelvis = false;
  options->frame.mean_mode_pose = false;             // the heaviest mode's maximum, as published
  mht.pace.enabled = false;                          // the learned dynamics' own pace
  mht.ray_search.enabled = false;                    // the dynamics' prior alone on the depth
  mht.person_region = false;                         // free slots at any cluster
  options->methods.redetection.modes = 0;            // no re-detection, turn or lost-track modes
  options->passes.smooth_trajectory = false;         // each frame's own estimate
  options->methods.mht_ground_adapt.probe_mm = 0.0;  // the initial pose's ground throughout
}

bool TrackPersonOptions::Check(std::string* error) const {
  if (start_box_px) {
    const cv::Rect2d& box = *start_box_px;
    if (!(std::isfinite(box.x) && std::isfinite(box.y) && box.width > 0 && box.height > 0 &&
          std::isfinite(box.width) && std::isfinite(box.height))) {
      return CheckFailure(error, "track: ")(
          "the person box must have a finite position and a "
          "positive width and height");
    }
  }
  return region.Check(error) && follower.Check(error);
}

bool TrackOptions::Check(std::string* error) const {
  if (mht_variant == MhtVariant::kPaper && method != TrackMethod::kMht) {
    return CheckFailure(error, "track: ")("the paper's MHT variant needs method mht");
  }
  if (!frame.Check(error) || !observation.Check(error) || !silhouette.Check(error)) return false;
  if (!methods.Check(error) || !init.Check(error) || !passes.Check(error)) return false;
  if (max_frames < 0) return CheckFailure(error, "track: ")("max_frames must be >= 0");
  if (!(fps >= 0.0 && fps <= 1000.0))
    return CheckFailure(error, "track: ")("fps must be in [0, 1000]");
  if (start_frame < 0) return CheckFailure(error, "track: ")("start_frame must be >= 0");
  return person.Check(error);
}

}  // namespace llctrack
