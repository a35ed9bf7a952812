// The likelihood of a body pose given one video frame, as a matching cost.
//
// The paper (Sec. 4, "Likelihood computation") projects each predicted model
// onto the image and takes "the chamfer matching cost between the projected
// model and the image silhouettes ... to be proportional to the negative
// log-likelihood". Here that cost is the bidirectional truncated chamfer
// distance between the model's silhouette edges and the observed silhouette's
// edges, plus an optional silhouette-overlap term:
//
//   total = model_to_obs_weight * model_to_obs      (pixels)
//         + obs_to_model_weight * obs_to_model      (pixels)
//         + silhouette_weight   * silhouette        (1 - IoU, in [0, 1])
//
//   model_to_obs = mean over model edge points p of min(d(p, observed edges), T)
//   obs_to_model = mean over observed edge pixels q of min(d(q, model edges), T)
//
// with T = Observation::truncation_px and distances in likelihood pixels. An
// empty set averages to T (the worst value), so a person who is absent, a
// fully-foreground frame, or a model entirely off-screen all give finite costs.
// Model edges are those of the union of the parts' silhouettes (the observed
// edges come from a silhouette too, so inner edges cannot be matched), clipped
// to the image with the same border rule as the observation (observation.h).
//
// Two implementations with this one contract, chosen by name:
//   "raster"   — raster_likelihood.h: OSMesa renders a tiled atlas of the
//                batch, the CPU extracts edges and chamfer costs per tile;
//   "analytic" — analytic_likelihood.h: cylinders' outlines projected and
//                sampled analytically, no rendering.
// Both score a batch with results independent of batch size, order, and
// thread count.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "llctrack/body/cylinder.h"
#include "llctrack/likelihood/observation.h"

namespace llctrack {

// One hypothesis's cost and its parts (for diagnostics); all finite.
struct CostTerms {
  double total = 0.0;
  double model_to_obs = 0.0;  // pixels, in [0, T]
  double obs_to_model = 0.0;  // pixels, in [0, T]
  double silhouette = 0.0;    // 1 - IoU in [0, 1]; 0 unless silhouette_weight > 0
  int model_edge_points = 0;  // model edge pixels (raster) or samples (analytic) scored
};

// Where the raster path's chamfer stages run (LikelihoodOptions::raster_scoring).
enum class RasterScoring {
  kCpu,     // label tiles read back, scored on the TBB pool (chamfer.h)
  kShader,  // a compute pass scores the label layers in the GL context; needs OpenGL 4.3
};

// "cpu" | "shader"; throws llctrack::Error naming `source` for anything else.
RasterScoring ParseRasterScoring(const std::string& text, const std::string& source);
std::string RasterScoringName(RasterScoring scoring);

// How the analytic path models a hypothesis (LikelihoodOptions::analytic_model).
enum class AnalyticModel {
  kExact,  // projected cylinder outlines, exact visibility (analytic_likelihood.h)
  kFast,   // projected trapezoids, cheap visibility, subsampled edges (analytic_likelihood.h)
};

// "exact" | "fast"; throws llctrack::Error naming `source` for anything else.
AnalyticModel ParseAnalyticModel(const std::string& text, const std::string& source);
std::string AnalyticModelName(AnalyticModel model);

struct LikelihoodOptions {
  double model_to_obs_weight = 0.5;
  double obs_to_model_weight = 0.5;
  // 0 leaves the silhouette term out (and uncomputed). A weight of T makes a
  // complete miss (IoU 0) cost as much as a fully truncated chamfer term.
  double silhouette_weight = 0.0;
  // Threads for the CPU stages; 0 = all cores. Results do not depend on it.
  int num_threads = 0;

  // Analytic path: spacing of the points sampled along the projected
  // outlines (likelihood pixels) and samples per cap circle.
  double sample_spacing_px = 1.0;
  int cap_circle_samples = 24;
  // Analytic path: the model of a hypothesis. kFast has other costs than
  // kExact (same contract, coarser geometry; src/likelihood/analytic_fast.h).
  // Default and the tracking check: docs/decisions/likelihood_speed.md.
  AnalyticModel analytic_model = AnalyticModel::kExact;
  // kFast only: spacing of the samples along each trapezoid side
  // (likelihood pixels), in [0.25, 10].
  double fast_side_step_px = 2.0;
  // kFast only: the observed-to-model term averages over every k-th observed
  // edge pixel (row-major order), k in [1, 64].
  int fast_edge_stride = 4;
  // kFast only, with silhouette_weight > 0: spacing of the grid (likelihood
  // pixels) on which the model's area and its overlap with the silhouette are
  // counted, in [1, 8].
  int fast_silhouette_grid_px = 2;

  // Raster path: at most this many hypotheses per GL pass (one atlas, one
  // read-back). A batch is split into about 4 passes (at least 16 tiles
  // each) so that the CPU stages of one pass overlap the drawing of the next.
  int max_tiles_per_pass = 256;
  // Raster path: facets around each cylinder (render/renderer.h), [3, 256].
  // llvmpipe's time is about proportional to it. With the renderer's
  // perimeter matching the drawn half-width lies between (pi/n)/tan(pi/n) and
  // (pi/n)/sin(pi/n) times the radius: 0.948 .. 1.026 at n = 8.
  int render_slices = 8;
  // Raster path: OpenGL contexts that draw a batch's tiles at once, each on
  // its own thread (llvmpipe does a draw's vertex work on the drawing
  // thread, so one context keeps one core busy). The batch is shared out in
  // contiguous parts; costs do not depend on it. 0 = 2 when the CPU stages
  // get 2 or more threads, else 1; at most 8.
  int render_threads = 0;
  // Raster path: where edges, distances and both chamfer terms (and the
  // silhouette counts) are computed. kShader reads back 8 numbers per tile
  // instead of its labels; its costs equal kCpu's bit for bit when
  // truncation_px <= 511 (src/likelihood/shader_chamfer.h). Default:
  // docs/decisions/likelihood_raster_scoring.md.
  RasterScoring raster_scoring = RasterScoring::kCpu;

  bool Check(std::string* error) const;
};

// Combines the terms into CostTerms::total by the formula above.
double TotalCost(const CostTerms& terms, const LikelihoodOptions& options);

class Likelihood {
 public:
  virtual ~Likelihood() = default;

  // "raster" or "analytic".
  virtual std::string name() const = 0;

  // Scores every hypothesis of `batch` (world-mm geometry, e.g. from the body
  // model's forward kinematics) against `observation`; on return costs has
  // batch.size() entries in batch order. Not re-entrant: use one Likelihood
  // per calling thread (the raster one owns a GL context).
  virtual void Score(const Observation& observation, const std::vector<BodyGeometry>& batch,
                     std::vector<CostTerms>* costs) = 0;

  // One hypothesis; equal to scoring it inside any batch.
  CostTerms ScoreOne(const Observation& observation, const BodyGeometry& geometry);
};

// "raster" | "analytic"; throws llctrack::Error naming the flag value for any
// other name, or when the options fail Check().
std::unique_ptr<Likelihood> MakeLikelihood(const std::string& name,
                                           const LikelihoodOptions& options);

// The names MakeLikelihood accepts, for --help texts.
std::vector<std::string> LikelihoodNames();

}  // namespace llctrack
