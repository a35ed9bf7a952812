// The likelihood of likelihood.h by rasterisation (OSMesa).
//
// Per batch, in passes of at most max_tiles_per_pass hypotheses (the CPU
// stages of one pass run on the pool while the calling thread draws the next):
//  1. Region of interest per hypothesis: the image bounding box of its
//     cylinders (each cylinder lies inside the two spheres on its end caps,
//     whose exact projected extents are cheap), grown by 2 pixels and clipped
//     to the likelihood image. A hypothesis wholly outside the image is not
//     rendered: it has no model edge.
//  2. One instanced draw of every hypothesis of the pass into a tiled atlas
//     (render/renderer.h RenderTiles: per-instance data in a buffer, one
//     read-back), render_slices facets per cylinder.
//  3. Per tile, on all cores (TBB): model edges (chamfer.h), the model-edge
//     distance field (distance_transform.h ColumnDistanceField: only the
//     vertical pass; the observed edge pixels finish it), the two chamfer
//     terms and, when weighted, the silhouette overlap.
//     With raster_scoring = kShader, the third step is done in the GL context,
//     as a compute pass over the label layers right after each draw; the
//     drawing thread reads back 8 sums per tile, no labels, and the same
//     costs come out (src/likelihood/shader_chamfer.h).
// The renderer draws the undistorted pinhole model; the observation is made
// undistorted for it (observation.h).
//
// Threads: the GL context is created on the first Score() call, on that
// thread, and every later call must come from the same thread (checked);
// scoring from several threads needs one RasterLikelihood per thread, each
// with its own context. With render_threads > 1 the first call also starts
// render_threads - 1 drawing threads, each with a context of its own, which
// draw the later parts of every batch while the calling thread draws the
// first (steps 1 and 3 stay with the caller and the pool). When the pool
// has no more threads than the drawing threads (kCpu), each drawing thread
// instead takes passes of the batch in turn and runs steps 1 to 3 on them
// itself. The CPU stages use num_threads threads; results do not depend on
// the thread counts, the batch size or the pass split.
#pragma once

#include <cstdint>
#include <exception>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <thread>
#include <vector>

#include "llctrack/camera/camera.h"
#include "llctrack/likelihood/likelihood.h"

namespace llctrack {
namespace internal {
class BatchParallelFor;
class RenderLane;
class ShaderChamfer;
}  // namespace internal
class GlContext;
class Renderer;
struct RenderOptions;

class RasterLikelihood : public Likelihood {
 public:
  // Throws llctrack::Error when the options fail Check().
  explicit RasterLikelihood(const LikelihoodOptions& options);
  ~RasterLikelihood() override;

  std::string name() const override { return "raster"; }
  // Throws llctrack::Error when no GL context can be made.
  void Score(const Observation& observation, const std::vector<BodyGeometry>& batch,
             std::vector<CostTerms>* costs) override;

  // Wall time spent so far in each stage of Score (seconds), for benchmarks.
  struct StageSeconds {
    double render_and_read_back = 0.0;  // RenderTiles
    double chamfer = 0.0;               // edges + distance field + chamfer, all tiles
                                        // (kShader: in render_and_read_back)
  };
  const StageSeconds& stage_seconds() const { return stage_seconds_; }

 private:
  struct Pass;
  struct Workspaces;
  void EnsureRenderer();
  void PreparePass(const Observation& observation, const std::vector<BodyGeometry>& batch,
                   size_t begin, size_t end, std::vector<CostTerms>* costs, Pass* pass) const;
  // Draws pass->requests into pass->atlas with `renderer` (on the thread that
  // owns it), or with `chamfer` into pass->sums; the seconds it took.
  double DrawPass(Renderer& renderer, internal::ShaderChamfer* chamfer,
                  const Observation& observation, Pass* pass) const;
  // DrawPass on this thread's renderer, timed.
  void RenderPass(const Observation& observation, Pass* pass);
  void ScorePass(const Observation& observation, const Pass& pass, std::vector<CostTerms>* costs);
  // The costs of pass's label tiles [begin, end) (read back, kCpu), each
  // into its hypothesis's slot of *costs, with this thread's workspace.
  void ScoreTiles(const Observation& observation, const Pass& pass, size_t begin, size_t end,
                  std::vector<CostTerms>* costs) const;
  // batch[begin, end) drawn by this thread's renderer, its CPU stages on the
  // pool alongside the drawing of the next pass.
  void ScoreRange(const Observation& observation, const std::vector<BodyGeometry>& batch,
                  size_t begin, size_t end, std::vector<CostTerms>* costs);
  // The whole batch drawn and scored by the drawing threads (this one and
  // the lanes), each taking the next pass of the batch when done with one
  // and scoring its tiles itself: used when the pool has no threads beside
  // the drawing threads, with kCpu.
  void DrawAndScoreShared(const Observation& observation, const std::vector<BodyGeometry>& batch,
                          std::vector<CostTerms>* costs);
  int RenderThreads() const;
  // Waits for lanes_[0, count) to finish their jobs; the first error, if any.
  std::exception_ptr WaitForLanes(size_t count);

  LikelihoodOptions options_;
  std::unique_ptr<internal::BatchParallelFor> parallel_;
  std::unique_ptr<Workspaces> workspaces_;  // per-thread chamfer scratch, kept across calls
  std::unique_ptr<GlContext> context_;
  std::unique_ptr<Renderer> renderer_;
  std::unique_ptr<internal::ShaderChamfer> chamfer_;          // kShader only
  std::vector<std::unique_ptr<internal::RenderLane>> lanes_;  // the other drawing threads
  std::thread::id render_thread_;
  std::uint64_t observation_id_ = 0;  // counts Score calls: each may bring another observation
  StageSeconds stage_seconds_;
  std::vector<Pass> thread_passes_;  // DrawAndScoreShared: each drawing thread's pass, reused
};

// Step 1: the hypothesis's region of interest in `camera`'s image, grown by
// margin_px and clipped to the image; empty when it misses the image. Parts
// reaching in front of near_mm make it the whole image.
cv::Rect HypothesisRegionOfInterest(const BodyGeometry& geometry, const Camera& camera,
                                    int margin_px, double near_mm);

}  // namespace llctrack
