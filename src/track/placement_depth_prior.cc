#include "llctrack/track/placement_depth_prior.h"

#include <algorithm>
#include <cmath>

#include "llctrack/util/check_failure.h"
#include "llctrack/util/error.h"

namespace llctrack {

bool PlacementDepthPriorOptions::Check(std::string* error) const {
  const CheckFailure fail(error);
  if (!(placement_sd_mm > 0) || !std::isfinite(placement_sd_mm))
    return fail("depth prior: placement_sd_mm must be > 0");
  if (!(floor_sd_mm >= 0) || !std::isfinite(floor_sd_mm))
    return fail("depth prior: floor_sd_mm must be >= 0");
  if (!(window_s > 0) || !std::isfinite(window_s)) return fail("depth prior: window_s must be > 0");
  return true;
}

PlacementDepthPrior::PlacementDepthPrior(const PlacementDepthPriorOptions& options,
                                         double frame_interval_s)
    : options_(options) {
  std::string error;
  if (!options_.Check(&error)) throw Error(error);
  LLCTRACK_CHECK(frame_interval_s > 0 && std::isfinite(frame_interval_s));
  window_frames_ = std::max(1, static_cast<int>(std::lround(options_.window_s / frame_interval_s)));
}

void PlacementDepthPrior::Reset(int frame, const Eigen::Vector3d& known_pelvis_mm) {
  samples_.clear();
  samples_.emplace_back(frame, known_pelvis_mm);
}

void PlacementDepthPrior::Add(int frame, const Eigen::Vector3d& placed_mm) {
  LLCTRACK_CHECK(samples_.empty() || frame > samples_.back().first);
  if (!placed_mm.allFinite()) return;
  samples_.emplace_back(frame, placed_mm);
  while (samples_.front().first < frame - window_frames_) samples_.pop_front();
}

std::optional<DepthPrior> PlacementDepthPrior::At(int frame,
                                                  const Eigen::Vector3d& camera_center_mm) const {
  if (!options_.enabled || samples_.size() < 2) return std::nullopt;
  // Samples older than the window at `frame` are left out.
  double n = 0, mean_k = 0;
  Eigen::Vector3d mean_q = Eigen::Vector3d::Zero();
  for (const auto& [k, q] : samples_) {
    if (k < frame - window_frames_) continue;
    n += 1;
    mean_k += k;
    mean_q += q;
  }
  if (n < 2) return std::nullopt;
  mean_k /= n;
  mean_q /= n;
  double skk = 0;
  Eigen::Vector3d skq = Eigen::Vector3d::Zero();
  for (const auto& [k, q] : samples_) {
    if (k < frame - window_frames_) continue;
    skk += (k - mean_k) * (k - mean_k);
    skq += (k - mean_k) * (q - mean_q);
  }
  // skk > 0: the samples are on distinct frames.
  const double dk = frame - mean_k;
  const Eigen::Vector3d fitted = mean_q + (dk / skk) * skq;
  DepthPrior prior;
  prior.camera_center_mm = camera_center_mm;
  prior.distance_mm = (fitted - camera_center_mm).norm();
  const double s = options_.placement_sd_mm, f = options_.floor_sd_mm;
  prior.sd_mm = std::sqrt(f * f + s * s * (1.0 / n + dk * dk / skk));
  if (!(prior.distance_mm > 0) || !std::isfinite(prior.distance_mm)) return std::nullopt;
  return prior;
}

}  // namespace llctrack
