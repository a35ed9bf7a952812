#include "llctrack/track/online_heading_guide.h"

#include <cmath>
#include <numeric>
#include <string>
#include <utility>

#include "llctrack/util/angle.h"
#include "llctrack/util/check_failure.h"
#include "llctrack/util/error.h"

namespace llctrack {

OnlineHeadingGuide::OnlineHeadingGuide(const HeadingGuideOptions& options, GlobalDynamics dynamics,
                                       double frame_interval_s)
    : options_(options), dynamics_(std::move(dynamics)), frame_interval_s_(frame_interval_s) {
  std::string error;
  if (!options.Check(&error)) throw Error(error);
  LLCTRACK_CHECK(frame_interval_s > 0 && std::isfinite(frame_interval_s));
}

void OnlineHeadingGuide::Add(const Eigen::Vector3d& filtered_pelvis_mm,
                             double tracked_heading_rad) {
  const size_t span = 2 * static_cast<size_t>(options_.half_window);
  pelvis_.push_back(filtered_pelvis_mm);
  if (pelvis_.size() > span + 1) pelvis_.pop_front();
  travel_rad_.reset();
  if (pelvis_.size() == span + 1) {
    Eigen::Vector3d displacement = pelvis_.back() - pelvis_.front();
    displacement.y() = 0;
    const double speed = displacement.norm() / (span * frame_interval_s_);
    if (speed >= options_.min_speed_mm_s) travel_rad_ = dynamics_.HeadingAlong(displacement);
  }
  if (!travel_rad_) {
    gaps_.clear();
    return;
  }
  gaps_.push_back(std::abs(WrapAngle(tracked_heading_rad - *travel_rad_)));
  if (gaps_.size() > static_cast<size_t>(options_.trigger_window)) gaps_.pop_front();
  if (gaps_.size() < static_cast<size_t>(options_.trigger_window)) return;
  const double mean = std::accumulate(gaps_.begin(), gaps_.end(), 0.0) / gaps_.size();
  max_disagreement_rad_ = std::max(max_disagreement_rad_, mean);
  if (mean > options_.trigger_deg * M_PI / 180.0) triggered_ = true;
}

std::optional<double> OnlineHeadingGuide::NextHeading() const {
  if (!triggered_) return std::nullopt;
  return travel_rad_;
}

}  // namespace llctrack
