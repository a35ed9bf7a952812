#include "llctrack/eval/marker_error.h"

#include <algorithm>
#include <cmath>

#include "llctrack/util/error.h"

namespace llctrack {

namespace {
// Linear interpolation between order statistics (numpy's default).
double Quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return 0.0;
  const double position = q * static_cast<double>(sorted.size() - 1);
  const size_t lower = static_cast<size_t>(std::floor(position));
  const size_t upper = std::min(lower + 1, sorted.size() - 1);
  const double fraction = position - static_cast<double>(lower);
  return sorted[lower] + fraction * (sorted[upper] - sorted[lower]);
}

std::string FrameRange(const MarkerTable& table) {
  if (table.frames.empty()) return "no frames";
  return std::to_string(table.NumFrames()) + " frames, " + std::to_string(table.frames.front()) +
         ".." + std::to_string(table.frames.back());
}

}  // namespace

nlohmann::json MarkerErrorSummary::ToJson() const {
  return {{"frames", frames},
          {"mean_mm", mean_mm},
          {"median_mm", median_mm},
          {"p90_mm", p90_mm},
          {"max_mm", max_mm},
          {"frames_over_100mm", frames_over_100mm},
          {"frames_over_200mm", frames_over_200mm},
          {"per_frame_mm", per_frame_mm}};
}

MarkerErrorSummary SummarizeErrors(std::vector<double> per_frame_mm) {
  MarkerErrorSummary summary;
  summary.frames = static_cast<int>(per_frame_mm.size());
  summary.per_frame_mm = per_frame_mm;
  if (per_frame_mm.empty()) return summary;
  double sum = 0.0;
  for (double e : per_frame_mm) {
    sum += e;
    summary.frames_over_100mm += e > 100.0;
    summary.frames_over_200mm += e > 200.0;
  }
  summary.mean_mm = sum / static_cast<double>(per_frame_mm.size());
  std::sort(per_frame_mm.begin(), per_frame_mm.end());
  summary.median_mm = Quantile(per_frame_mm, 0.5);
  summary.p90_mm = Quantile(per_frame_mm, 0.9);
  summary.max_mm = per_frame_mm.back();
  return summary;
}

std::vector<int> MatchMarkerTables(const MarkerTable& truth, const MarkerTable& estimate,
                                   const std::string& truth_source,
                                   const std::string& estimate_source) {
  if (truth.frames != estimate.frames)
    ThrowFileError(estimate_source,
                   "has " + std::to_string(estimate.NumFrames()) + " frames (" +
                       (estimate.frames.empty() ? std::string("none")
                                                : std::to_string(estimate.frames.front()) + ".." +
                                                      std::to_string(estimate.frames.back())) +
                       "), " + truth_source + " has " + std::to_string(truth.NumFrames()) +
                       "; the frame lists must be equal");
  std::vector<int> index_in_estimate;
  for (const std::string& name : truth.marker_names) {
    const auto it = std::find(estimate.marker_names.begin(), estimate.marker_names.end(), name);
    if (it == estimate.marker_names.end())
      ThrowFileError(estimate_source,
                     "has no marker '" + name + "' (present in " + truth_source + ")");
    index_in_estimate.push_back(static_cast<int>(it - estimate.marker_names.begin()));
  }
  if (estimate.NumMarkers() != truth.NumMarkers())
    ThrowFileError(estimate_source, "has " + std::to_string(estimate.NumMarkers()) + " markers, " +
                                        truth_source + " has " +
                                        std::to_string(truth.NumMarkers()));
  return index_in_estimate;
}

SharedFrames KeepSharedFrames(const MarkerTable& truth, const MarkerTable& estimate,
                              const std::string& truth_source, const std::string& estimate_source) {
  SharedFrames shared;
  shared.truth.marker_names = truth.marker_names;
  shared.estimate.marker_names = estimate.marker_names;
  // Both tables list their frames in increasing order (ReadMarkerCsv's contract).
  for (int t = 0, e = 0; t < truth.NumFrames() && e < estimate.NumFrames();) {
    if (truth.frames[t] < estimate.frames[e]) {
      ++t;
    } else if (estimate.frames[e] < truth.frames[t]) {
      ++e;
    } else {
      shared.truth.AddFrame(truth.frames[t], truth.positions[t]);
      shared.estimate.AddFrame(estimate.frames[e], estimate.positions[e]);
      ++t;
      ++e;
    }
  }
  if (shared.truth.frames.empty()) {
    ThrowFileError(estimate_source, "shares no frame number with " + truth_source + " (" +
                                        FrameRange(estimate) + "; the truth has " +
                                        FrameRange(truth) + ")");
  }
  return shared;
}

MarkerErrorSummary CompareMarkers(const MarkerTable& truth, const MarkerTable& estimate,
                                  const std::string& truth_source,
                                  const std::string& estimate_source) {
  const std::vector<int> order = MatchMarkerTables(truth, estimate, truth_source, estimate_source);
  std::vector<double> per_frame;
  per_frame.reserve(truth.frames.size());
  for (int f = 0; f < truth.NumFrames(); ++f) {
    double sum = 0.0;
    for (int m = 0; m < truth.NumMarkers(); ++m)
      sum += (truth.positions[f][m] - estimate.positions[f][order[m]]).norm();
    per_frame.push_back(sum / truth.NumMarkers());
  }
  return SummarizeErrors(std::move(per_frame));
}

}  // namespace llctrack
