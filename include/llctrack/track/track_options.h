// Everything `llctrack track` can be told, with the defaults of the paper
// (Sec. 4) where it states one. TrackVideo (track/track_pipeline.h) reads it.
#pragma once

#include <functional>
#include <optional>
#include <string>

#include "llctrack/likelihood/background_subtraction.h"
#include "llctrack/likelihood/observation.h"
#include "llctrack/track/auto_init.h"
#include "llctrack/track/body_estimation.h"
#include "llctrack/track/frame_tracker.h"
#include "llctrack/track/heading_guide.h"
#include "llctrack/track/mht.h"
#include "llctrack/track/mht_redetection.h"
#include "llctrack/track/online_trajectory_filter.h"
#include "llctrack/track/particle_filter.h"
#include "llctrack/track/person_follower.h"
#include "llctrack/track/person_region.h"
#include "llctrack/track/pose_smoother.h"
#include "llctrack/track/subject_calibration.h"
#include "llctrack/track/track_method.h"
#include "llctrack/track/track_result.h"
#include "llctrack/track/trajectory_smoother.h"

namespace llctrack {

// Frames the median background takes (`llctrack background`'s default).
inline constexpr int kMedianBackgroundFrames = 63;

// Each method's own settings; only the chosen method's are used.
struct TrackMethodOptions {
  MhtOptions mht;
  MhtRedetectionOptions redetection;  // the MHT's
  ParticleFilterOptions pf = DefaultPfOptions();
  AnnealedParticleFilterOptions apf;
  ParticleFilterOptions gplvm_pf = DefaultGplvmPfOptions();
  // Each filter's diffusion per frame, >= 0: pf's and apf's joint-angle sd
  // is its scale x the mocap's frame-to-frame sd (MotionPriors::pose_step_sd);
  // gplvm-pf's latent sd is its scale x the sd of the GPLVM training
  // trajectory's frame-to-frame step. The filters' own pose_step_sd is
  // filled from these. Defaults: docs/decisions/track_baseline_noise.md.
  double pf_noise_scale = 1.0;
  double apf_noise_scale = 1.0;
  double gplvm_pf_noise_scale = 1.0;
  // The MHT's ground adaptation (GroundAdaptOptions, track/frame_tracker.h):
  // MakeMethodEngine gives it to the MHT's engine, and the other methods'
  // engines none. Default off: docs/decisions/track_ground_adapt.md.
  GroundAdaptOptions mht_ground_adapt;

  // The noise scale of `method` (one of the fields above); nullptr for the
  // MHT, which is not a particle filter.
  double* NoiseScale(TrackMethod method);
  const double* NoiseScale(TrackMethod method) const;

  static ParticleFilterOptions DefaultPfOptions();       // "pf", 2000 particles (Sec. 4)
  static ParticleFilterOptions DefaultGplvmPfOptions();  // "gplvm-pf", 200 particles (Sec. 4)
  bool Check(std::string* error) const;
};

// How the first frame is used.
struct TrackInitOptions {
  AutoInitOptions auto_init;  // the search when no initial pose is given
  // The search starts on the first frame with a person (FrameTrackerOptions'
  // tests) whose silhouette keeps this far (likelihood pixels, >= 0) from
  // the image's left and right borders: a walker coming in from the side is
  // searched for once wholly in.
  int search_border_margin_px = 1;
  // With a given initial pose: measure the subject's shape on frame 0 at it
  // (track/subject_calibration.h), track with the measured body, and scale
  // the MHT's silhouette placements (PlacementDepthScale). Not with a
  // searched initial pose. Default: docs/decisions/track_subject_calibration.md.
  bool calibrate_subject = false;
  SubjectCalibrationOptions calibration;
  // For a body that is only the nominal body of a height (track without
  // --subject, body/body_proportions.h): measure its scale and radii on
  // frame 0 (track/body_estimation.h) at the given initial pose, or without
  // one at the pose the frame-0 search found with the nominal body (the
  // engine then starts there again with the estimate); track with the
  // estimate and scale the MHT's silhouette placements (PlacementDepthScale,
  // docs/decisions/track_placement_depth_scale.md; searched pose:
  // docs/decisions/track_side_on_iou.md). Excludes calibrate_subject (the
  // estimate measures the radii).
  bool estimate_body = false;
  BodyEstimationOptions body_estimation;

  bool Check(std::string* error) const;
};

// What follows the per-frame pass.
struct TrackPassOptions {
  // Smooth every method's pelvis trajectory over the whole video after the
  // last frame (track/trajectory_smoother.h); false: the per-frame estimates,
  // as online tracking gives them. Default: docs/decisions/track_smoothing.md.
  // With TrackOptions::online the smoother's causal counterpart runs
  // instead, frame by frame (track/online_trajectory_filter.h); false there:
  // each frame's own estimate. Default: docs/decisions/track_online_filter.md.
  bool smooth_trajectory = true;
  TrajectorySmootherOptions smoother;
  OnlineFilterOptions online_filter;
  // MHT with smooth_trajectory: when the heading guide triggers
  // (track/heading_guide.h), track the video again with the travel heading
  // as the MHT's heading prior, heading_guide.guided_passes times, each pass
  // guided by the one before. Default: docs/decisions/track_heading_guide.md.
  bool guide_heading = true;
  HeadingGuideOptions heading_guide;
  // MHT with smooth_trajectory, offline: after the last pass, the estimates'
  // joint angles and heading smoothed over time (track/pose_smoother.h;
  // pose_smoother.sd_s = 0 turns it off).
  PoseSmootherOptions pose_smoother;

  bool Check(std::string* error) const;
};

// Which MHT `method` kMht runs (`llctrack track --mht-variant`).
//   kOurs   MhtOptions and MhtRedetectionOptions as given (the defaults:
//           the latent-flow predictor, re-detection, the mean pelvis).
//   kPaper  Algorithm 2 as published (UsePaperMht): every initial mode at a
//           cluster centre, the constant-velocity latent predictor, the
//           learned global dynamics alone, the heaviest mode as the
//           estimate, no re-detection; always online. What differs and why:
//           docs/decisions/track_mht_variant.md.
enum class MhtVariant { kOurs, kPaper };

// "ours", "paper".
const char* MhtVariantName(MhtVariant variant);
// Throws llctrack::Error "source: unknown MHT variant 'x' (expected ours or paper)".
MhtVariant ParseMhtVariant(const std::string& name, const std::string& source);

// Whom to track when several people are in view (track/person_region.h).
struct TrackPersonOptions {
  // The person's box in the start frame, frame pixels (x, y the top-left
  // corner); when set, every frame's silhouette is cut to the person's
  // region. None: the whole frame's silhouette is the person's.
  std::optional<cv::Rect2d> start_box_px;
  PersonRegionOptions region;
  // Follows the person's box on the foreground (track/person_follower.h);
  // every later frame's region is its box grown by region.margin.
  PersonFollowerOptions follower;

  bool Check(std::string* error) const;
};

struct TrackOptions {
  TrackMethod method = TrackMethod::kMht;
  // kPaper needs method kMht; TrackVideo then applies UsePaperMht.
  MhtVariant mht_variant = MhtVariant::kOurs;
  // Causal tracking: frame t's output depends on frames 0..t only, for every
  // method. TrackVideo then neither smooths the trajectory over the video nor
  // runs guided passes (both read the whole video; with smooth_trajectory
  // the pelvis is filtered causally instead, TrackPassOptions), and needs a
  // background image (a
  // background learned from the video is learned from all of its frames).
  // Frame 0's subject calibration or body estimate and the frame-0 search
  // use frame 0 only, and stay. Default off: docs/decisions/track_mht_variant.md.
  bool online = false;
  // The per-frame engine: likelihood, ground contact, person-absent tests, seed.
  FrameTrackerOptions frame = DefaultFrameOptions();
  // The likelihood image: 320 x 240 (docs/decisions/track_resolution.md).
  ObservationOptions observation = DefaultObservation();
  SilhouetteOptions silhouette;
  TrackMethodOptions methods;
  TrackInitOptions init;
  TrackPassOptions passes;
  int max_frames = 0;  // > 0: track only the first max_frames frames
  // Without a background image: the background learned from the video, the
  // temporal median of kMedianBackgroundFrames frames spread over it (as
  // `llctrack background`) or MOG2. Default:
  // docs/decisions/track_default_background.md.
  BackgroundModelKind learned_background = BackgroundModelKind::kMedian;
  // > 0: the video's frame rate, frames/s, in (0, 1000], instead of the
  // container's. 0: the container's, or 30 when it has none.
  double fps = 0.0;
  // The video frame (0-based) tracking starts at, >= 0: the initial pose is
  // this frame's, and every FrameResult::frame is the video's own number.
  int start_frame = 0;
  TrackPersonOptions person;
  // Keep each frame's silhouette as the tracker saw it (FrameResult::silhouette).
  bool keep_silhouettes = false;

  // Called after each frame with its result and the number of frames to track.
  std::function<void(const FrameResult&, int)> progress;

  // The likelihood resolution, pixels, and the outline sample spacing that
  // keeps the analytic likelihood's samples per hypothesis those of 1 pixel
  // spacing at 160 x 120 (width / 160 pixels, at least 1); the fast analytic
  // model's side step likewise (its default x that factor, at most 10).
  void SetResolution(int width_px, int height_px);

  static FrameTrackerOptions DefaultFrameOptions();  // sample spacing for 320 x 240
  static ObservationOptions DefaultObservation();    // 320 x 240
  // False for a failing part, or for mht_variant kPaper with another method.
  bool Check(std::string* error) const;
};

// The paper's MHT (Sec. 3.3, Algorithm 2) on *options: mht_variant kPaper,
// online, MhtOptions::centre_initial_modes, flow_blend 0 (the constant-
// velocity predictor), velocity_damping 1, motion_gain 0 (the global
// translation by the learned linear dynamics alone, Sec. 4), mean_pelvis
// false, the training pace (MhtOptions::pace off), no re-detection
// (MhtRedetectionOptions::modes 0), no causal trajectory filter
// (smooth_trajectory false) and no ground adaptation (mht_ground_adapt
// off). Every other setting, which the paper does not state, is kept.
// Idempotent.
void UsePaperMht(TrackOptions* options);

}  // namespace llctrack
