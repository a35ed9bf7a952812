// The analytic likelihood's fast model (LikelihoodOptions::analytic_model =
// kFast), internal to the likelihood module.
//
// Per hypothesis, in likelihood pixels of the observation's (undistorted)
// pinhole camera:
//  1. Each part whose axis end points are both at least kMinDepthMm in front
//     of the camera becomes a trapezoid: the end points p0, p1 projected, the
//     radii scaled by fx over each end's depth (r0, r1), corners p0 -/+ r0 n,
//     p1 -/+ r1 n with n the unit normal of the projected axis u. Parts behind
//     the camera, or whose projected axis is shorter than kMinAxisPx (seen
//     end-on), are left out.
//  2. Its 4 sides are sampled every fast_side_step_px (ceil(length / step)
//     equal steps from each side's start corner; sides shorter than 1e-12 px
//     have no samples), and each sample is scored half the depth of the
//     raster edge band inside its side (analytic_likelihood.h, step 2).
//  3. A sample is visible when it lies in the image ([0, w-1] x [0, h-1],
//     before the band shift) and is not at least kHideMarginPx inside another
//     part's hide quad: its trapezoid with each end pushed out along the axis
//     by that end's radius (a bound of the cap ellipse), tested with 4 signed
//     distances to the quad's side lines. Depth order does not matter, as for
//     the exact model (the observation is a silhouette).
//  4. model_to_obs: mean over visible samples of the observed edge distance at
//     the nearest pixel of the scored point (T when none). obs_to_model: mean
//     over every fast_edge_stride-th observed edge pixel of
//     min(distance to the polyline through consecutive visible scored samples
//     of each part's closed chain, T); an isolated visible sample counts as a
//     point; T per pixel when there is no visible sample; T when the
//     observation has no edge pixel.
//  5. silhouette (when weighted): grid points every fast_silhouette_grid_px
//     over the parts' boxes in the image, a point being model when inside
//     some trapezoid (signed distances >= 0); 1 - I / (M + A - I) with M and I
//     the model and model-and-silhouette point counts times the squared grid
//     spacing and A the observed silhouette's area (0 when the union is
//     empty).
// Costs are those of the plain loops above up to rounding (1e-9 relative);
// the implementation merges collinear runs of samples into one segment and
// tests visibility only against parts whose boxes overlap.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "llctrack/likelihood/likelihood.h"

namespace llctrack::analytic_fast {

inline constexpr double kMinAxisPx = 1e-6;
inline constexpr double kHideMarginPx = 0.5;

// The subsampled observed edge pixels of one observation (step 4), as
// coordinates in pixels, bucketed into square cells of side T so that a
// segment is compared only with the pixels of the cells within T of its box
// (a pixel farther than T from a segment cannot change min(distance, T)).
struct EdgeSubsample {
  std::vector<double> x, y;  // sorted by cell (row-major cells), row-major inside
  double cell_px = 1.0;
  int cols = 0, rows = 0;
  std::vector<int> cell_begin;  // rows * cols + 1 offsets into x, y
};
void SubsampleEdges(const Observation& observation, int stride, EdgeSubsample* out);

// Per-thread scratch, structure-of-arrays; reused so the hot loop does not
// allocate once its buffers have grown. Only the first num_parts parts,
// runs.size() runs and num_samples samples are this hypothesis's.
struct FastWorkspace {
  // Per kept part: trapezoid corners A, B, C, D (p0 - r0 n, p1 - r1 n,
  // p1 + r1 n, p0 + r0 n), hide-quad lines (inward unit normal nx, ny and
  // offset c per side: nx x + ny y + c = signed distance), boxes.
  int num_parts = 0;
  std::vector<double> corner_x, corner_y;        // 4 per part
  std::vector<double> line_nx, line_ny, line_c;  // 4 per part, hide quad
  std::vector<double> fill_c;                    // 4 per part, the trapezoid itself
  std::vector<double> box_min_x, box_min_y, box_max_x, box_max_y;  // hide quad
  // Per part: the other parts whose hide-quad box meets its trapezoid's box,
  // near_parts[near_begin[p], near_begin[p + 1]).
  std::vector<int> near_parts, near_begin;
  std::vector<int> run_tests;  // the parts one run is tested against
  // The generated samples of one side: consecutive on the part's closed
  // chain. links_next: the next generated sample of the part (the first of
  // the next run, or of the part's first run after its last) follows this
  // run's last sample on the chain.
  struct Run {
    int part, side;         // side: 4 * part + side index
    int begin, end;         // samples [begin, end)
    int first_step, steps;  // sample begin is step first_step of the side's steps
    int next;               // the part's next generated sample after end - 1
    bool links_next;
  };
  std::vector<Run> runs;  // grouped by part, in chain order
  // Per sample (grouped by part, then side, in chain order).
  int num_samples = 0;
  std::vector<double> x, y, sx, sy;  // on the side; scored (band-shifted)
  std::vector<unsigned char> visible;
  // Segments of the visible polyline (the first num_segments).
  int num_segments = 0;
  std::vector<double> seg_ax, seg_ay, seg_dx, seg_dy, seg_inv_len2;
  std::vector<double> nearest_d2;  // per subsampled edge pixel
};

// One hypothesis (steps 1-5).
CostTerms Score(const Observation& observation, const EdgeSubsample& edges,
                const BodyGeometry& geometry, const LikelihoodOptions& options, FastWorkspace* ws);

// The visible samples of steps 1-3 (on the sides, before the band shift).
std::vector<Eigen::Vector2d> VisibleSamples(const Observation& observation,
                                            const BodyGeometry& geometry,
                                            const LikelihoodOptions& options);

}  // namespace llctrack::analytic_fast
