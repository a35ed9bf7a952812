// Tracking a video end to end (`llctrack track`), as a library: the CLI and
// the experiments call these functions.
//
// Per frame: the frame's silhouette by background subtraction
// (likelihood/background_subtraction.h), the Observation at the likelihood
// resolution (likelihood/observation.h), then one tracker step
// (track/tracker.h) that scores whole batches of hypotheses through
// HypothesisCost (decode -> body model -> likelihood). A frame whose
// silhouette is (nearly) empty is "person absent": the tracker only predicts,
// and the frame is marked instead of matched against nothing.
//
// Methods (paper Sec. 4 budgets by default):
//   mht       MhtTracker in the LLC latent space, 10 modes       (track/mht.h)
//   pf        ParticleFilter over all joint angles, 2000 particles (track/particle_filter.h)
//   apf       AnnealedParticleFilter, 10 layers x 100 particles
//   gplvm-pf  ParticleFilter in the GPLVM latent space, 200 particles, poses from the GP mean
// Pelvis and heading follow the learned global dynamics in every method.
#pragma once

#include <Eigen/Core>
#include <deque>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "llctrack/body/body_model.h"
#include "llctrack/body/markers.h"
#include "llctrack/camera/camera.h"
#include "llctrack/eval/marker_table.h"
#include "llctrack/learn/gplvm.h"
#include "llctrack/learn/latent_model.h"
#include "llctrack/likelihood/background_subtraction.h"
#include "llctrack/likelihood/likelihood.h"
#include "llctrack/likelihood/observation.h"
#include "llctrack/track/auto_init.h"
#include "llctrack/track/heading_guide.h"
#include "llctrack/track/hypothesis_cost.h"
#include "llctrack/track/mht.h"
#include "llctrack/track/motion_priors.h"
#include "llctrack/track/particle_filter.h"
#include "llctrack/track/pose_decoder.h"
#include "llctrack/track/subject_calibration.h"
#include "llctrack/track/tracking_model.h"
#include "llctrack/track/trajectory_smoother.h"

namespace llctrack {

enum class TrackMethod { kMht, kParticleFilter, kAnnealedParticleFilter, kGplvmParticleFilter };

// "mht", "pf", "apf", "gplvm-pf".
const char* TrackMethodName(TrackMethod method);
// Throws llctrack::Error "source: unknown tracking method 'x' (expected ...)".
TrackMethod ParseTrackMethod(const std::string& name, const std::string& source);

struct FrameResult {
  int frame = 0;
  bool person_absent = false;  // empty silhouette: predicted, not measured
  // Silhouette over (almost) the whole image: a lighting change or a moved
  // camera, not a person; predicted, not measured, like person_absent.
  bool foreground_everywhere = false;
  PoseState pose;  // the estimate (its pelvis smoothed, see TrackOptions)
  Eigen::Vector3d tracked_pelvis_mm = Eigen::Vector3d::Zero();  // the tracker's own pelvis
  Markers markers;                                              // its 15 markers, world mm
  double cost = 0;            // likelihood cost of the estimate (0 when absent)
  int evaluations = 0;        // hypotheses scored
  double ms = 0;              // tracker step (prediction, scoring, update), milliseconds
  double observation_ms = 0;  // silhouette + observation
  // Tracked in the heading-guided second pass (TrackOptions::guide_heading),
  // with this frame's guide heading when it had one.
  bool guided = false;
  std::optional<double> guide_heading_rad;
  nlohmann::json summary = nlohmann::json::object();  // modes / particles (tracker-specific)
};

struct TrackOptions {
  TrackMethod method = TrackMethod::kMht;
  // Likelihood engine: "raster" (default: batched OSMesa rendering) or
  // "analytic" (projected outlines, no rendering). At 320 x 240 on 2 cores
  // the raster path scores about 4x the hypotheses per second (PERFORMANCE.md:
  // 5,500 against 1,300), and over CMU 39 clips 01/05/09 x 4 cameras the MHT's
  // mean error with either is within a few mm (128.6 raster, 123 analytic).
  std::string likelihood = "raster";
  // Likelihood resolution 320 x 240 with outline samples every 2 pixels
  // (DefaultObservation, DefaultLikelihoodOptions): a walker 6-8 m from a
  // 55-degree camera is only 35-60 pixels tall at 160 x 120, where one pixel
  // is 5 cm; at 320 x 240 the MHT's error fell from 145 to 112 mm on CMU 39
  // (clips 01 and 05, 4 cameras each). Sampling every 2 pixels keeps the
  // analytic likelihood's cost per hypothesis near that at 160 x 120.
  LikelihoodOptions likelihood_options = DefaultLikelihoodOptions();
  ObservationOptions observation = DefaultObservation();  // resolution and chamfer truncation
  SilhouetteOptions silhouette;

  MhtOptions mht;
  ParticleFilterOptions pf = DefaultPfOptions();
  AnnealedParticleFilterOptions apf;
  ParticleFilterOptions gplvm_pf = DefaultGplvmPfOptions();
  // The plain filters' joint-angle diffusion per frame is joint_noise_scale x
  // the mocap's frame-to-frame sd (MotionPriors::pose_step_sd); GPLVM-PF's
  // latent diffusion is latent_noise_scale x the sd of the GPLVM training
  // trajectory's frame-to-frame displacement. (The pose_step_sd fields of
  // pf/apf/gplvm_pf are filled from these and ignored when set.)
  double joint_noise_scale = 1.0;
  double latent_noise_scale = 1.0;

  AutoInitOptions auto_init;
  // With a given initial pose (init.json): measure the subject's shape on
  // frame 0 at that pose (track/subject_calibration.h), track every method
  // with the measured body, and correct the MHT's silhouette placements by
  // their depth error on frame 0 (FrameTracker::CalibratePlacement). Not
  // with --init auto, whose pose and depth are themselves searched with the
  // given shape. Off by default, not shown to help: MHT over CMU 39 clips
  // 01/05/09 x 4 cameras x seeds 1-3 (36 runs) 63.4 mm against 69.4 without
  // (with SubjectCalibrationOptions::radius_margin 1.1, chosen on these
  // runs), but 72.4 against 72.7 on the 10 other clips x 4 cameras and 149
  // against 136 on the chained long walk (docs/PERFORMANCE.md).
  bool calibrate_subject = false;
  SubjectCalibrationOptions calibration;
  // Ground contact (HypothesisCost::SetGround): the ground is the lowest
  // point of the initial pose (init.json's, or --init auto's, as the
  // method's pose coordinates represent it), and every hypothesis of every
  // method stands on it. Over CMU 39 clips 01/05/09 x 4 cameras, seeds 1-3
  // (36 MHT runs, before re-detection): mean error 86.4 mm with contact (20
  // runs below 80 mm), 95.4 mm without (16). Off for a walker on stairs or
  // slopes, or a runner (a flight phase).
  bool ground_contact = true;
  // After the last frame, every method's pelvis trajectory is smoothed over
  // the whole video (track/trajectory_smoother.h) and the poses and markers
  // moved with it; track.json keeps the tracker's own pelvis per frame. The
  // trackers' depth along the viewing ray is their largest error
  // (PERFORMANCE.md, "Where the MHT's error is"), and a walk's bearings fix
  // it better than each frame's silhouette size. Over the 52 CMU 39 clip
  // runs (seed 1) the MHT's mean error falls from 71.3 to 55.3 mm (51 runs
  // below 80 mm against 41); on the chained long walk, whose turns every
  // 3 s the smoother must follow, from 136.7 to 134.0. false: the trackers'
  // per-frame estimates, as online tracking gives them.
  bool smooth_trajectory = true;
  TrajectorySmootherOptions smoother;
  // MHT only, with smooth_trajectory: when the smoothed trajectory's
  // direction of travel and the tracked heading disagree
  // (track/heading_guide.h: a turn the tracker did not follow), the video is
  // tracked again with each frame's travel heading as a prior on the MHT's
  // heading (MhtTracker::SetHeadingPrior), and smoothed again,
  // HeadingGuideOptions::guided_passes times, each pass guided by the one
  // before; the last pass is the result. On the 52 CMU 39 clip runs (straight walks)
  // it never triggers, so their results and speed are the first pass's (on
  // a second seed it triggers on 3 of 52, pooled 61.4 -> 61.0 mm); on
  // the chained long walk (4 cameras, seed 1) the mean error per run fell
  // from 114-153 mm to 102-115, the frames over 200 mm from 12-35 % to
  // 11-13 %, at twice the tracking time; on a second seed the heading and
  // pose were again corrected (heading 14-27 -> 12-14 degrees off per run)
  // but the depth came out worse and the total rose (102-133 -> 114-142 mm;
  // docs/PERFORMANCE.md, "The heading guide"). false: one pass, as before.
  bool guide_heading = true;
  HeadingGuideOptions heading_guide;
  // A frame is "person absent" when its silhouette covers less than this
  // fraction of the likelihood image (0.001 of 160 x 120 = 19 pixels).
  double min_person_area_fraction = 0.001;
  // A frame is "foreground everywhere" when its silhouette covers more than
  // this fraction (a person seen whole fills far less).
  double max_foreground_fraction = 0.9;

  std::uint64_t seed = 1;  // the tracker's only source of randomness
  int max_frames = 0;      // > 0: track only the first max_frames frames

  // Called after each frame with its result and the number of frames to track.
  std::function<void(const FrameResult&, int)> progress;

  // The likelihood resolution, and the outline sample spacing that keeps
  // the analytic likelihood's samples per hypothesis near those 1 pixel
  // apart at 160 x 120 (2 pixels at 320 x 240).
  void SetResolution(int width_px, int height_px);

  static LikelihoodOptions DefaultLikelihoodOptions();   // sample_spacing_px 2
  static ObservationOptions DefaultObservation();        // 320 x 240
  static ParticleFilterOptions DefaultPfOptions();       // "pf", 2000 particles
  static ParticleFilterOptions DefaultGplvmPfOptions();  // "gplvm-pf", 200 particles
  bool Check(std::string* error) const;
};

struct TrackResult {
  std::string method;
  std::string likelihood;
  double fps = 30.0;  // the video's frame rate
  bool auto_init = false;
  nlohmann::json init_report = nlohmann::json::object();  // --init auto's search
  std::optional<SubjectCalibration> calibration;          // when the subject was measured
  double placement_depth_scale = 1.0;  // FrameTracker::CalibratePlacement's, or 1
  // When the pelvis trajectory was smoothed: the smoother's options and its
  // SmoothedTrajectory's passes, manoeuvre frames and mean pace (none when
  // the pace is off).
  struct Smoothing {
    TrajectorySmootherOptions options;
    int passes = 0;
    int maneuver_frames = 0;
    std::optional<double> mean_pace_mm_s;
  };
  std::optional<Smoothing> smoothing;
  // When the heading guide was considered (MHT, smoothed): whether it
  // triggered guided passes, the first pass's largest disagreement and,
  // after the guided passes, the last one's, how many guided passes ran
  // (0 untriggered), the frames the last guide covered and the time of every
  // pass before the last (counted in the timing: the result cost them all).
  struct HeadingGuideRecord {
    HeadingGuideOptions options;
    bool triggered = false;
    double first_pass_max_disagreement_rad = 0.0;
    double last_pass_max_disagreement_rad = 0.0;
    int guided_passes = 0;
    int guided_frames = 0;
    double earlier_passes_ms = 0.0;
  };
  std::optional<HeadingGuideRecord> heading_guide;
  std::vector<FrameResult> frames;

  // markers.csv's table (eval/marker_table.h), frames 0..F-1.
  MarkerTable Markers() const;
  // track.json (docs/formats/track.md).
  nlohmann::json ToJson() const;
};

// The per-frame engine, for callers that make their own observations.
class FrameTracker {
 public:
  // Builds the method's decoder, likelihood and tracker. Throws
  // llctrack::Error when the options fail Check(), the method needs a model
  // part that is missing (gplvm-pf without a GPLVM), or the model's parts
  // disagree on the pose vector.
  FrameTracker(const TrackOptions& options, const TrackingModel& model, const BodyModel& body,
               double frame_interval_s);
  ~FrameTracker();

  // Starts from a known pose of the first frame to be tracked (init.json's
  // frame 0): the first Track() call reports it (scored on its observation)
  // and later calls predict from it.
  void Initialize(const PoseState& pose);
  // Starts from a search on the first frame (track/auto_init.h); returns the
  // pose found. Throws llctrack::Error when the frame shows no person.
  PoseState InitializeAuto(const Observation& first, nlohmann::json* report = nullptr);
  // With Initialize()'s pose known to be `first`'s: measures how far the
  // silhouette placement (PelvisFromSilhouette, the MHT's re-detections)
  // misjudges the pose's distance from the camera on this body, and scales
  // every later placement's distance by the ratio (true / placed), clamped
  // to [0.8, 1.25] (a person partly out of view). Returns the ratio; 1 and no
  // change when `first` shows no person. The box-height placement is a
  // proxy whose bias depends on how the body's outline differs from the
  // person's: +63 mm on average for the default subject on CMU 39 clips
  // 01/05/09 x 4 cameras, +240 for the frame-0-measured one (whose head
  // reaches the hair), -20 (mean |error| 60 mm) with the ratio applied.
  double CalibratePlacement(const Observation& first);

  // One frame (call Initialize* first).
  FrameResult Track(int frame, const Observation& observation);

  // A heading prior per frame for the MHT (MhtTracker::SetHeadingPrior with
  // sd_rad), by the frame index given to Track(); frames without a heading,
  // or beyond the vector, are not guided. Other methods ignore it.
  void SetHeadingGuide(std::vector<std::optional<double>> heading_rad, double sd_rad);

  const Tracker& tracker() const { return *tracker_; }
  HypothesisCost& cost() { return *cost_; }

 private:
  TrackOptions options_;
  const TrackingModel& model_;
  const BodyModel& body_;
  std::mt19937_64 rng_;
  std::unique_ptr<PoseDecoder> decoder_;
  std::unique_ptr<Likelihood> likelihood_;
  std::unique_ptr<HypothesisCost> cost_;
  std::unique_ptr<Tracker> tracker_;
  bool initialized_ = false;
  // The tracker state of the initial pose, reported as the first tracked
  // frame's estimate (Track()'s first call) without a tracker step.
  Eigen::VectorXd initial_state_;
  bool initial_frame_pending_ = false;
  // The MHT, when the method is mht (owned by tracker_), and, for its
  // re-detections, the last frame's estimate as tracker state and pose, the
  // estimates' recent pelvis positions and costs (oldest first), the
  // dynamics whose mean motion says which way a walker faces, and the
  // frames since the last search of a lost track.
  MhtTracker* mht_ = nullptr;
  Eigen::VectorXd last_state_;
  PoseState last_pose_;
  std::deque<Eigen::Vector3d> recent_pelvis_;
  std::deque<double> recent_costs_;
  GlobalDynamics dynamics_;
  int frames_since_search_ = 0;
  PoseState initial_pose_;
  double placement_depth_scale_ = 1.0;                // CalibratePlacement's ratio
  std::vector<std::optional<double>> heading_guide_;  // SetHeadingGuide's
  double heading_guide_sd_rad_ = 0.0;
  // True when the lost-track search ran.
  bool Redetect(int frame, const Observation& observation);
  std::optional<double> TurnHeading(int frame) const;
  bool TrackLooksLost() const;
  std::optional<MhtTracker::HeadingPrior> GuidePriorAt(int frame) const;
};

// The video to track and how to see the person in it.
struct VideoInput {
  std::string video_path;
  Camera camera;                // calibration of the video's frames (scaled when sizes differ)
  std::string background_path;  // empty: a MOG2 background learned from the video itself
};

// Tracks the video from `init` (or, when absent, by --init auto on frame 0),
// with `body`'s subject first measured on frame 0 when
// options.calibrate_subject and `init` is given; then smooths the trajectory
// and, for the MHT at a turn it missed, tracks the video again guided by the
// heading of travel (TrackOptions::smooth_trajectory, guide_heading). Throws llctrack::Error when
// a file cannot be read, the camera's aspect ratio differs from the video's,
// or the person is absent from frame 0 with automatic initialisation.
TrackResult TrackVideo(const TrackOptions& options, const TrackingModel& model,
                       const BodyModel& body, const VideoInput& input,
                       const std::optional<PoseState>& init);

// Smooths *result's pelvis trajectory (track/trajectory_smoother.h; frames
// without a person are propagated, not measured) as seen by `camera`, from
// the first frame's pelvis (known when `start_known`: init.json's) at the
// dynamics' mean walking speed along the first heading, and re-poses `body`
// for every frame's markers. Each frame's tracked_pelvis_mm is kept.
void SmoothTrajectory(const TrajectorySmootherOptions& options, const GlobalDynamics& dynamics,
                      const Camera& camera, bool start_known, const BodyModel& body,
                      TrackResult* result);

// DIR/markers.csv, DIR/poses.bvh (the tracked motion on the body's skeleton,
// via WriteBvh), DIR/track.json and, when the subject was measured,
// DIR/subject.json (the measured shape, for `llctrack overlay`), in a
// StagedDirectory committed at the end.
void WriteTrackOutputs(const TrackResult& result, const BodyModel& body,
                       const std::string& out_dir);

}  // namespace llctrack
