#include "llctrack/track/frame_tracker.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <variant>
#include <vector>

#include "llctrack/util/check_failure.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

double MillisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

}  // namespace

bool GroundAdaptOptions::Check(std::string* error) const {
  const CheckFailure fail(error, "track: ground_adapt.");
  if (!(probe_mm >= 0 && std::isfinite(probe_mm))) return fail("probe_mm must be finite and >= 0");
  if (!(max_step_mm > 0 && std::isfinite(max_step_mm))) {
    return fail("max_step_mm must be finite and > 0");
  }
  if (!(max_offset_mm >= 0 && std::isfinite(max_offset_mm))) {
    return fail("max_offset_mm must be finite and >= 0");
  }
  return true;
}

double GroundAdaptStep(double below, double at, double above, const GroundAdaptOptions& options) {
  LLCTRACK_CHECK(options.enabled()) << "ground adaptation is off";
  const double curvature = below - 2.0 * at + above;
  double step = 0.0;
  if (curvature > 0.0) {
    step = 0.5 * options.probe_mm * (below - above) / curvature;
  } else if (below != above) {
    step = below < above ? -options.max_step_mm : options.max_step_mm;
  }
  return std::clamp(step, -options.max_step_mm, options.max_step_mm);
}

bool FrameTrackerOptions::Check(std::string* error) const {
  const CheckFailure fail(error, "track: ");
  if (!likelihood_options.Check(error)) return false;
  if (!ground_adapt.Check(error)) return false;
  if (!person_box.Check(error)) return false;
  if (!(min_person_area_fraction >= 0 && min_person_area_fraction < 1)) {
    return fail("min_person_area_fraction must be in [0, 1)");
  }
  if (!(max_foreground_fraction > min_person_area_fraction && max_foreground_fraction <= 1)) {
    return fail("max_foreground_fraction must be in (min_person_area_fraction, 1]");
  }
  if (ground_y_mm && !std::isfinite(*ground_y_mm)) return fail("ground_y_mm must be finite");
  return true;
}

std::optional<Eigen::VectorXd> ModesMeanPose(const TrackerSummary& summary,
                                             const PoseDecoder& decoder) {
  const auto* mht = std::get_if<MhtSummary>(&summary);
  if (mht == nullptr || mht->modes.size() < 2) return std::nullopt;
  const int n = static_cast<int>(mht->modes.size());
  Eigen::MatrixXd latent(decoder.coordinate_dims(), n);
  Eigen::VectorXd weights(n);
  for (int i = 0; i < n; ++i) {
    const MhtModeSummary& mode = mht->modes[i];
    LLCTRACK_CHECK(mode.latent.size() == latent.rows()) << "mode latent dims";
    latent.col(i) = mode.latent;
    weights[i] = std::max(0.0, mode.weight);
  }
  const double total = weights.sum();
  if (!(total > 0) || !std::isfinite(total)) return std::nullopt;
  return Eigen::VectorXd(decoder.Decode(latent) * (weights / total));
}

FrameTracker::FrameTracker(const FrameTrackerOptions& options, const BodyModel& body,
                           std::unique_ptr<PoseDecoder> decoder, std::unique_ptr<Tracker> tracker,
                           std::unique_ptr<FrameExtension> extension)
    : options_(options),
      body_(body),
      rng_(options.seed),
      decoder_(std::move(decoder)),
      tracker_(std::move(tracker)),
      extension_(std::move(extension)) {
  std::string error;
  if (!options_.Check(&error)) throw Error(error);
  LLCTRACK_CHECK(decoder_ && tracker_);
  if (decoder_->coordinate_dims() != tracker_->pose_dims()) {
    throw Error("track: the decoder has " + std::to_string(decoder_->coordinate_dims()) +
                " pose coordinates, the tracker " + std::to_string(tracker_->pose_dims()));
  }
  likelihood_ = MakeLikelihood(options_.likelihood, options_.likelihood_options);
  cost_ = std::make_unique<HypothesisCost>(body_, *decoder_, likelihood_.get());
  cost_->SetPersonBoxTerm(options_.person_box);
}

FrameTracker::~FrameTracker() = default;

void FrameTracker::Initialize(const PoseState& pose) {
  if (pose.y.size() != body_.pose_parameterization().Dims() || !pose.y.allFinite() ||
      !pose.pelvis_mm.allFinite() || !std::isfinite(pose.heading_rad)) {
    throw Error("track: the initial pose is malformed");
  }
  initial_state_ = cost_->ToTrackerState(pose);
  if (options_.ground_contact && options_.ground_y_mm) {
    cost_->SetGround(*options_.ground_y_mm);
  } else if (options_.ground_contact) {
    // The ground of the initial pose as the method represents it (its
    // coordinates decoded), not of `pose` itself: the pose model's
    // reconstruction moves the feet, which would otherwise lift every frame.
    std::vector<PoseState> poses;
    std::vector<BodyGeometry> geometries;
    cost_->Pose(initial_state_, &poses, &geometries);
    cost_->SetGround(HypothesisCost::LowestPoint(geometries.front()));
  }
  initial_ground_y_mm_ = cost_->ground_y_mm();
  tracker_->Initialize(initial_state_, rng_);
  if (extension_) extension_->OnInitialize(initial_state_, pose);
  initialized_ = true;
  initial_frame_pending_ = true;
}

PoseState FrameTracker::InitializeBySearch(const InitialSearch& search) {
  const PoseState pose = search(likelihood_.get(), rng_);
  Initialize(pose);
  return pose;
}

void FrameTracker::AdaptGround(const Observation& observation, const Eigen::VectorXd& state) {
  const GroundAdaptOptions& adapt = options_.ground_adapt;
  if (!adapt.enabled() || !cost_->ground_y_mm() || !initial_ground_y_mm_) return;
  const double ground = *cost_->ground_y_mm();
  double costs[3];
  for (int i = 0; i < 3; ++i) {
    cost_->SetGround(ground + (i - 1) * adapt.probe_mm);
    costs[i] = cost_->Evaluate(observation, state)[0];
  }
  const double step = GroundAdaptStep(costs[0], costs[1], costs[2], adapt);
  cost_->SetGround(std::clamp(ground + step, *initial_ground_y_mm_ - adapt.max_offset_mm,
                              *initial_ground_y_mm_ + adapt.max_offset_mm));
}

FrameTrackerState FrameTracker::SaveState() const {
  LLCTRACK_CHECK(initialized_) << "Initialize() first";
  FrameTrackerState state;
  state.rng = rng_;
  state.tracker = tracker_->SaveState();
  LLCTRACK_CHECK(state.tracker.has_value()) << tracker_->method() << " does not save its state";
  if (extension_) state.extension = extension_->SaveState();
  state.ground_y_mm = cost_->ground_y_mm();
  state.initial_ground_y_mm = initial_ground_y_mm_;
  state.initial_state = initial_state_;
  state.initial_frame_pending = initial_frame_pending_;
  return state;
}

void FrameTracker::RestoreState(const FrameTrackerState& state) {
  rng_ = state.rng;
  tracker_->RestoreState(state.tracker);
  if (extension_) extension_->RestoreState(state.extension);
  if (state.ground_y_mm) {
    cost_->SetGround(*state.ground_y_mm);
  } else {
    cost_->ClearGround();
  }
  initial_ground_y_mm_ = state.initial_ground_y_mm;
  initial_state_ = state.initial_state;
  initial_frame_pending_ = state.initial_frame_pending;
  initialized_ = true;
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
  const bool measurable = result.Measured();
  // Every hypothesis scored on the frame goes through cost_: the tracker's
  // and the extension's.
  const long long evaluations_before = cost_->evaluations();
  FrameEstimate estimate;
  if (initial_frame_pending_) {
    // The initial pose is the first frame's estimate: the tracker's first
    // prediction starts from it at the next frame (predicting and measuring
    // on the initial frame itself would move the walker one frame ahead).
    initial_frame_pending_ = false;
    result.initial = true;
    estimate.state = initial_state_;
    estimate.measured = measurable;
    if (measurable) {
      estimate.cost = EvaluateBatch(cost_->For(observation), initial_state_)[0];
      estimate.evaluations = 1;
    }
  } else if (measurable) {
    if (extension_) extension_->BeforeUpdate(FrameContext{frame, observation, *cost_, rng_});
    estimate = tracker_->Update(cost_->For(observation), rng_);
  } else {
    estimate = tracker_->Predict(rng_);
  }
  LLCTRACK_CHECK(estimate.state.allFinite()) << "tracker produced a non-finite state";
  result.pose = cost_->ToPoseState(estimate.state);
  // The next frame's ground, from this frame's estimate (scored on the
  // ground it was found on, above).
  if (measurable && !result.initial) AdaptGround(observation, estimate.state);
  if (extension_) extension_->AfterEstimate(result.pose, &estimate);
  if (options_.mean_mode_pose) {
    if (std::optional<Eigen::VectorXd> mean = ModesMeanPose(estimate.summary, *decoder_)) {
      result.pose.y = std::move(*mean);
    }
  }
  result.ms = MillisecondsSince(start);
  LLCTRACK_CHECK(result.pose.y.allFinite()) << "decoder produced a non-finite pose";
  result.tracked_pelvis_mm = result.pose.pelvis_mm;
  body_.Pose(result.pose, nullptr, &result.markers);
  result.cost = estimate.measured ? estimate.cost : 0.0;
  result.evaluations = static_cast<int>(cost_->evaluations() - evaluations_before);
  result.summary = std::move(estimate.summary);
  return result;
}

}  // namespace llctrack
