// The observed-to-model term of the analytic likelihood
// (analytic_likelihood.h, step 4): the mean truncated distance from the
// observed edge pixels to the nearest visible outline segment, by a search on
// a fine grid that returns exactly the minimum over all segments. Internal to
// src/likelihood.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "llctrack/likelihood/observation.h"

namespace llctrack::analytic_internal {

struct Segment {
  Eigen::Vector2d a;
  Eigen::Vector2d b;
};

// Segments between consecutive visible samples sorted by grid cell, as
// structure of arrays for SegmentDistance2: `a`, `ab` = b - a and |ab|^2;
// per cell the bounding box of its segments (min x, min y, max x, max y).
struct SortedSegments {
  std::vector<double> ax, ay, abx, aby, length2;
  std::vector<double> cell_box;
};

// The segments and the buffers reused across hypotheses (one per thread).
struct SegmentScratch {
  std::vector<Segment> segments;  // the input: filled by the caller
  std::vector<int> cell_start;
  std::vector<int> cell_fill;
  std::vector<int> cell_of_segment;
  SortedSegments sorted;
};

// Mean over the observed edge pixels q of sqrt(min(T^2, min over segments of
// |q - nearest point of the segment|^2)), the squared distance formed as
//   t = |ab|^2 > 0 ? clamp((q - a).ab / |ab|^2, 0, 1) : 0,  |a + t ab - q|^2;
// T when there is no observed edge pixel or no segment.
double MeanObservationToModel(const Observation& observation, SegmentScratch* scratch);

}  // namespace llctrack::analytic_internal
