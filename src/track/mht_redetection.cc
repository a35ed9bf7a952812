#include "llctrack/track/mht_redetection.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "llctrack/track/heading_guide.h"
#include "llctrack/util/check_failure.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

// Frames over which the travel heading is measured.
constexpr size_t kTravelFrames = 10;
// Measured frames whose median cost tells a lost track.
constexpr size_t kCostHistoryFrames = 30;
// Frames between two lost-track searches, at least.
constexpr int kFramesBetweenSearches = 5;
// No placements below this many likelihood rows, where the silhouette's box
// is too coarse to place a depth (docs/decisions/track_redetection.md).
constexpr int kMinRedetectionHeightPx = 120;

}  // namespace

bool MhtRedetectionOptions::Check(std::string* error) const {
  if (modes < 0 || !(heading_rad >= 0) || !(turn_rad >= 0) || !(lost_ratio >= 0)) {
    return CheckFailure(error)(
        "mht: redetect_modes, redetect_heading_rad, redetect_turn_rad and "
        "redetect_lost_ratio must be >= 0");
  }
  return depth_prior.Check(error) && placement.Check(error);
}

double PlacementDepthScale(const Observation& first, const BodyModel& body, const PoseState& pose) {
  constexpr double kMinScale = 0.8, kMaxScale = 1.25;
  if (first.silhouette_area_px == 0) return 1.0;
  const Eigen::Vector3d center = first.camera.CenterInWorld();
  const double placed = (PelvisFromSilhouette(first, body, pose) - center).norm();
  const double known = (pose.pelvis_mm - center).norm();
  return placed > 0 ? std::clamp(known / placed, kMinScale, kMaxScale) : 1.0;
}

MhtRedetection::MhtRedetection(const MhtRedetectionOptions& options, MhtTracker* mht,
                               const BodyModel& body, const LatentModel& latent,
                               const AutoInitOptions& search, const MhtOptions& search_mht,
                               GlobalDynamics dynamics)
    : options_(options),
      mht_(mht),
      body_(body),
      latent_(latent),
      search_(search),
      search_mht_(search_mht),
      dynamics_(std::move(dynamics)),
      depth_prior_(options.depth_prior, dynamics_.frame_interval_s()) {
  std::string error;
  if (!options_.Check(&error)) throw Error(error);
  LLCTRACK_CHECK(mht_ != nullptr);
}

void MhtRedetection::SetHeadingGuide(std::vector<std::optional<double>> heading_rad,
                                     double sd_rad) {
  LLCTRACK_CHECK(sd_rad > 0 && std::isfinite(sd_rad));
  heading_guide_ = std::move(heading_rad);
  heading_guide_sd_rad_ = sd_rad;
}

void MhtRedetection::GuideFrame(int frame, double heading_rad, double sd_rad) {
  LLCTRACK_CHECK(frame >= 0 && std::isfinite(heading_rad) && sd_rad > 0 && std::isfinite(sd_rad));
  if (frame >= static_cast<int>(heading_guide_.size())) heading_guide_.resize(frame + 1);
  heading_guide_[frame] = heading_rad;
  heading_guide_sd_rad_ = sd_rad;
}

std::optional<MhtTracker::HeadingPrior> MhtRedetection::GuidePriorAt(int frame) const {
  if (frame < 0 || frame >= static_cast<int>(heading_guide_.size()) || !heading_guide_[frame])
    return std::nullopt;
  return MhtTracker::HeadingPrior{*heading_guide_[frame], heading_guide_sd_rad_};
}

std::optional<Eigen::Vector3d> MhtRedetection::PlacementAt(int frame) const {
  if (frame < 0 || frame != placement_frame_) return std::nullopt;
  return placement_mm_;
}

void MhtRedetection::OnInitialize(const Eigen::VectorXd& /*state*/, const PoseState& pose) {
  recent_pelvis_.clear();
  recent_costs_.clear();
  initial_pelvis_ = pose.pelvis_mm;
  mht_->SetDepthPrior(std::nullopt);
}

void MhtRedetection::BeforeUpdate(const FrameContext& context) {
  if (initial_pelvis_) {
    depth_prior_.Reset(context.frame - 1, *initial_pelvis_);
    initial_pelvis_.reset();
  }
  mht_->SetCameraCenter(context.observation.camera.CenterInWorld());
  searched_ = Redetect(context);
  mht_->SetHeadingPrior(GuidePriorAt(context.frame));
  if (options_.modes > 0 && depth_prior_.enabled()) {
    mht_->SetDepthPrior(depth_prior_.At(context.frame, context.observation.camera.CenterInWorld()));
  }
}

void MhtRedetection::AfterEstimate(const PoseState& pose, FrameEstimate* estimate) {
  last_state_ = estimate->state;
  last_pose_ = pose;
  recent_pelvis_.push_back(pose.pelvis_mm);
  if (recent_pelvis_.size() > kTravelFrames + 1) recent_pelvis_.pop_front();
  if (estimate->measured) {
    recent_costs_.push_back(estimate->cost);
    if (recent_costs_.size() > kCostHistoryFrames + 1) recent_costs_.pop_front();
  }
  auto* summary = std::get_if<MhtSummary>(&estimate->summary);
  if (searched_) {
    if (summary) summary->lost_search = true;
    searched_ = false;
  }
  if (recorded_) {
    if (summary) {
      summary->placement_height_mm = recorded_->first;
      summary->placement_ground_mm = recorded_->second;
    }
    recorded_.reset();
  }
}

std::any MhtRedetection::SaveState() const {
  return State{last_state_,   last_pose_,           recent_pelvis_,
               recent_costs_, frames_since_search_, depth_prior_};
}

void MhtRedetection::RestoreState(const std::any& state) {
  const State* saved = std::any_cast<State>(&state);
  LLCTRACK_CHECK(saved != nullptr) << "not an MHT re-detection's saved state";
  last_state_ = saved->last_state;
  last_pose_ = saved->last_pose;
  recent_pelvis_ = saved->recent_pelvis;
  recent_costs_ = saved->recent_costs;
  frames_since_search_ = saved->frames_since_search;
  depth_prior_ = saved->depth_prior;
  searched_ = false;
  recorded_.reset();
  placement_frame_ = -1;
}

// The last estimate's pose placed where the silhouette is, at the last
// heading (turned both ways for more than one mode) and, at a turn, at the
// heading of travel; first, on a lost track, the frame-0 search's result.
bool MhtRedetection::Redetect(const FrameContext& context) {
  const Observation& observation = context.observation;
  const int count = options_.modes;
  if (count == 0 || last_state_.size() == 0 || observation.silhouette_area_px == 0 ||
      observation.height() < kMinRedetectionHeightPx) {
    return false;
  }
  const Eigen::Vector3d center = observation.camera.CenterInWorld();
  const Eigen::Vector3d by_height =
      center +
      placement_depth_scale_ * (PelvisFromSilhouette(observation, body_, last_pose_) - center);
  const SilhouettePlacementOptions& placement = options_.placement;
  std::optional<Eigen::Vector3d> by_ground;
  if (placement.source != PlacementSource::kHeight || placement.record) {
    by_ground = PelvisFromGroundContact(observation, body_, last_pose_, context.cost.ground_y_mm(),
                                        placement.bottom_margin_px);
  }
  if (placement.record) recorded_.emplace(by_height, by_ground);
  const Eigen::Vector3d pelvis = ChoosePlacement(placement, by_height, by_ground);
  mht_->SetPacePlacement(pelvis);
  placement_frame_ = context.frame;
  placement_mm_ = pelvis;
  if (depth_prior_.enabled()) depth_prior_.Add(context.frame, pelvis);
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
    const double offset = (k % 2 == 1 ? 1 : -1) * step * options_.heading_rad;
    states.push_back(placed(last_state_[kStateHeadingRow] + offset));
  }
  if (const std::optional<double> turn = TurnHeading(context.frame)) {
    states.push_back(placed(*turn));
  }
  ++frames_since_search_;
  const bool search = TrackLooksLost() && frames_since_search_ >= kFramesBetweenSearches;
  if (search) {
    // First, so it replaces the lightest mode.
    states.insert(states.begin(), AutoInitializeState(observation, body_, latent_, &context.cost,
                                                      search_, search_mht_, context.rng));
    frames_since_search_ = 0;
  }
  mht_->SetRedetections(std::move(states));
  return search;
}

bool MhtRedetection::TrackLooksLost() const {
  constexpr size_t kMinHistory = 10;
  if (options_.lost_ratio <= 0 || recent_costs_.size() < kMinHistory + 1) return false;
  std::vector<double> before(recent_costs_.begin(), recent_costs_.end() - 1);
  std::nth_element(before.begin(), before.begin() + before.size() / 2, before.end());
  return recent_costs_.back() > options_.lost_ratio * before[before.size() / 2];
}

std::optional<double> MhtRedetection::TurnHeading(int frame) const {
  if (last_state_.size() == 0) return std::nullopt;
  TurnHeadingInput input;
  input.last_heading_rad = last_state_[kStateHeadingRow];
  input.turn_rad = options_.turn_rad;
  if (const std::optional<MhtTracker::HeadingPrior> guide = GuidePriorAt(frame)) {
    input.guide_heading_rad = guide->heading_rad;
  } else if (recent_pelvis_.size() >= kTravelFrames + 1) {
    input.recent_travel_mm = recent_pelvis_.back() - recent_pelvis_.front();
  }
  return llctrack::TurnHeading(input, dynamics_);
}

}  // namespace llctrack
