// The paper's error measure (Sec. 4, after Sigal et al. 2004): per frame, the
// mean absolute 3-D distance in millimetres between true and estimated
// positions of the 15 body markers; summarised over the clip.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "llctrack/eval/marker_table.h"

namespace llctrack {

struct MarkerErrorSummary {
  int frames = 0;
  double mean_mm = 0, median_mm = 0, p90_mm = 0, max_mm = 0;
  int frames_over_100mm = 0;
  int frames_over_200mm = 0;
  std::vector<double> per_frame_mm;  // F values, in frame order

  nlohmann::json ToJson() const;
};

// Compares two tables frame by frame. Both must list the same frames and the
// same marker names (order may differ); otherwise throws llctrack::Error that
// names `truth_source` / `estimate_source` and the first mismatch.
MarkerErrorSummary CompareMarkers(const MarkerTable& truth, const MarkerTable& estimate,
                                  const std::string& truth_source = "truth",
                                  const std::string& estimate_source = "estimate");

// For each truth marker, its index in `estimate`, after checking that both
// list the same frames and the same marker names; throws llctrack::Error as
// CompareMarkers does.
std::vector<int> MatchMarkerTables(const MarkerTable& truth, const MarkerTable& estimate,
                                   const std::string& truth_source = "truth",
                                   const std::string& estimate_source = "estimate");

// The frames both tables have, by frame number: each table cut to them, in
// frame order (a track started at `track --start-frame N`, or by an init
// search that waited for the person, covers only part of its clip's truth).
// Throws llctrack::Error naming `estimate_source` and both tables' frame
// ranges when they share no frame.
struct SharedFrames {
  MarkerTable truth, estimate;
};
SharedFrames KeepSharedFrames(const MarkerTable& truth, const MarkerTable& estimate,
                              const std::string& truth_source = "truth",
                              const std::string& estimate_source = "estimate");

// Summary statistics of per-frame errors (median and p90 by linear
// interpolation between order statistics).
MarkerErrorSummary SummarizeErrors(std::vector<double> per_frame_mm);

}  // namespace llctrack
