#include "llctrack/likelihood/raster_likelihood.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>

#include "likelihood/parallel_for.h"
#include "likelihood/render_lane.h"
#include "likelihood/shader_chamfer.h"
#include "llctrack/likelihood/chamfer.h"
#include "llctrack/render/gl_context.h"
#include "llctrack/render/renderer.h"
#include "llctrack/util/error.h"

namespace llctrack {

struct RasterLikelihood::Workspaces : tbb::enumerable_thread_specific<TileChamferWorkspace> {};

namespace {

constexpr int kRoiMarginPx = 2;
constexpr size_t kMinTilesPerPass = 16;

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Exact image extent along one axis of a sphere (camera-frame centre c,
// radius r, fully in front): the tangent planes through the camera's other
// axis, a = x or y. Returns the [low, high] normalised coordinate a/z.
void SphereExtent(double a, double z, double r, double* low, double* high) {
  const double denominator = z * z - r * r;
  const double root = r * std::sqrt(std::max(0.0, a * a + z * z - r * r));
  *low = (a * z - root) / denominator;
  *high = (a * z + root) / denominator;
}

// Bounding box (pinhole pixels) of the spheres of the cylinders' caps, which
// contain the cylinders; false when a sphere reaches in front of near_mm.
bool SphereBounds(const BodyGeometry& geometry, const Camera& camera, double near_mm,
                  cv::Rect2d* bounds) {
  double u_min = INFINITY, u_max = -INFINITY, v_min = INFINITY, v_max = -INFINITY;
  const double fx = camera.K(0, 0), fy = camera.K(1, 1), cx = camera.K(0, 2), cy = camera.K(1, 2);
  for (const TaperedCylinder& part : geometry.parts) {
    for (int end = 0; end < 2; ++end) {
      const Eigen::Vector3d c = camera.R * (end == 0 ? part.start_mm : part.end_mm) + camera.t;
      const double r = std::max(0.0, end == 0 ? part.start_radius_mm : part.end_radius_mm);
      if (!(c.z() - r >= near_mm)) return false;
      double low, high;
      SphereExtent(c.x(), c.z(), r, &low, &high);
      u_min = std::min(u_min, fx * low + cx);
      u_max = std::max(u_max, fx * high + cx);
      SphereExtent(c.y(), c.z(), r, &low, &high);
      v_min = std::min(v_min, fy * low + cy);
      v_max = std::max(v_max, fy * high + cy);
    }
  }
  *bounds = cv::Rect2d(u_min, v_min, u_max - u_min, v_max - v_min);
  return true;
}

}  // namespace

cv::Rect HypothesisRegionOfInterest(const BodyGeometry& geometry, const Camera& camera,
                                    int margin_px, double near_mm) {
  const cv::Rect image(0, 0, camera.width, camera.height);
  if (geometry.parts.empty()) return cv::Rect();
  cv::Rect2d bounds;
  // A skewed K breaks the per-axis extents; such a camera gets the whole image.
  if (camera.K(0, 1) != 0.0 || !SphereBounds(geometry, camera, near_mm, &bounds)) return image;
  if (!(std::isfinite(bounds.x) && std::isfinite(bounds.y) && std::isfinite(bounds.width) &&
        std::isfinite(bounds.height))) {
    return image;
  }
  // Clamp in floating point first: a far-off hypothesis must not overflow int.
  const double x0 = std::clamp(std::floor(bounds.x) - margin_px, -1.0, image.width + 1.0);
  const double y0 = std::clamp(std::floor(bounds.y) - margin_px, -1.0, image.height + 1.0);
  const double x1 =
      std::clamp(std::ceil(bounds.x + bounds.width) + margin_px + 1, -1.0, image.width + 1.0);
  const double y1 =
      std::clamp(std::ceil(bounds.y + bounds.height) + margin_px + 1, -1.0, image.height + 1.0);
  return cv::Rect(cv::Point(int(x0), int(y0)), cv::Point(int(x1), int(y1))) & image;
}

RasterLikelihood::RasterLikelihood(const LikelihoodOptions& options) : options_(options) {
  std::string error;
  if (!options.Check(&error)) throw Error("likelihood options: " + error);
  parallel_ = std::make_unique<internal::BatchParallelFor>(options.num_threads);
  workspaces_ = std::make_unique<Workspaces>();
}

RasterLikelihood::~RasterLikelihood() {
  lanes_.clear();    // each ends its thread and its own context
  chamfer_.reset();  // GL objects before their context
  renderer_.reset();
  context_.reset();
}

int RasterLikelihood::RenderThreads() const {
  if (options_.render_threads > 0) return options_.render_threads;
  // A process-wide TBB limit (llctrack track --threads) counts too.
  const size_t allowed =
      tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism);
  return parallel_->num_threads() >= 2 && allowed >= 2 ? 2 : 1;
}

void RasterLikelihood::EnsureRenderer() {
  if (!context_) {
    // Made in locals and kept only when all succeed, so that a failure (no
    // compute shaders, no second context) fails every call, not just the first.
    auto context = std::make_unique<GlContext>();
    RenderOptions render_options;
    render_options.slices = options_.render_slices;
    auto renderer = std::make_unique<Renderer>(*context, render_options);
    const bool shader = options_.raster_scoring == RasterScoring::kShader;
    std::unique_ptr<internal::ShaderChamfer> chamfer;
    if (shader) chamfer = std::make_unique<internal::ShaderChamfer>(*context);
    std::vector<std::unique_ptr<internal::RenderLane>> lanes;
    for (int i = 1; i < RenderThreads(); ++i)
      lanes.push_back(std::make_unique<internal::RenderLane>(render_options, shader));
    context_ = std::move(context);
    renderer_ = std::move(renderer);
    chamfer_ = std::move(chamfer);
    lanes_ = std::move(lanes);
    render_thread_ = std::this_thread::get_id();
  }
  LLCTRACK_CHECK(render_thread_ == std::this_thread::get_id())
      << "RasterLikelihood::Score called from another thread than its first call; use one "
         "RasterLikelihood per thread";
  if (!context_->IsCurrent()) context_->MakeCurrent();
}

// The tiles of one GL pass: which hypotheses, where, and their atlas.
struct RasterLikelihood::Pass {
  std::vector<TileRequest> requests;
  std::vector<size_t> hypothesis;        // batch index of each request
  TileAtlas atlas;                       // kCpu: the label tiles
  std::vector<internal::TileSums> sums;  // kShader: their chamfer sums
};

// Regions of interest and render requests for batch[begin, end); a
// hypothesis wholly outside the image gets its costs here (no model edge:
// the empty-set rule of likelihood.h).
void RasterLikelihood::PreparePass(const Observation& observation,
                                   const std::vector<BodyGeometry>& batch, size_t begin, size_t end,
                                   std::vector<CostTerms>* costs, Pass* pass) const {
  pass->requests.clear();
  pass->hypothesis.clear();
  const double near_mm = renderer_->options().near_mm;
  for (size_t i = begin; i < end; ++i) {
    const cv::Rect roi =
        HypothesisRegionOfInterest(batch[i], observation.camera, kRoiMarginPx, near_mm);
    if (roi.empty()) {
      CostTerms& terms = (*costs)[i];
      terms.model_to_obs = observation.truncation_px;
      terms.obs_to_model = observation.truncation_px;
      terms.silhouette =
          options_.silhouette_weight > 0.0 && observation.silhouette_area_px > 0 ? 1.0 : 0.0;
      terms.total = TotalCost(terms, options_);
      continue;
    }
    pass->requests.push_back(TileRequest{batch[i], observation.camera, roi});
    pass->hypothesis.push_back(i);
  }
}

double RasterLikelihood::DrawPass(Renderer& renderer, internal::ShaderChamfer* chamfer,
                                  const Observation& observation, Pass* pass) const {
  if (pass->requests.empty()) return 0.0;
  const auto start = std::chrono::steady_clock::now();
  if (chamfer == nullptr) {
    renderer.RenderTiles(pass->requests, &pass->atlas);
  } else {
    chamfer->SetObservation(observation, observation_id_);
    pass->sums.clear();
    const bool with_silhouette = options_.silhouette_weight > 0.0;
    renderer.DrawTiles(pass->requests, [&](const LabelLayers& layers) {
      chamfer->Score(layers, pass->requests, with_silhouette, &pass->sums);
    });
  }
  return SecondsSince(start);
}

void RasterLikelihood::RenderPass(const Observation& observation, Pass* pass) {
  stage_seconds_.render_and_read_back += DrawPass(*renderer_, chamfer_.get(), observation, pass);
}

void RasterLikelihood::ScoreTiles(const Observation& observation, const Pass& pass, size_t begin,
                                  size_t end, std::vector<CostTerms>* costs) const {
  TileChamferWorkspace& workspace = workspaces_->local();
  for (size_t r = begin; r < end; ++r) {
    (*costs)[pass.hypothesis[r]] = ScoreMaskTile(observation, pass.atlas.Tile(static_cast<int>(r)),
                                                 pass.requests[r].roi.tl(), options_, &workspace);
  }
}

void RasterLikelihood::ScorePass(const Observation& observation, const Pass& pass,
                                 std::vector<CostTerms>* costs) {
  if (chamfer_) {
    for (size_t r = 0; r < pass.requests.size(); ++r) {
      (*costs)[pass.hypothesis[r]] =
          internal::ShaderChamfer::Costs(pass.sums[r], observation, options_);
    }
    return;
  }
  const auto start = std::chrono::steady_clock::now();
  parallel_->Run(pass.requests.size(), /*grain=*/4, [&](size_t begin, size_t end) {
    ScoreTiles(observation, pass, begin, end, costs);
  });
  stage_seconds_.chamfer += SecondsSince(start);
}

void RasterLikelihood::ScoreRange(const Observation& observation,
                                  const std::vector<BodyGeometry>& batch, size_t begin, size_t end,
                                  std::vector<CostTerms>* costs) {
  // About 4 passes (>= kMinTilesPerPass tiles each), so that the CPU stages
  // of pass k run on the pool while this thread draws pass k + 1.
  // With the chamfer in the GL context there is nothing to overlap.
  const size_t max_tiles = static_cast<size_t>(options_.max_tiles_per_pass);
  const size_t pass_size =
      chamfer_ ? max_tiles : std::clamp<size_t>((end - begin + 3) / 4, kMinTilesPerPass, max_tiles);
  Pass passes[2];
  PreparePass(observation, batch, begin, std::min(end, begin + pass_size), costs, &passes[0]);
  RenderPass(observation, &passes[0]);
  int current = 0;
  for (size_t next_begin = begin + pass_size; next_begin < end; next_begin += pass_size) {
    Pass& drawn = passes[current];
    Pass& next = passes[1 - current];
    parallel_->RunAlongside([&] { ScorePass(observation, drawn, costs); },
                            [&] {
                              PreparePass(observation, batch, next_begin,
                                          std::min(end, next_begin + pass_size), costs, &next);
                              RenderPass(observation, &next);
                            });
    current = 1 - current;
  }
  ScorePass(observation, passes[current], costs);
}

void RasterLikelihood::DrawAndScoreShared(const Observation& observation,
                                          const std::vector<BodyGeometry>& batch,
                                          std::vector<CostTerms>* costs) {
  // About 4 passes per drawing thread, so that the threads finish close
  // together; each thread takes the next pass when it is done with one.
  const size_t threads = lanes_.size() + 1;
  const size_t max_tiles = static_cast<size_t>(options_.max_tiles_per_pass);
  const size_t pass_size = std::clamp<size_t>((batch.size() + 4 * threads - 1) / (4 * threads),
                                              kMinTilesPerPass, max_tiles);
  std::atomic<size_t> next{0};
  // Runs on each drawing thread with its own renderer; the seconds drawing
  // and scoring took. Every hypothesis is scored by one thread into its own
  // slot of *costs.
  thread_passes_.resize(threads);
  auto work = [&](Renderer& renderer, Pass& pass, StageSeconds* seconds) {
    for (size_t begin = next.fetch_add(pass_size); begin < batch.size();
         begin = next.fetch_add(pass_size)) {
      PreparePass(observation, batch, begin, std::min(batch.size(), begin + pass_size), costs,
                  &pass);
      seconds->render_and_read_back += DrawPass(renderer, nullptr, observation, &pass);
      const auto start = std::chrono::steady_clock::now();
      ScoreTiles(observation, pass, 0, pass.requests.size(), costs);
      seconds->chamfer += SecondsSince(start);
    }
  };
  std::vector<StageSeconds> lane_seconds(lanes_.size());
  size_t started = 0;
  try {
    for (size_t l = 0; l < lanes_.size(); ++l) {
      lanes_[l]->Start(
          [&work, pass = &thread_passes_[l + 1], seconds = &lane_seconds[l]](
              Renderer& renderer, internal::ShaderChamfer*) { work(renderer, *pass, seconds); });
      ++started;
    }
    work(*renderer_, thread_passes_[0], &stage_seconds_);
  } catch (...) {
    next = batch.size();  // the lanes take no further pass
    WaitForLanes(started);
    throw;
  }
  const std::exception_ptr error = WaitForLanes(lanes_.size());
  for (const StageSeconds& seconds : lane_seconds) {
    stage_seconds_.render_and_read_back += seconds.render_and_read_back;
    stage_seconds_.chamfer += seconds.chamfer;
  }
  if (error) std::rethrow_exception(error);
}

void RasterLikelihood::Score(const Observation& observation, const std::vector<BodyGeometry>& batch,
                             std::vector<CostTerms>* costs) {
  EnsureRenderer();
  ++observation_id_;
  costs->assign(batch.size(), CostTerms());
  if (batch.empty()) return;
  // Each drawing thread scores its own tiles when the pool has no thread to
  // spare beside them (kCpu): a pool worker would only share their cores.
  if (!chamfer_ && !lanes_.empty() &&
      static_cast<size_t>(parallel_->num_threads()) <= lanes_.size() + 1 &&
      batch.size() >= (lanes_.size() + 1) * kMinTilesPerPass) {
    DrawAndScoreShared(observation, batch, costs);
    return;
  }
  // Contiguous shares, one per drawing thread; a batch too small to give
  // every thread a pass's worth stays on this one.
  const size_t threads = lanes_.size() + 1;
  if (threads == 1 || batch.size() < threads * kMinTilesPerPass) {
    ScoreRange(observation, batch, 0, batch.size(), costs);
    return;
  }
  const size_t share = (batch.size() + threads - 1) / threads;
  const size_t max_tiles = static_cast<size_t>(options_.max_tiles_per_pass);
  std::vector<std::vector<Pass>> lane_passes(lanes_.size());
  std::vector<double> lane_seconds(lanes_.size(), 0.0);
  size_t started = 0;
  try {
    for (size_t l = 0; l < lanes_.size(); ++l) {
      const size_t begin = std::min(batch.size(), (l + 1) * share);
      const size_t end = std::min(batch.size(), begin + share);
      for (size_t b = begin; b < end; b += max_tiles) {
        lane_passes[l].emplace_back();
        PreparePass(observation, batch, b, std::min(end, b + max_tiles), costs,
                    &lane_passes[l].back());
      }
      lanes_[l]->Start([this, &observation, passes = &lane_passes[l], seconds = &lane_seconds[l]](
                           Renderer& renderer, internal::ShaderChamfer* chamfer) {
        for (Pass& pass : *passes) *seconds += DrawPass(renderer, chamfer, observation, &pass);
      });
      ++started;
    }
    ScoreRange(observation, batch, 0, std::min(batch.size(), share), costs);
  } catch (...) {
    WaitForLanes(started);  // they draw into lane_passes: let them finish before it goes
    throw;
  }
  if (std::exception_ptr error = WaitForLanes(lanes_.size())) std::rethrow_exception(error);
  for (size_t l = 0; l < lanes_.size(); ++l) {
    stage_seconds_.render_and_read_back += lane_seconds[l];
    for (const Pass& pass : lane_passes[l]) ScorePass(observation, pass, costs);
  }
}

std::exception_ptr RasterLikelihood::WaitForLanes(size_t count) {
  std::exception_ptr first;
  for (size_t l = 0; l < count; ++l) {
    try {
      lanes_[l]->Wait();
    } catch (...) {
      if (!first) first = std::current_exception();
    }
  }
  return first;
}

}  // namespace llctrack
