#include "llctrack/track/track_video.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "llctrack/mocap/bvh.h"
#include "llctrack/track/auto_init.h"
#include "llctrack/util/angle.h"
#include "llctrack/util/atomic_file.h"
#include "llctrack/util/error.h"
#include "llctrack/util/json_io.h"
#include "llctrack/util/signals.h"
#include "llctrack/util/video_io.h"

namespace llctrack {
namespace {

constexpr const char* kTrackFormat = "llctrack.track";
constexpr int kTrackVersion = 1;
// Frames over which the re-detection measures the walker's travel.
constexpr size_t kTravelFrames = 10;
// Measured frames whose median cost tells a lost track (MhtOptions::redetect_lost_ratio).
constexpr size_t kCostHistoryFrames = 30;
// Frames between two searches of a lost track, at least.
constexpr int kFramesBetweenSearches = 5;

double MillisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

std::vector<double> ToStd(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

// Per-frame random-walk sd of the GPLVM latent point: the training
// trajectory's frame-to-frame displacement spread (about its mean).
Eigen::VectorXd GplvmLatentStepSd(const Gplvm& gplvm) {
  const LatentDynamics& d = gplvm.dynamics();
  if (d.displacement_count < 2) {
    throw Error("gplvm-pf: the GPLVM has no frame-to-frame statistics (trained on single frames)");
  }
  return d.displacement_covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
}

// The camera for frames of `size`: as calibrated, or scaled when the video
// was resized (the aspect ratio must agree).
Camera CameraForFrames(const Camera& camera, cv::Size size, const std::string& video) {
  if (camera.width == size.width && camera.height == size.height) return camera;
  const double calibrated = static_cast<double>(camera.width) / camera.height;
  const double frames = static_cast<double>(size.width) / size.height;
  if (std::abs(calibrated - frames) > 0.01 * frames) {
    ThrowFileError(video, "frames are " + std::to_string(size.width) + "x" +
                              std::to_string(size.height) + " but the camera is calibrated for " +
                              std::to_string(camera.width) + "x" + std::to_string(camera.height) +
                              " (another aspect ratio)");
  }
  return ScaleCamera(camera, size.width, size.height);
}

SilhouetteExtractor MakeExtractor(const VideoInput& input, const SilhouetteOptions& options) {
  if (input.background_path.empty()) {
    return SilhouetteExtractor::LearnedFromVideo(input.video_path, BackgroundModelKind::kMog2,
                                                 options);
  }
  // Checked first: cv::imread prints its own warning for a missing file.
  if (!std::filesystem::exists(input.background_path)) {
    ThrowFileError(input.background_path, "no such background image");
  }
  const cv::Mat background = cv::imread(input.background_path, cv::IMREAD_COLOR);
  if (background.empty()) ThrowFileError(input.background_path, "cannot read the background image");
  return SilhouetteExtractor::FromBackgroundImage(background, options);
}

nlohmann::json FrameJson(const FrameResult& frame) {
  nlohmann::json json = frame.summary;
  json["frame"] = frame.frame;
  json["cost"] = frame.cost;
  json["ms"] = frame.ms;
  json["observation_ms"] = frame.observation_ms;
  json["evaluations"] = frame.evaluations;
  if (frame.person_absent) json["person_absent"] = true;
  if (frame.foreground_everywhere) json["foreground_everywhere"] = true;
  json["pelvis_mm"] = ToStd(frame.pose.pelvis_mm);
  json["tracked_pelvis_mm"] = ToStd(frame.tracked_pelvis_mm);
  json["heading_rad"] = frame.pose.heading_rad;
  if (frame.guide_heading_rad) json["guide_heading_rad"] = *frame.guide_heading_rad;
  return json;
}

}  // namespace

const char* TrackMethodName(TrackMethod method) {
  switch (method) {
    case TrackMethod::kMht:
      return "mht";
    case TrackMethod::kParticleFilter:
      return "pf";
    case TrackMethod::kAnnealedParticleFilter:
      return "apf";
    case TrackMethod::kGplvmParticleFilter:
      return "gplvm-pf";
  }
  return "?";
}

TrackMethod ParseTrackMethod(const std::string& name, const std::string& source) {
  for (TrackMethod method :
       {TrackMethod::kMht, TrackMethod::kParticleFilter, TrackMethod::kAnnealedParticleFilter,
        TrackMethod::kGplvmParticleFilter}) {
    if (name == TrackMethodName(method)) return method;
  }
  ThrowFileError(source,
                 "unknown tracking method '" + name + "' (expected mht, pf, apf or gplvm-pf)");
}

namespace {

// Outline samples about as many per hypothesis as 1 pixel apart at 160 x 120.
double SampleSpacingForWidth(int width_px) { return std::max(1.0, width_px / 160.0); }

}  // namespace

LikelihoodOptions TrackOptions::DefaultLikelihoodOptions() {
  LikelihoodOptions options;
  options.sample_spacing_px = SampleSpacingForWidth(DefaultObservation().width);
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
  likelihood_options.sample_spacing_px = SampleSpacingForWidth(width_px);
}

ParticleFilterOptions TrackOptions::DefaultPfOptions() {
  ParticleFilterOptions options;
  options.method = "pf";
  options.particles = 2000;  // paper Sec. 4
  return options;
}

ParticleFilterOptions TrackOptions::DefaultGplvmPfOptions() {
  ParticleFilterOptions options;
  options.method = "gplvm-pf";
  options.particles = 200;  // paper Sec. 4
  return options;
}

bool TrackOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (!likelihood_options.Check(error) || !observation.Check(error) || !silhouette.Check(error)) {
    return false;
  }
  if (!mht.Check(error) || !auto_init.Check(error) || !calibration.Check(error) ||
      !heading_guide.Check(error)) {
    return false;
  }
  if (!smoother.Check(error)) return false;
  // Pose dims are only known with the model; the diffusion is filled in then.
  if (pf.particles < 1 || gplvm_pf.particles < 1) return fail("track: particles must be >= 1");
  if (!(pf.temperature > 0) || !(gplvm_pf.temperature > 0)) {
    return fail("track: particle filter temperatures must be > 0");
  }
  if (apf.layers < 1 || apf.particles < 2 || !(apf.survival_rate > 0 && apf.survival_rate < 1)) {
    return fail("track: apf needs layers >= 1, particles >= 2 and survival_rate in (0, 1)");
  }
  if (!(joint_noise_scale >= 0) || !(latent_noise_scale >= 0)) {
    return fail("track: noise scales must be >= 0");
  }
  if (!(min_person_area_fraction >= 0 && min_person_area_fraction < 1)) {
    return fail("track: min_person_area_fraction must be in [0, 1)");
  }
  if (!(max_foreground_fraction > min_person_area_fraction && max_foreground_fraction <= 1)) {
    return fail("track: max_foreground_fraction must be in (min_person_area_fraction, 1]");
  }
  if (max_frames < 0) return fail("track: max_frames must be >= 0");
  return true;
}

MarkerTable TrackResult::Markers() const {
  MarkerTable table;
  table.marker_names = MarkerNames();
  for (const FrameResult& frame : frames) table.AddFrame(frame.frame, frame.markers.ToVector());
  return table;
}

nlohmann::json TrackResult::ToJson() const {
  nlohmann::json json;
  json["format"] = kTrackFormat;
  json["version"] = kTrackVersion;
  json["method"] = method;
  json["likelihood"] = likelihood;
  json["fps"] = fps;
  json["init"] = auto_init ? "auto" : "file";
  if (auto_init) json["init_search"] = init_report;
  if (calibration) {
    json["subject_calibration"] = calibration->ToJson();
    json["subject_calibration"]["placement_depth_scale"] = placement_depth_scale;
  }
  json["trajectory_smoothing"] = nlohmann::json(nullptr);
  if (smoothing) {
    const TrajectorySmootherOptions& o = smoothing->options;
    json["trajectory_smoothing"] = {
        {"along_ray_sd_mm", o.along_ray_sd_mm},
        {"across_ray_sd_mm", o.across_ray_sd_mm},
        {"acceleration_sd_mm_s2", o.acceleration_sd_mm_s2},
        {"maneuver_acceleration_sd_mm_s2", o.maneuver_acceleration_sd_mm_s2},
        {"speed_sd_mm_s",
         std::isinf(o.speed_sd_mm_s) ? nlohmann::json(nullptr) : nlohmann::json(o.speed_sd_mm_s)},
        {"mean_pace_mm_s", smoothing->mean_pace_mm_s ? nlohmann::json(*smoothing->mean_pace_mm_s)
                                                     : nlohmann::json(nullptr)},
        {"passes", smoothing->passes},
        {"maneuver_frames", smoothing->maneuver_frames}};
  }
  json["heading_guide"] = nlohmann::json(nullptr);
  double total_ms = 0;
  if (heading_guide) {
    const HeadingGuideRecord& g = *heading_guide;
    json["heading_guide"] = {
        {"triggered", g.triggered},
        {"trigger_deg", g.options.trigger_deg},
        {"sd_rad", g.options.sd_rad},
        {"first_pass_max_disagreement_deg", g.first_pass_max_disagreement_rad * 180.0 / M_PI},
        {"last_pass_max_disagreement_deg",
         g.triggered ? nlohmann::json(g.last_pass_max_disagreement_rad * 180.0 / M_PI)
                     : nlohmann::json(nullptr)},
        {"guided_passes", g.guided_passes},
        {"guided_frames", g.guided_frames},
        {"earlier_passes_ms", g.earlier_passes_ms}};
    total_ms += g.earlier_passes_ms;
  }
  int absent = 0, foreground_everywhere = 0;
  nlohmann::json list = nlohmann::json::array();
  for (const FrameResult& frame : frames) {
    list.push_back(FrameJson(frame));
    total_ms += frame.ms + frame.observation_ms;
    absent += frame.person_absent ? 1 : 0;
    foreground_everywhere += frame.foreground_everywhere ? 1 : 0;
  }
  json["frames"] = list;
  const double mean_ms = frames.empty() ? 0.0 : total_ms / frames.size();
  json["timing"] = {{"mean_ms_per_frame", mean_ms},
                    {"frames_per_second", mean_ms > 0 ? 1000.0 / mean_ms : 0.0}};
  json["frames_person_absent"] = absent;
  json["frames_foreground_everywhere"] = foreground_everywhere;
  return json;
}

FrameTracker::FrameTracker(const TrackOptions& options, const TrackingModel& model,
                           const BodyModel& body, double frame_interval_s)
    : options_(options), model_(model), body_(body), rng_(options.seed) {
  std::string error;
  if (!options_.Check(&error)) throw Error(error);
  if (!(frame_interval_s > 0) || !std::isfinite(frame_interval_s)) {
    throw Error("track: the frame interval must be positive");
  }
  const int dims = body_.pose_parameterization().Dims();
  if (model_.pose.ComponentNames() != body_.pose_parameterization().ComponentNames()) {
    throw Error("track: the model's pose vector differs from the body model's");
  }
  if (model_.latent.dim() != dims) {
    throw Error("track: the latent model has " + std::to_string(model_.latent.dim()) +
                " joint angles, the pose vector " + std::to_string(dims));
  }
  CheckPriorsMatch(model_.priors, model_.pose, "motion priors");
  const MotionPriors priors = model_.priors.ForInterval(frame_interval_s);
  dynamics_ = priors.dynamics;

  switch (options_.method) {
    case TrackMethod::kMht:
      // The body model lets init.json's pose be mapped to g by its markers.
      decoder_ = std::make_unique<LlcDecoder>(model_.latent, &body_);
      break;
    case TrackMethod::kParticleFilter:
    case TrackMethod::kAnnealedParticleFilter:
      decoder_ = std::make_unique<JointAngleDecoder>(dims);
      break;
    case TrackMethod::kGplvmParticleFilter:
      if (model_.gplvm.LatentDims() == 0) throw Error("gplvm-pf: no GPLVM model was given");
      if (model_.gplvm.PoseDims() != dims) {
        throw Error("gplvm-pf: the GPLVM has " + std::to_string(model_.gplvm.PoseDims()) +
                    " joint angles, the pose vector " + std::to_string(dims));
      }
      decoder_ = std::make_unique<GplvmDecoder>(model_.gplvm);
      break;
  }
  likelihood_ = MakeLikelihood(options_.likelihood, options_.likelihood_options);
  cost_ = std::make_unique<HypothesisCost>(body_, *decoder_, likelihood_.get());

  switch (options_.method) {
    case TrackMethod::kMht: {
      auto mht = std::make_unique<MhtTracker>(options_.mht, model_.latent.clusters(),
                                              priors.dynamics, priors.latent_flow);
      mht_ = mht.get();
      tracker_ = std::move(mht);
      break;
    }
    case TrackMethod::kParticleFilter: {
      ParticleFilterOptions pf = options_.pf;
      pf.diffusion.pose_step_sd = options_.joint_noise_scale * priors.pose_step_sd;
      tracker_ = std::make_unique<ParticleFilter>(pf, dims, priors.dynamics);
      break;
    }
    case TrackMethod::kAnnealedParticleFilter: {
      AnnealedParticleFilterOptions apf = options_.apf;
      apf.diffusion.pose_step_sd = options_.joint_noise_scale * priors.pose_step_sd;
      tracker_ = std::make_unique<AnnealedParticleFilter>(apf, dims, priors.dynamics);
      break;
    }
    case TrackMethod::kGplvmParticleFilter: {
      ParticleFilterOptions pf = options_.gplvm_pf;
      pf.diffusion.pose_step_sd = options_.latent_noise_scale * GplvmLatentStepSd(model_.gplvm);
      tracker_ = std::make_unique<ParticleFilter>(pf, model_.gplvm.LatentDims(), priors.dynamics);
      break;
    }
  }
}

FrameTracker::~FrameTracker() = default;

void FrameTracker::Initialize(const PoseState& pose) {
  if (pose.y.size() != body_.pose_parameterization().Dims() || !pose.y.allFinite() ||
      !pose.pelvis_mm.allFinite() || !std::isfinite(pose.heading_rad)) {
    throw Error("track: the initial pose is malformed");
  }
  initial_state_ = cost_->ToTrackerState(pose);
  initial_pose_ = pose;
  recent_pelvis_.clear();
  recent_costs_.clear();
  if (options_.ground_contact) {
    // The ground of the initial pose as the method represents it (its
    // coordinates decoded), not of `pose` itself: the two differ by the
    // pose model's reconstruction (31 mm lower feet on the tiny test clip's
    // one-clip model), which would otherwise lift every frame.
    std::vector<PoseState> poses;
    std::vector<BodyGeometry> geometries;
    cost_->Pose(initial_state_, &poses, &geometries);
    cost_->SetGround(HypothesisCost::LowestPoint(geometries.front()));
  }
  tracker_->Initialize(initial_state_, rng_);
  initialized_ = true;
  initial_frame_pending_ = true;
}

PoseState FrameTracker::InitializeAuto(const Observation& first, nlohmann::json* report) {
  // The search runs in the LLC latent space for every method; its result is
  // then expressed in the method's own pose coordinates.
  LlcDecoder llc(model_.latent);
  HypothesisCost llc_cost(body_, llc, likelihood_.get());
  const PoseState pose =
      AutoInitialize(first, body_, model_.latent, &llc_cost, options_.auto_init, rng_, report);
  Initialize(pose);
  return pose;
}

double FrameTracker::CalibratePlacement(const Observation& first) {
  LLCTRACK_CHECK(initialized_) << "Initialize() first";
  constexpr double kMinScale = 0.8, kMaxScale = 1.25;
  placement_depth_scale_ = 1.0;
  if (first.silhouette_area_px == 0) return placement_depth_scale_;
  const Eigen::Vector3d center = first.camera.CenterInWorld();
  const double placed = (PelvisFromSilhouette(first, body_, initial_pose_) - center).norm();
  const double known = (initial_pose_.pelvis_mm - center).norm();
  if (placed > 0) placement_depth_scale_ = std::clamp(known / placed, kMinScale, kMaxScale);
  return placement_depth_scale_;
}

FrameResult FrameTracker::Track(int frame, const Observation& observation) {
  LLCTRACK_CHECK(initialized_) << "Initialize() first";
  FrameResult result;
  result.frame = frame;
  const double image_area = static_cast<double>(observation.width()) * observation.height();
  result.person_absent =
      observation.silhouette_area_px < options_.min_person_area_fraction * image_area ||
      observation.silhouette_area_px == 0;
  result.foreground_everywhere =
      observation.silhouette_area_px > options_.max_foreground_fraction * image_area;
  const auto start = std::chrono::steady_clock::now();
  const bool measurable = !result.person_absent && !result.foreground_everywhere;
  // Every hypothesis scored on the frame goes through cost_: the tracker's,
  // and the lost-track search's beside it.
  const long long evaluations_before = cost_->evaluations();
  FrameEstimate estimate;
  bool searched = false;
  if (initial_frame_pending_) {
    // The initial pose is the first frame's estimate (init.json is frame 0's
    // pose; --init auto searched frame 0): the trackers' first prediction
    // starts from it at the next frame. Predicting and measuring on the
    // initial frame itself would move the walker one frame ahead.
    initial_frame_pending_ = false;
    estimate.state = initial_state_;
    estimate.measured = measurable;
    if (measurable) {
      estimate.cost = EvaluateBatch(cost_->For(observation), initial_state_)[0];
      estimate.evaluations = 1;
    }
    estimate.summary["initial"] = true;
  } else if (measurable) {
    searched = Redetect(frame, observation);
    if (mht_) mht_->SetHeadingPrior(GuidePriorAt(frame));
    estimate = tracker_->Update(cost_->For(observation), rng_);
  } else {
    estimate = tracker_->Predict(rng_);
  }
  LLCTRACK_CHECK(estimate.state.allFinite()) << "tracker produced a non-finite state";
  last_state_ = estimate.state;
  result.pose = cost_->ToPoseState(estimate.state);
  last_pose_ = result.pose;
  recent_pelvis_.push_back(result.pose.pelvis_mm);
  if (recent_pelvis_.size() > kTravelFrames + 1) recent_pelvis_.pop_front();
  if (estimate.measured) {
    recent_costs_.push_back(estimate.cost);
    if (recent_costs_.size() > kCostHistoryFrames + 1) recent_costs_.pop_front();
  }
  result.ms = MillisecondsSince(start);
  LLCTRACK_CHECK(result.pose.y.allFinite()) << "decoder produced a non-finite pose";
  result.tracked_pelvis_mm = result.pose.pelvis_mm;
  body_.Pose(result.pose, nullptr, &result.markers);
  result.cost = estimate.measured ? estimate.cost : 0.0;
  result.evaluations = static_cast<int>(cost_->evaluations() - evaluations_before);
  result.summary = estimate.summary;
  if (searched) result.summary["lost_search"] = true;
  return result;
}

void FrameTracker::SetHeadingGuide(std::vector<std::optional<double>> heading_rad, double sd_rad) {
  LLCTRACK_CHECK(sd_rad > 0 && std::isfinite(sd_rad));
  heading_guide_ = std::move(heading_rad);
  heading_guide_sd_rad_ = sd_rad;
}

std::optional<MhtTracker::HeadingPrior> FrameTracker::GuidePriorAt(int frame) const {
  if (frame < 0 || frame >= static_cast<int>(heading_guide_.size()) || !heading_guide_[frame])
    return std::nullopt;
  return MhtTracker::HeadingPrior{*heading_guide_[frame], heading_guide_sd_rad_};
}

// The last estimate's pose placed where the silhouette is
// (PelvisFromSilhouette: on the ray through its box, at the depth that
// matches the box's height), at the last heading (turned both ways for more
// than one mode) and, at a turn, at the heading of travel (the heading
// guide's on a guided frame, see TurnHeading): modes that catch
// a walker the prediction lost, at a turn the heading dynamics did not
// foresee or after a drift along the viewing ray. Not below
// kMinRedetectionHeightPx likelihood rows: at 80 x 60 the placements were
// 300-500 mm off in depth and won against the tracked modes (the tiny test
// clip: 110-495 mm against 35-40 mm without); keeping the tracked modes'
// depth instead made the 36 clip runs at 320 x 240 worse (130 mm against 86).
bool FrameTracker::Redetect(int frame, const Observation& observation) {
  constexpr int kMinRedetectionHeightPx = 120;
  const int count = options_.mht.redetect_modes;
  if (!mht_ || count == 0 || last_state_.size() == 0 || observation.silhouette_area_px == 0 ||
      observation.height() < kMinRedetectionHeightPx) {
    return false;
  }
  const Eigen::Vector3d center = observation.camera.CenterInWorld();
  const Eigen::Vector3d pelvis =
      center +
      placement_depth_scale_ * (PelvisFromSilhouette(observation, body_, last_pose_) - center);
  auto placed = [&](double heading_rad) {
    Eigen::VectorXd state = last_state_;
    state.segment<3>(kStatePelvisRow) = pelvis;
    state[kStateHeadingRow] = heading_rad;
    return state;
  };
  std::vector<Eigen::VectorXd> states;
  for (int k = 0; k < count; ++k) {
    // Offsets 0, +d, -d, +2d, -2d, ...
    const int step = (k + 1) / 2;
    const double offset = (k % 2 == 1 ? 1 : -1) * step * options_.mht.redetect_heading_rad;
    states.push_back(placed(last_state_[kStateHeadingRow] + offset));
  }
  if (const std::optional<double> turn = TurnHeading(frame)) states.push_back(placed(*turn));
  ++frames_since_search_;
  const bool search = TrackLooksLost() && frames_since_search_ >= kFramesBetweenSearches;
  if (search) {
    // The frame-0 search, on this frame: every cluster centre's pose at
    // every heading, refined (track/auto_init.h); first, so it replaces the
    // lightest mode.
    states.insert(states.begin(), AutoInitializeState(observation, body_, model_.latent,
                                                      cost_.get(), options_.auto_init, rng_));
    frames_since_search_ = 0;
  }
  mht_->SetRedetections(std::move(states));
  return search;
}

// The last measured frame cost more than redetect_lost_ratio x the median of
// the ones before it (at least 10 of them).
bool FrameTracker::TrackLooksLost() const {
  constexpr size_t kMinHistory = 10;
  if (options_.mht.redetect_lost_ratio <= 0 || recent_costs_.size() < kMinHistory + 1) return false;
  std::vector<double> before(recent_costs_.begin(), recent_costs_.end() - 1);
  std::nth_element(before.begin(), before.begin() + before.size() / 2, before.end());
  return recent_costs_.back() > options_.mht.redetect_lost_ratio * before[before.size() / 2];
}

// The turn re-detection's heading (track/heading_guide.h TurnHeading): the
// guide's on a guided frame, else the estimates' travel over the last
// kTravelFrames frames.
std::optional<double> FrameTracker::TurnHeading(int frame) const {
  TurnHeadingInput input;
  input.last_heading_rad = last_state_[kStateHeadingRow];
  input.turn_rad = options_.mht.redetect_turn_rad;
  if (const std::optional<MhtTracker::HeadingPrior> guide = GuidePriorAt(frame)) {
    input.guide_heading_rad = guide->heading_rad;
  } else if (recent_pelvis_.size() >= kTravelFrames + 1) {
    input.recent_travel_mm = recent_pelvis_.back() - recent_pelvis_.front();
  }
  return llctrack::TurnHeading(input, dynamics_);
}

namespace {

// One pass over the video. The shape measured on frame 0 (when asked) is
// kept in `measured_body` for the smoothing and the outputs.
struct TrackPass {
  TrackResult result;
  Camera camera;  // the video's frames' calibration
  std::optional<BodyModel> measured_body;
  double total_ms = 0;  // every frame's tracking and observation time

  const BodyModel& Body(const BodyModel& given) const {
    return measured_body ? *measured_body : given;
  }
};

// What a second pass takes from the first: the guide, and the shape the
// first measured on frame 0 (the same frame and pose give the same shape).
struct GuidedPass {
  const HeadingGuide& guide;
  const TrackPass& first;
};

// `extractor` serves every pass: a background image, or a MOG2 model learned
// from the video and then frozen, so the silhouettes are the same each time.
TrackPass RunTrackPass(const TrackOptions& options, const TrackingModel& model,
                       const BodyModel& body, const VideoInput& input,
                       const std::optional<PoseState>& init, SilhouetteExtractor* extractor,
                       const GuidedPass* guided) {
  const HeadingGuide* guide = guided ? &guided->guide : nullptr;
  cv::VideoCapture video = OpenVideo(input.video_path);
  double fps = video.get(cv::CAP_PROP_FPS);
  if (!(fps > 0) || !std::isfinite(fps)) fps = 30.0;  // containers without a rate
  int total = static_cast<int>(video.get(cv::CAP_PROP_FRAME_COUNT));
  if (options.max_frames > 0 && (total <= 0 || options.max_frames < total))
    total = options.max_frames;

  TrackPass pass;
  TrackResult& result = pass.result;
  result.method = TrackMethodName(options.method);
  result.likelihood = options.likelihood;
  result.fps = fps;
  result.auto_init = !init.has_value();

  cv::Mat frame_bgr;
  std::unique_ptr<FrameTracker> tracker;
  for (int f = 0; options.max_frames == 0 || f < options.max_frames; ++f) {
    ThrowIfStopRequested();
    if (!video.read(frame_bgr) || frame_bgr.empty()) break;
    if (f == 0) pass.camera = CameraForFrames(input.camera, frame_bgr.size(), input.video_path);
    const auto start = std::chrono::steady_clock::now();
    const Observation observation =
        MakeObservation(extractor->Extract(frame_bgr), pass.camera, options.observation);
    const double observation_ms = MillisecondsSince(start);
    if (f == 0) {
      if (guided && guided->first.measured_body) {
        result.calibration = guided->first.result.calibration;
        pass.measured_body = guided->first.measured_body;
      } else if (init && options.calibrate_subject) {
        const auto likelihood = MakeLikelihood(options.likelihood, options.likelihood_options);
        result.calibration =
            CalibrateSubject(observation, body, *init, likelihood.get(), options.calibration);
        pass.measured_body.emplace(body.skeleton(), body.pose_parameterization(),
                                   result.calibration->subject);
      }
      tracker = std::make_unique<FrameTracker>(options, model, pass.Body(body), 1.0 / fps);
      if (guide) tracker->SetHeadingGuide(guide->heading_rad, options.heading_guide.sd_rad);
      if (init) {
        tracker->Initialize(*init);
        if (options.calibrate_subject)
          result.placement_depth_scale = tracker->CalibratePlacement(observation);
      } else {
        tracker->InitializeAuto(observation, &result.init_report);
      }
    }
    FrameResult frame = tracker->Track(f, observation);
    frame.observation_ms = observation_ms;
    if (guide) {
      frame.guided = true;
      if (f < static_cast<int>(guide->heading_rad.size()))
        frame.guide_heading_rad = guide->heading_rad[f];
    }
    pass.total_ms += frame.ms + frame.observation_ms;
    if (options.progress) options.progress(frame, total);
    result.frames.push_back(std::move(frame));
  }
  if (result.frames.empty()) ThrowFileError(input.video_path, "the video has no frames");
  return pass;
}

HeadingGuide GuideFromTrack(const TrackResult& result, const GlobalDynamics& dynamics,
                            const HeadingGuideOptions& options) {
  std::vector<Eigen::Vector3d> pelvis;
  std::vector<double> heading;
  for (const FrameResult& frame : result.frames) {
    pelvis.push_back(frame.pose.pelvis_mm);
    heading.push_back(frame.pose.heading_rad);
  }
  return MakeHeadingGuide(pelvis, heading, 1.0 / result.fps, dynamics, options);
}

}  // namespace

TrackResult TrackVideo(const TrackOptions& options, const TrackingModel& model,
                       const BodyModel& body, const VideoInput& input,
                       const std::optional<PoseState>& init) {
  std::string error;
  if (!options.Check(&error)) throw Error(error);
  SilhouetteExtractor extractor = MakeExtractor(input, options.silhouette);
  TrackPass first = RunTrackPass(options, model, body, input, init, &extractor, nullptr);
  if (!options.smooth_trajectory) return std::move(first.result);
  const GlobalDynamics dynamics = model.priors.ForInterval(1.0 / first.result.fps).dynamics;
  SmoothTrajectory(options.smoother, dynamics, first.camera, init.has_value(), first.Body(body),
                   &first.result);
  if (options.method != TrackMethod::kMht || !options.guide_heading) return std::move(first.result);
  const HeadingGuide guide = GuideFromTrack(first.result, dynamics, options.heading_guide);
  TrackResult::HeadingGuideRecord record;
  record.options = options.heading_guide;
  record.first_pass_max_disagreement_rad = guide.max_disagreement_rad;
  record.triggered = guide.triggered;
  if (!guide.triggered) {
    first.result.heading_guide = record;
    return std::move(first.result);
  }
  // Each guided pass is guided by the previous pass's smoothed trajectory:
  // a guided pass follows the corners better, so the next guide is better.
  HeadingGuide last_guide = guide;
  TrackPass previous = std::move(first);
  for (int pass = 0; pass < options.heading_guide.guided_passes; ++pass) {
    if (pass > 0) last_guide = GuideFromTrack(previous.result, dynamics, options.heading_guide);
    const GuidedPass guided{last_guide, previous};
    TrackPass next = RunTrackPass(options, model, body, input, init, &extractor, &guided);
    SmoothTrajectory(options.smoother, dynamics, next.camera, init.has_value(), next.Body(body),
                     &next.result);
    record.earlier_passes_ms += previous.total_ms;
    previous = std::move(next);
  }
  record.guided_passes = options.heading_guide.guided_passes;
  record.guided_frames =
      static_cast<int>(std::count_if(last_guide.heading_rad.begin(), last_guide.heading_rad.end(),
                                     [](const std::optional<double>& h) { return h.has_value(); }));
  record.last_pass_max_disagreement_rad =
      GuideFromTrack(previous.result, dynamics, options.heading_guide).max_disagreement_rad;
  previous.result.heading_guide = record;
  return std::move(previous.result);
}

void SmoothTrajectory(const TrajectorySmootherOptions& options, const GlobalDynamics& dynamics,
                      const Camera& camera, bool start_known, const BodyModel& body,
                      TrackResult* result) {
  if (result->frames.empty()) return;
  std::vector<TrackedPelvis> tracked;
  for (const FrameResult& frame : result->frames) {
    tracked.push_back(
        {frame.tracked_pelvis_mm, !frame.person_absent && !frame.foreground_everywhere});
  }
  // The walk starts at the first frame's pelvis (known to ~1 mm from
  // init.json, otherwise left to its measurement) at the dynamics' mean
  // speed along the first heading, give or take the speed's stationary sd.
  const FrameResult& first = result->frames.front();
  TrajectoryStart start;
  start.position_mm = Eigen::Vector2d(first.tracked_pelvis_mm.x(), first.tracked_pelvis_mm.z());
  start.position_sd_mm = start_known ? 1.0 : 1e4;
  const Eigen::VectorXd mean = dynamics.MeanMotion();
  const Eigen::Vector3d velocity =
      HeadingRotation(first.pose.heading_rad) * Eigen::Vector3d(mean[0], 0, mean[2]);
  start.velocity_mm_s = Eigen::Vector2d(velocity.x(), velocity.z());
  start.velocity_sd_mm_s =
      std::max(dynamics.components()[0].StationarySd(), dynamics.components()[2].StationarySd());
  const SmoothedTrajectory smoothed =
      SmoothPelvisTrajectory(tracked, camera.CenterInWorld(), 1.0 / result->fps, start, options);
  for (size_t f = 0; f < smoothed.pelvis_mm.size(); ++f) {
    FrameResult& frame = result->frames[f];
    frame.pose.pelvis_mm = smoothed.pelvis_mm[f];
    body.Pose(frame.pose, nullptr, &frame.markers);
  }
  std::optional<double> mean_pace;
  if (!smoothed.pace_mm_s.empty()) {
    mean_pace = std::accumulate(smoothed.pace_mm_s.begin(), smoothed.pace_mm_s.end(), 0.0) /
                smoothed.pace_mm_s.size();
  }
  result->smoothing =
      TrackResult::Smoothing{options, smoothed.passes, smoothed.maneuver_frames, mean_pace};
}

void WriteTrackOutputs(const TrackResult& result, const BodyModel& body,
                       const std::string& out_dir) {
  StagedDirectory staged(out_dir);
  const std::filesystem::path folder = staged.path();
  WriteMarkerCsv((folder / "markers.csv").string(), result.Markers());
  Motion motion;
  motion.skeleton = body.skeleton();
  motion.fps = result.fps;
  const PoseParameterization& pose = body.pose_parameterization();
  motion.frames.resize(static_cast<Eigen::Index>(result.frames.size()), pose.NumChannels());
  Eigen::VectorXd channels;
  for (size_t f = 0; f < result.frames.size(); ++f) {
    pose.ToChannels(result.frames[f].pose, &channels);
    motion.frames.row(static_cast<Eigen::Index>(f)) = channels.transpose();
  }
  WriteBvh((folder / "poses.bvh").string(), motion);
  WriteJsonFile((folder / "track.json").string(), result.ToJson());
  if (result.calibration)
    WriteSubjectJson((folder / "subject.json").string(), result.calibration->subject);
  staged.Commit();
}

}  // namespace llctrack
