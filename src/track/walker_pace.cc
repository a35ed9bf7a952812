#include "llctrack/track/walker_pace.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "llctrack/util/check_failure.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

// The horizontal velocity components of the global dynamics' motion.
constexpr int kLateralRow = 0, kForwardRow = 2;

}  // namespace

bool WalkerPaceOptions::Check(std::string* error) const {
  const CheckFailure fail(error);
  if (!(window_s > 0) || !std::isfinite(window_s)) return fail("walker pace: window_s must be > 0");
  if (!(prior_s >= 0) || !std::isfinite(prior_s)) return fail("walker pace: prior_s must be >= 0");
  if (!(min_factor > 0 && min_factor <= 1) || !(max_factor >= 1) || !std::isfinite(max_factor)) {
    return fail("walker pace: needs 0 < min_factor <= 1 <= max_factor");
  }
  if (!(latent_exponent >= 0 && latent_exponent <= 1))
    return fail("walker pace: latent_exponent must be in [0, 1]");
  if (!(guided_prior_s >= 0) || !std::isfinite(guided_prior_s))
    return fail("walker pace: guided_prior_s must be >= 0");
  if (!(placement_min_span_s > 0 && placement_min_span_s <= window_s))
    return fail("walker pace: placement_min_span_s must be in (0, window_s]");
  return true;
}

WalkerPace::WalkerPace(const WalkerPaceOptions& options, const GlobalDynamics& dynamics)
    : options_(options) {
  std::string error;
  if (!options_.Check(&error)) throw Error(error);
  const Eigen::VectorXd mean = dynamics.MeanMotion();
  const Eigen::Vector3d horizontal(mean[kLateralRow], 0.0, mean[kForwardRow]);
  mean_speed_ = horizontal.norm();
  dt_ = dynamics.frame_interval_s();
  enabled_ = options_.enabled && mean_speed_ >= kMinMeanSpeedMmS;
  if (enabled_) forward_ = horizontal / mean_speed_;
  prior_weight_s_ = options_.prior_s;
}

void WalkerPace::SetPrior(double factor, double weight_s) {
  LLCTRACK_CHECK(std::isfinite(factor) && weight_s >= 0 && std::isfinite(weight_s));
  prior_factor_ = std::clamp(factor, options_.min_factor, options_.max_factor);
  prior_weight_s_ = weight_s;
  if (elapsed_frames_ == 0 && enabled_) factor_ = prior_factor_;
}

void WalkerPace::Reset(const Eigen::Vector3d& pelvis_mm) {
  steps_.clear();
  placements_.clear();
  pending_placement_.reset();
  if (options_.from_placement) placements_.emplace_back(0, pelvis_mm);
  elapsed_frames_ = 0;
  last_pelvis_ = pelvis_mm;
  factor_ = enabled_ ? prior_factor_ : 1.0;
  factor_from_placement_ = false;
}

void WalkerPace::ObservePlacement(const Eigen::Vector3d& placed_mm) {
  if (enabled_ && options_.from_placement && placed_mm.allFinite()) pending_placement_ = placed_mm;
}

void WalkerPace::Observe(const Eigen::Vector3d& pelvis_mm, double heading_rad) {
  if (!enabled_) return;
  const Eigen::Vector3d step = pelvis_mm - last_pelvis_;
  last_pelvis_ = pelvis_mm;
  steps_.push_back(step.dot(HeadingRotation(heading_rad) * forward_));
  const size_t window =
      std::max<size_t>(1, static_cast<size_t>(std::lround(options_.window_s / dt_)));
  while (steps_.size() > window) steps_.pop_front();
  ++elapsed_frames_;
  if (pending_placement_) {
    placements_.emplace_back(elapsed_frames_, *pending_placement_);
    pending_placement_.reset();
  }
  // The window's steps span frames elapsed - window .. elapsed.
  const int first_frame = elapsed_frames_ - static_cast<int>(window);
  while (!placements_.empty() && placements_.front().first < first_frame) placements_.pop_front();
  UpdateFactor(heading_rad);
}

std::optional<double> WalkerPace::PlacementSpeed(double heading_rad) const {
  if (placements_.size() < 2 || (placements_.back().first - placements_.front().first) * dt_ <
                                    options_.placement_min_span_s - 1e-9) {
    return std::nullopt;
  }
  const Eigen::Vector3d forward = HeadingRotation(heading_rad) * forward_;
  double mean_t = 0, mean_x = 0;
  for (const auto& [frame, placed] : placements_) {
    mean_t += frame * dt_;
    mean_x += placed.dot(forward);
  }
  const double n = static_cast<double>(placements_.size());
  mean_t /= n;
  mean_x /= n;
  double stt = 0, stx = 0;
  for (const auto& [frame, placed] : placements_) {
    const double dt = frame * dt_ - mean_t;
    stt += dt * dt;
    stx += dt * (placed.dot(forward) - mean_x);
  }
  return stx / stt;  // stt > 0: two placements are on distinct frames
}

void WalkerPace::UpdateFactor(double heading_rad) {
  const double window_s = steps_.size() * dt_;
  const std::optional<double> placement_speed = PlacementSpeed(heading_rad);
  factor_from_placement_ = placement_speed.has_value();
  const double ratio = placement_speed ? *placement_speed / mean_speed_
                                       : std::accumulate(steps_.begin(), steps_.end(), 0.0) /
                                             (window_s * mean_speed_);
  const double elapsed_s = elapsed_frames_ * dt_;
  const double blended =
      (prior_weight_s_ * prior_factor_ + elapsed_s * ratio) / (prior_weight_s_ + elapsed_s);
  factor_ = std::clamp(blended, options_.min_factor, options_.max_factor);
}

double WalkerPace::latent_factor() const { return std::pow(factor_, options_.latent_exponent); }

GlobalDynamics WalkerPace::Paced(const GlobalDynamics& dynamics) const {
  std::array<Ar1Component, GlobalDynamics::kMotionDims> components = dynamics.components();
  components[kLateralRow].mean *= factor_;
  components[kForwardRow].mean *= factor_;
  return GlobalDynamics(components, dynamics.frame_interval_s());
}

}  // namespace llctrack
