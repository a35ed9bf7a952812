// The visibility test of the analytic likelihood (analytic_likelihood.h,
// step 3): which outline samples lie at least kHiddenDepthPx inside the union
// of the parts' outlines, decided exactly as SignedDistanceInside
// (cylinder_outline.h) would decide it for every probe, from per-outline edge
// tables with early exits. Internal to src/likelihood.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "llctrack/likelihood/cylinder_outline.h"

namespace llctrack::analytic_internal {

// A sample deeper than this inside another part's outline is hidden (step 3).
inline constexpr double kHiddenDepthPx = 0.5;
// Probe points around a sample, kHiddenDepthPx away at angles k 2 pi / kProbes.
inline constexpr int kProbes = 8;

// The probe whose direction is nearest the outward normal (-inward), tried
// first: for a sample on the union's boundary it is the one left uncovered.
// 0 when there is no normal. Changes the time the test takes, not its outcome.
int FirstProbe(const Eigen::Vector2d& inward);

// Every outline's edges (structure of arrays) for the visibility test: the
// line distance of p to edge i is Cross(e_i, p - a_i) / |e_i|, formed as
// SignedDistanceInside forms it.
struct OutlineEdges {
  std::vector<double> ax, ay, ex, ey, norm;
  std::vector<int> begin;      // per outline: first edge (+ one past the end)
  std::vector<double> margin;  // per outline: rounding margin (pixels), see CoveredBy
  // Per outline: the edge that last decided a test, where the next test
  // starts (neighbouring samples tend to be decided by the same edge). Only
  // the order of the edges changes; the tests' outcomes cannot.
  std::vector<int> hint;
  // Per outline: its bounding box grown by kHiddenDepthPx (min x, min y,
  // max x, max y), formed as the reference forms it.
  std::vector<double> probe_box;
  void Clear() {
    ax.clear(), ay.clear(), ex.clear(), ey.clear(), norm.clear(), begin.clear(), margin.clear();
    hint.clear(), probe_box.clear();
  }
};

// Buffers reused across hypotheses (one per thread).
struct VisibilityScratch {
  const CylinderOutline* outlines = nullptr;  // the current hypothesis's
  size_t num_outlines = 0;
  OutlineEdges edges;
  std::vector<int> candidates;
};

// visible[s] = 1 when sample s (pinhole and distorted pixel positions,
// owner = index of its outline among the first num_outlines, first_probe
// from FirstProbe) lies inside the width x height image and is not hidden
// in the union of the outlines; 0 otherwise.
void MarkVisible(const std::vector<CylinderOutline>& outlines, size_t num_outlines,
                 const std::vector<Eigen::Vector2d>& pinhole,
                 const std::vector<Eigen::Vector2d>& pixel, const std::vector<int>& owner,
                 const std::vector<int>& first_probe, int width, int height,
                 VisibilityScratch* scratch, std::vector<char>* visible);

}  // namespace llctrack::analytic_internal
