// The raster likelihood's chamfer stages inside the GL pipeline
// (LikelihoodOptions::raster_scoring = kShader): a compute pass over the
// renderer's label layers (shaders/tile_chamfer.comp.glsl) finds each tile's
// model edges by chamfer.h's rule and sums both chamfer terms and the
// silhouette counts in integers, so a pass reads back 8 numbers per tile
// instead of its labels.
//
// The sums are exact: distances are min(sqrt(d2), T) for integer d2 (the
// observation's edge distances, distance_transform.h, and the model-side
// distances, looked up in a table of the same float values), held in fixed
// point with fixed_shift() fraction bits. Each such float is a whole
// multiple of 2^-fixed_shift() when T <= 511 (it is 0 or at least 1, with a
// 24-bit mantissa), so the costs made from the sums (Costs) equal, bit for
// bit, those of the CPU stages (chamfer.h ScoreMaskTile) of the same tiles;
// for a larger T each value is rounded to 2^-fixed_shift() px.
//
// Internal to the likelihood module. Create, use and destroy on the thread
// whose context is current (render/gl_context.h).
#pragma once

#include <cstdint>
#include <vector>

#include "llctrack/likelihood/likelihood.h"
#include "llctrack/likelihood/observation.h"
#include "llctrack/render/gl_context.h"
#include "llctrack/render/renderer.h"

namespace llctrack::internal {

// One tile's sums; distances in units of 2^-fixed_shift px.
struct TileSums {
  std::uint32_t model_edge_points = 0;
  std::uint64_t model_to_obs_fixed = 0;  // over the model edge pixels
  std::uint64_t obs_to_model_fixed = 0;  // over the observed edge pixels
  std::uint32_t model_area = 0;          // model pixels
  std::uint32_t intersection = 0;        // model pixels in the observed silhouette
};

class ShaderChamfer {
 public:
  // Compiles the compute program in `context` (current on this thread);
  // throws llctrack::Error when the context has no compute shaders.
  explicit ShaderChamfer(GlContext& context);
  ~ShaderChamfer();
  ShaderChamfer(const ShaderChamfer&) = delete;
  ShaderChamfer& operator=(const ShaderChamfer&) = delete;

  // Uploads what the tiles are scored against, unless the observation of
  // `id` is already uploaded (the caller gives each observation it scores
  // against a new id).
  void SetObservation(const Observation& observation, std::uint64_t id);

  // Sums of the tiles in `layers` (render/renderer.h): tile i is
  // requests[layers.first + i], its roi inside the observation's image.
  // Appends layers.count entries to `sums`.
  void Score(const LabelLayers& layers, const std::vector<TileRequest>& requests,
             bool with_silhouette, std::vector<TileSums>* sums);

  // Fraction bits of the fixed-point distances for truncation T: 23 for
  // T <= 511, fewer above (so T * 2^shift stays below 2^32).
  static int FixedShift(int truncation_px);

  // The hypothesis's CostTerms from its sums (likelihood.h; total by
  // `options`, silhouette only when weighted).
  static CostTerms Costs(const TileSums& sums, const Observation& observation,
                         const LikelihoodOptions& options);

 private:
  GlContext& context_;
  GlProgram program_;
  enum Buffer { kTiles, kDistance, kSilhouette, kEdges, kRoots, kModelEdges, kSums, kNumBuffers };
  unsigned int buffers_[kNumBuffers] = {};
  std::uint64_t observation_id_ = 0;
  bool has_observation_ = false;
  cv::Size image_size_;
  int truncation_px_ = 0;
  int num_observed_edges_ = 0;
  int silhouette_row_words_ = 0;
  std::size_t model_edge_capacity_ = 0;  // words allocated in kModelEdges
  std::vector<std::uint32_t> scratch_;
};

}  // namespace llctrack::internal
