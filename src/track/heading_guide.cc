#include "llctrack/track/heading_guide.h"

#include <algorithm>
#include <cmath>

#include "llctrack/util/angle.h"
#include "llctrack/util/check_failure.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

std::vector<std::optional<double>> TravelHeadings(const std::vector<Eigen::Vector3d>& pelvis,
                                                  double frame_interval_s,
                                                  const GlobalDynamics& dynamics,
                                                  const HeadingGuideOptions& options) {
  const int n = static_cast<int>(pelvis.size());
  std::vector<std::optional<double>> headings(n);
  for (int t = 0; t < n; ++t) {
    const int from = std::max(0, t - options.half_window);
    const int to = std::min(n - 1, t + options.half_window);
    if (to == from) continue;
    Eigen::Vector3d displacement = pelvis[to] - pelvis[from];
    displacement.y() = 0;
    const double speed = displacement.norm() / ((to - from) * frame_interval_s);
    if (speed < options.min_speed_mm_s) continue;
    headings[t] = dynamics.HeadingAlong(displacement);
  }
  return headings;
}

// The largest mean |tracked - travel| over trigger_window consecutive
// frames that all have a travel heading; 0 when no such run exists.
double MaxDisagreement(const std::vector<std::optional<double>>& travel,
                       const std::vector<double>& tracked, int window) {
  double best = 0.0, sum = 0.0;
  int run = 0;
  std::vector<double> gaps(travel.size(), 0.0);
  for (size_t t = 0; t < travel.size(); ++t) {
    if (!travel[t]) {
      run = 0;
      sum = 0.0;
      continue;
    }
    gaps[t] = std::abs(WrapAngle(tracked[t] - *travel[t]));
    sum += gaps[t];
    if (++run > window) sum -= gaps[t - window];
    if (run >= window) best = std::max(best, sum / window);
  }
  return best;
}

}  // namespace

bool HeadingGuideOptions::Check(std::string* error) const {
  const CheckFailure fail(error);
  if (half_window < 1 || trigger_window < 1) {
    return fail("heading guide: half_window and trigger_window must be >= 1");
  }
  if (!(min_speed_mm_s >= 0) || !std::isfinite(min_speed_mm_s)) {
    return fail("heading guide: min_speed_mm_s must be >= 0");
  }
  if (!(trigger_deg >= 0 && trigger_deg <= 180)) {
    return fail("heading guide: trigger_deg must be in [0, 180]");
  }
  if (!(sd_rad > 0) || !std::isfinite(sd_rad)) return fail("heading guide: sd_rad must be > 0");
  if (guided_passes < 1) return fail("heading guide: guided_passes must be >= 1");
  if (!(retrack_deg >= 0 && retrack_deg <= 180)) {
    return fail("heading guide: retrack_deg must be in [0, 180]");
  }
  if (retrack_margin < 0) return fail("heading guide: retrack_margin must be >= 0");
  return true;
}

std::vector<bool> RetrackFrames(const std::vector<std::optional<double>>& previous_guide,
                                const std::vector<std::optional<double>>& guide,
                                const std::vector<double>& previous_heading_rad, double retrack_deg,
                                int margin) {
  const int n = static_cast<int>(previous_heading_rad.size());
  if (retrack_deg <= 0) return std::vector<bool>(n, true);
  auto steered = [&](const std::vector<std::optional<double>>& headings, int t) {
    return t < static_cast<int>(headings.size()) && headings[t] ? *headings[t]
                                                                : previous_heading_rad[t];
  };
  const double threshold_rad = retrack_deg * M_PI / 180.0;
  std::vector<bool> retrack(n, false);
  for (int t = 0; t < n; ++t) {
    if (std::abs(WrapAngle(steered(guide, t) - steered(previous_guide, t))) <= threshold_rad)
      continue;
    for (int u = std::max(0, t - margin); u <= std::min(n - 1, t + margin); ++u) retrack[u] = true;
  }
  return retrack;
}

HeadingGuide MakeHeadingGuide(const std::vector<Eigen::Vector3d>& smoothed_pelvis_mm,
                              const std::vector<double>& tracked_heading_rad,
                              double frame_interval_s, const GlobalDynamics& dynamics,
                              const HeadingGuideOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw Error(error);
  if (smoothed_pelvis_mm.size() != tracked_heading_rad.size()) {
    throw Error("heading guide: " + std::to_string(smoothed_pelvis_mm.size()) +
                " pelvis positions but " + std::to_string(tracked_heading_rad.size()) +
                " headings");
  }
  LLCTRACK_CHECK(frame_interval_s > 0 && std::isfinite(frame_interval_s));
  HeadingGuide guide;
  guide.heading_rad = TravelHeadings(smoothed_pelvis_mm, frame_interval_s, dynamics, options);
  guide.max_disagreement_rad =
      MaxDisagreement(guide.heading_rad, tracked_heading_rad, options.trigger_window);
  guide.triggered = guide.max_disagreement_rad > options.trigger_deg * M_PI / 180.0;
  return guide;
}

std::optional<double> TurnHeading(const TurnHeadingInput& input, const GlobalDynamics& dynamics) {
  if (input.turn_rad <= 0) return std::nullopt;
  double heading = 0.0;
  if (input.guide_heading_rad) {
    heading = *input.guide_heading_rad;
  } else {
    if (!input.recent_travel_mm) return std::nullopt;
    const Eigen::Vector3d& travel = *input.recent_travel_mm;
    if (std::hypot(travel.x(), travel.z()) < input.min_travel_mm) return std::nullopt;
    heading = dynamics.HeadingAlong(travel);
  }
  heading = UnwrapNear(heading, input.last_heading_rad);
  if (std::abs(heading - input.last_heading_rad) <= input.turn_rad) return std::nullopt;
  return heading;
}

}  // namespace llctrack
