// The likelihood of likelihood.h by analytic projection, without rendering.
//
// Per hypothesis:
//  1. Each tapered cylinder's outline is projected analytically
//     (cylinder_outline.h): the two occluding contour generators and the two
//     cap ellipses, whose convex hull is the part's image outline.
//  2. Points are sampled along every outline edge every sample_spacing_px
//     (in 3-D between the edge's world end points, then projected with the
//     camera's distortion). Each sample is then scored half the depth of the
//     raster edge band inside the outline: the observed (and raster model)
//     edge pixels are silhouette pixels with a 4-neighbour outside, whose
//     centres lie between 0 and max(|n.x|, |n.y|) pixels inside a straight
//     boundary of normal n, so the band's centre line is where a sample
//     on the exact outline is best compared with them. Without this shift
//     the analytic cost at the true pose is biased up by about half a pixel
//     per term, and poses that shrink thin parts score better than the truth.
//  3. Self-occlusion. The observation is a silhouette, so only the outer
//     boundary of the union of the parts' projections can be matched; depth
//     order does not matter (whichever part is in front, a point inside
//     another part's projection is inside the union). A sample is therefore
//     dropped when it lies at least half a pixel inside the union of the
//     parts: more than that inside one other part's outline, or with all 8
//     points at half a pixel around it inside some part (this catches points
//     covered by two other parts together). Half a pixel, because the raster
//     path's edge pixels are the union's inner boundary, within a pixel of it.
//     Inner contours (an arm crossing the torso) are invisible to this path
//     exactly as to the raster path.
//     Samples outside the image are dropped too (the observation has no
//     edges along the image border).
//  4. model_to_obs: mean over the kept samples of the observed edge distance
//     (bilinear). obs_to_model: for every observed edge pixel, the exact
//     distance to the nearest kept outline segment (between consecutive kept
//     samples; an isolated kept sample counts as a point), truncated; a
//     uniform grid of cell size > T limits the search to 3x3 cells.
//  5. silhouette (when weighted): the outlines filled into a mask over their
//     bounding box, then 1 - IoU with the observed silhouette.
// Hypotheses are scored in parallel (TBB), each independently: the result of
// one never depends on the batch, its order or the number of threads.
// The costs are bit for bit those of the plain loops that steps 1-5
// describe (kept as tests/likelihood/analytic_reference.h): the fast path
// only reorders exact decisions and skips work that cannot change a result.
//
// With LikelihoodOptions::analytic_model = kFast the same contract is met
// with a coarser model (src/likelihood/analytic_fast.h): each part a
// projected trapezoid (no caps, no hull), its sides sampled every
// fast_side_step_px, a sample hidden when half a pixel inside another part's
// trapezoid pushed out at its ends by their radii (4 signed distances),
// model_to_obs by one nearest-pixel look-up per sample, and obs_to_model over
// every fast_edge_stride-th observed edge pixel; the silhouette term counted
// on a grid. Its costs differ from kExact's.
// Speed against a bodytrack-style term: docs/decisions/likelihood_speed.md.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "llctrack/likelihood/likelihood.h"

namespace llctrack {
namespace internal {
class BatchParallelFor;
}
namespace analytic_fast {
struct EdgeSubsample;
}

class AnalyticLikelihood : public Likelihood {
 public:
  // Throws llctrack::Error when the options fail Check().
  explicit AnalyticLikelihood(const LikelihoodOptions& options);
  ~AnalyticLikelihood() override;

  std::string name() const override { return "analytic"; }
  void Score(const Observation& observation, const std::vector<BodyGeometry>& batch,
             std::vector<CostTerms>* costs) override;

 private:
  struct Workspaces;  // per-thread scratch, kept across calls

  LikelihoodOptions options_;
  std::unique_ptr<internal::BatchParallelFor> parallel_;
  std::unique_ptr<Workspaces> workspaces_;
  std::unique_ptr<analytic_fast::EdgeSubsample> edges_;  // kFast: this batch's observed edges
};

// One hypothesis, single-threaded (what Score runs per batch entry), with
// either analytic model.
CostTerms ScoreAnalytic(const Observation& observation, const BodyGeometry& geometry,
                        const LikelihoodOptions& options);

// The visible outline samples of a hypothesis (steps 1-3 above, or of the
// fast model), in likelihood pixels, for diagnostics and overlays.
std::vector<Eigen::Vector2d> VisibleOutlineSamples(const Observation& observation,
                                                   const BodyGeometry& geometry,
                                                   const LikelihoodOptions& options);

}  // namespace llctrack
