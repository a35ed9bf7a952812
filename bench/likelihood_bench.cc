// Likelihood throughput: hypotheses per second for the raster and the
// analytic path, whole and per stage, at 160x120 and 320x240.
//
//   ./likelihood_bench --benchmark_counters_tabular=true
//
// "items_per_second" is hypotheses per second of wall time. The whole-path and
// render benchmarks measure the process's CPU time (all threads: the TBB pool
// and llvmpipe's rasterizer threads included), so on a shared, loaded machine
// "hyp_per_cpu_s" (hypotheses per CPU-second of this process) still says what
// the code costs: on an otherwise idle 2-core machine the wall-time rate is at
// most 2 x hyp_per_cpu_s. Whole-path benchmarks take
// (width, batch size, threads, render slices; 0 = the default); stage
// benchmarks take (width, batch size) or the width alone (per-tile CPU
// stages over 256 rendered tiles, one core).
// The scene is a walking person built from cylinders (no data files needed),
// 4.5 m from a 640x480 camera with a 50 degree field of view; the batch is
// random limb and pelvis perturbations of the observed pose. Figures for this
// project's machine are in docs/PERFORMANCE.md.
#include <benchmark/benchmark.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <Eigen/Geometry>
#include <ctime>
#include <map>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <random>
#include <tuple>

#include "likelihood_bench_scene.h"
#include "llctrack/likelihood/analytic_likelihood.h"
#include "llctrack/likelihood/chamfer.h"
#include "llctrack/likelihood/cylinder_outline.h"
#include "llctrack/likelihood/distance_transform.h"
#include "llctrack/likelihood/raster_likelihood.h"
#include "llctrack/render/gl.h"
#include "llctrack/render/gl_context.h"
#include "llctrack/render/renderer.h"
// The raster path's in-pipeline chamfer (internal to the likelihood module).
#include "../src/likelihood/shader_chamfer.h"
// The analytic path's former implementation, kept for the tests.
#include "../tests/likelihood/analytic_reference.h"

namespace llctrack {
namespace {

using bench::Batch;
using bench::BenchScene;
using bench::ProcessCpuSeconds;
using bench::SceneFor;
using bench::SetCpuRate;
using bench::WalkerBody;
using bench::WalkPose;

// Likelihoods live as long as the program: the raster one keeps its GL
// context, created on this (the benchmark) thread.
// render_threads 0: the default (2 drawing threads when threads >= 2).
// scoring: the raster path's LikelihoodOptions::raster_scoring.
Likelihood& CachedLikelihood(const std::string& name, int threads, int slices,
                             int render_threads = 0,
                             RasterScoring scoring = LikelihoodOptions().raster_scoring) {
  static std::map<std::tuple<std::string, int, int, int, RasterScoring>,
                  std::unique_ptr<Likelihood>>
      cache;
  auto& likelihood = cache[{name, threads, slices, render_threads, scoring}];
  if (!likelihood) {
    LikelihoodOptions options;
    options.num_threads = threads;
    options.render_threads = render_threads;
    options.raster_scoring = scoring;
    if (slices > 0) options.render_slices = slices;
    likelihood = MakeLikelihood(name, options);
  }
  return *likelihood;
}

void WholePath(benchmark::State& state, const std::string& name,
               RasterScoring scoring = LikelihoodOptions().raster_scoring) {
  const BenchScene& scene = SceneFor(static_cast<int>(state.range(0)));
  const std::vector<BodyGeometry> batch = Batch(scene, static_cast<int>(state.range(1)));
  const int slices = state.range(3);          // 0: the default
  const int render_threads = state.range(4);  // 0: the default
  Likelihood& likelihood =
      CachedLikelihood(name, static_cast<int>(state.range(2)), slices, render_threads, scoring);
  std::vector<CostTerms> costs;
  // Untimed first call: the raster path creates its GL context and llvmpipe
  // compiles its shaders then; the renderer also sizes its target.
  likelihood.Score(scene.observation, batch, &costs);
  const double cpu_start = ProcessCpuSeconds();
  for (auto _ : state) {
    likelihood.Score(scene.observation, batch, &costs);
    benchmark::DoNotOptimize(costs.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(batch.size()));
  SetCpuRate(state, batch.size(), cpu_start);
}

void BM_Raster(benchmark::State& state) { WholePath(state, "raster"); }
void BM_Analytic(benchmark::State& state) { WholePath(state, "analytic"); }

void WholePathArgs(benchmark::internal::Benchmark* b) {
  for (int width : {160, 320}) {
    for (int batch : {1, 64, 256, 1024}) {
      for (int threads : {1, 2}) b->Args({width, batch, threads, 0, 0});
    }
  }
  b->ArgNames({"width", "batch", "threads", "slices", "render_threads"})
      ->UseRealTime()
      ->MeasureProcessCPUTime()
      ->Unit(benchmark::kMillisecond);
}
BENCHMARK(BM_Raster)->Apply(WholePathArgs);
BENCHMARK(BM_Analytic)->Apply(WholePathArgs);

// The raster path's speed against the facets per cylinder (render_slices).
void BM_RasterSlices(benchmark::State& state) { WholePath(state, "raster"); }
BENCHMARK(BM_RasterSlices)
    ->ArgsProduct({{160, 320}, {1024}, {2}, {6, 8, 12, 24}, {0}})
    ->ArgNames({"width", "batch", "threads", "slices", "render_threads"})
    ->UseRealTime()
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond);

// One or two drawing threads (LikelihoodOptions::render_threads) at the
// MHT's batch sizes (a frame: one batch of 160 seeds, three of 80).
void BM_RasterDrawingThreads(benchmark::State& state) { WholePath(state, "raster"); }
BENCHMARK(BM_RasterDrawingThreads)
    ->ArgsProduct({{160}, {80, 160, 1024}, {2}, {0}, {1, 2}})
    ->ArgNames({"width", "batch", "threads", "slices", "render_threads"})
    ->UseRealTime()
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond);

// The raster path's two scoring modes (LikelihoodOptions::raster_scoring):
// the chamfer stages on the CPU after a read-back of the label tiles, or in
// the GL pipeline (a compute pass; 8 numbers per tile read back). Same costs.
// Args: (width, batch, threads, slices, render_threads, scoring: 0 cpu,
// 1 shader); run with --benchmark_enable_random_interleaving=true.
void BM_RasterScoring(benchmark::State& state) {
  const RasterScoring scoring = state.range(5) == 1 ? RasterScoring::kShader : RasterScoring::kCpu;
  WholePath(state, "raster", scoring);
  state.SetLabel(RasterScoringName(scoring));
}
BENCHMARK(BM_RasterScoring)
    ->ArgsProduct({{160, 320}, {256, 1024}, {2}, {0}, {0}, {0, 1}})
    ->ArgNames({"width", "batch", "threads", "slices", "render_threads", "scoring"})
    ->UseRealTime()
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond);

// ---- Side by side: the likelihood paths and a bodytrack-style term ---------

// A likelihood in the manner of PARSEC bodytrack's image measurements, the
// reference the analytic path is measured against: per cylinder, the axis end
// points projected and the radii scaled by focal length over depth (a
// trapezoid, no caps, no occlusion); the trapezoid's two long sides sampled
// every side_step_px against the observed edges' distance transform (one
// way: observed edges the model misses cost nothing), and a grid inside it,
// grid_step_px apart, against the silhouette. Cost: mean edge distance over
// T plus the fraction of grid points off the silhouette. Nearest-pixel
// look-ups, no allocation.
struct BodytrackStyleTerm {
  double side_step_px = 2.0;
  double grid_step_px = 3.0;

  double Cost(const Observation& observation, const BodyGeometry& body) const {
    const Camera& camera = observation.camera;
    const double fx = camera.K(0, 0), fy = camera.K(1, 1);
    const double cx = camera.K(0, 2), cy = camera.K(1, 2);
    const int width = observation.width(), height = observation.height();
    const cv::Mat& distance = observation.edge_distance;
    const cv::Mat& silhouette = observation.silhouette;
    double edge_sum = 0.0;
    int edge_count = 0, grid_count = 0, grid_off = 0;
    auto pixel = [&](const Eigen::Vector2d& p, int* x, int* y) {
      *x = static_cast<int>(std::floor(p.x() + 0.5));
      *y = static_cast<int>(std::floor(p.y() + 0.5));
      return *x >= 0 && *y >= 0 && *x < width && *y < height;
    };
    for (const TaperedCylinder& part : body.parts) {
      const Eigen::Vector3d c0 = camera.R * part.start_mm + camera.t;
      const Eigen::Vector3d c1 = camera.R * part.end_mm + camera.t;
      if (c0.z() < kMinDepthMm || c1.z() < kMinDepthMm) continue;
      const Eigen::Vector2d p0(fx * c0.x() / c0.z() + cx, fy * c0.y() / c0.z() + cy);
      const Eigen::Vector2d p1(fx * c1.x() / c1.z() + cx, fy * c1.y() / c1.z() + cy);
      const double r0 = fx * part.start_radius_mm / c0.z();
      const double r1 = fx * part.end_radius_mm / c1.z();
      const Eigen::Vector2d axis = p1 - p0;
      const double length = axis.norm();
      if (length < 1e-9) continue;
      const Eigen::Vector2d normal(-axis.y() / length, axis.x() / length);
      const int steps = std::max(1, static_cast<int>(length / side_step_px));
      for (int s = 0; s <= steps; ++s) {
        const double t = static_cast<double>(s) / steps;
        const Eigen::Vector2d centre = p0 + t * axis;
        const double r = r0 + t * (r1 - r0);
        for (double side : {-1.0, 1.0}) {
          int x, y;
          if (!pixel(centre + side * r * normal, &x, &y)) continue;
          edge_sum += distance.at<float>(y, x);
          ++edge_count;
        }
      }
      const int along = std::max(1, static_cast<int>(length / grid_step_px));
      const int across = std::max(1, static_cast<int>(2.0 * std::max(r0, r1) / grid_step_px));
      for (int s = 0; s <= along; ++s) {
        const double t = static_cast<double>(s) / along;
        const Eigen::Vector2d centre = p0 + t * axis;
        const double r = r0 + t * (r1 - r0);
        for (int k = 0; k <= across; ++k) {
          const double v = -1.0 + 2.0 * k / across;
          int x, y;
          ++grid_count;
          if (!pixel(centre + v * r * normal, &x, &y) || silhouette.at<uchar>(y, x) == 0)
            ++grid_off;
        }
      }
    }
    const double edge = edge_count > 0 ? edge_sum / (edge_count * observation.truncation_px) : 1.0;
    return edge + (grid_count > 0 ? static_cast<double>(grid_off) / grid_count : 1.0);
  }
};

// Single-camera evaluations per second, one variant per run, so that one
// bench run with --benchmark_repetitions and
// --benchmark_enable_random_interleaving=true measures the variants
// interleaved (on a shared machine the load then falls on all alike).
// Args: (width, batch, threads, variant): 0 analytic, 1 bodytrack-style,
// 2 raster, 3 analytic with sparse samples (sample_spacing_px 3, 8 per cap
// circle: other costs than the default's, to show the trade-off), 4 the
// analytic path's reference implementation (tests/likelihood/
// analytic_reference.h, the code the fast path replaced; same costs),
// 5 raster with raster_scoring kShader (the chamfer in the GL pipeline; the
// costs of variant 2), 6 analytic with analytic_model kFast (projected
// trapezoids; other costs than variant 0's).
void BM_SideBySide(benchmark::State& state) {
  const BenchScene& scene = SceneFor(static_cast<int>(state.range(0)));
  const std::vector<BodyGeometry> batch = Batch(scene, static_cast<int>(state.range(1)));
  const int threads = static_cast<int>(state.range(2));
  const int variant = static_cast<int>(state.range(3));
  std::vector<CostTerms> costs;
  std::vector<double> reference(batch.size());
  tbb::task_arena arena(threads);
  const BodytrackStyleTerm bodytrack;
  auto run = [&] {
    if (variant == 1 || variant == 4) {
      arena.execute([&] {
        tbb::parallel_for(tbb::blocked_range<size_t>(0, batch.size(), 4), [&](const auto& r) {
          for (size_t i = r.begin(); i != r.end(); ++i) {
            reference[i] = variant == 1 ? bodytrack.Cost(scene.observation, batch[i])
                                        : reference::ScoreAnalytic(scene.observation, batch[i],
                                                                   LikelihoodOptions())
                                              .total;
          }
        });
      });
    } else if (variant == 3 || variant == 6) {
      static std::map<std::pair<int, int>, std::unique_ptr<Likelihood>> other;
      auto& likelihood = other[{variant, threads}];
      if (!likelihood) {
        LikelihoodOptions options;
        options.num_threads = threads;
        if (variant == 3) {
          options.sample_spacing_px = 3.0;
          options.cap_circle_samples = 8;
        } else {
          options.analytic_model = AnalyticModel::kFast;
        }
        likelihood = MakeLikelihood("analytic", options);
      }
      likelihood->Score(scene.observation, batch, &costs);
    } else if (variant == 5) {
      CachedLikelihood("raster", threads, 0, 0, RasterScoring::kShader)
          .Score(scene.observation, batch, &costs);
    } else {
      CachedLikelihood(variant == 0 ? "analytic" : "raster", threads, 0, 0, RasterScoring::kCpu)
          .Score(scene.observation, batch, &costs);
    }
  };
  run();  // untimed: GL context, shaders, buffers
  const double cpu_start = ProcessCpuSeconds();
  for (auto _ : state) {
    run();
    benchmark::DoNotOptimize(costs.data());
    benchmark::DoNotOptimize(reference.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(batch.size()));
  SetCpuRate(state, batch.size(), cpu_start);
  const char* labels[] = {"analytic",        "bodytrack-style",    "raster",
                          "analytic-sparse", "analytic-reference", "raster-shader",
                          "analytic-fast"};
  state.SetLabel(labels[variant]);
}
BENCHMARK(BM_SideBySide)
    ->ArgsProduct({{160, 320}, {256}, {1, 2}, {0, 1, 2, 3, 4, 5, 6}})
    ->ArgNames({"width", "batch", "threads", "variant"})
    ->UseRealTime()
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond);

// ---- Stages of the raster path ---------------------------------------------

struct RenderFixture {
  std::unique_ptr<GlContext> context;
  std::unique_ptr<Renderer> renderer;
  static RenderFixture& Get() {
    static RenderFixture fixture;
    if (!fixture.context) {
      fixture.context = std::make_unique<GlContext>();
      // The facets the raster likelihood draws with, so the stages add up to
      // BM_Raster (the renderer's own default is finer).
      RenderOptions options;
      options.slices = LikelihoodOptions().render_slices;
      fixture.renderer = std::make_unique<Renderer>(*fixture.context, options);
    }
    fixture.context->MakeCurrent();
    return fixture;
  }
};

std::vector<TileRequest> Requests(const BenchScene& scene, int size) {
  std::vector<TileRequest> requests;
  for (int i = 0; i < size; ++i) {
    const cv::Rect roi =
        HypothesisRegionOfInterest(scene.hypotheses[i], scene.observation.camera, 2, 50.0);
    requests.push_back(TileRequest{scene.hypotheses[i], scene.observation.camera, roi});
  }
  return requests;
}

// Render + read-back of the atlas (one RenderTiles call).
void BM_StageRenderAndReadBack(benchmark::State& state) {
  const BenchScene& scene = SceneFor(static_cast<int>(state.range(0)));
  const std::vector<TileRequest> requests = Requests(scene, static_cast<int>(state.range(1)));
  Renderer& renderer = *RenderFixture::Get().renderer;
  renderer.RenderTiles(requests);  // untimed: target sizing, shader compilation
  const double cpu_start = ProcessCpuSeconds();
  for (auto _ : state) {
    const TileAtlas atlas = renderer.RenderTiles(requests);
    benchmark::DoNotOptimize(atlas.labels.data);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(requests.size()));
  SetCpuRate(state, requests.size(), cpu_start);
}

// The drawing alone (Renderer::DrawTiles, no read-back; glFinish so the draw
// is done), and the drawing followed by the in-pipeline chamfer pass
// (raster_scoring kShader's GL work: compute pass and 8 numbers per tile).
void BM_StageDraw(benchmark::State& state) {
  const BenchScene& scene = SceneFor(static_cast<int>(state.range(0)));
  const std::vector<TileRequest> requests = Requests(scene, static_cast<int>(state.range(1)));
  Renderer& renderer = *RenderFixture::Get().renderer;
  const auto draw = [&] { renderer.DrawTiles(requests, [](const LabelLayers&) { glFinish(); }); };
  draw();  // untimed: target sizing, shader compilation
  const double cpu_start = ProcessCpuSeconds();
  for (auto _ : state) draw();
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(requests.size()));
  SetCpuRate(state, requests.size(), cpu_start);
}

void BM_StageDrawAndShaderChamfer(benchmark::State& state) {
  const BenchScene& scene = SceneFor(static_cast<int>(state.range(0)));
  const std::vector<TileRequest> requests = Requests(scene, static_cast<int>(state.range(1)));
  RenderFixture& fixture = RenderFixture::Get();
  static std::unique_ptr<internal::ShaderChamfer> chamfer;
  if (!chamfer) chamfer = std::make_unique<internal::ShaderChamfer>(*fixture.context);
  chamfer->SetObservation(scene.observation, static_cast<std::uint64_t>(state.range(0)));
  std::vector<internal::TileSums> sums;
  const auto score = [&] {
    sums.clear();
    fixture.renderer->DrawTiles(requests, [&](const LabelLayers& layers) {
      chamfer->Score(layers, requests, /*with_silhouette=*/false, &sums);
    });
  };
  score();  // untimed: target sizing, shader compilation
  const double cpu_start = ProcessCpuSeconds();
  for (auto _ : state) {
    score();
    benchmark::DoNotOptimize(sums.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(requests.size()));
  SetCpuRate(state, requests.size(), cpu_start);
}

// Read-back alone: glReadPixels of an 8-bit single-channel target holding
// as many pixels as the batch's atlas (laid out 1024 pixels wide).
void BM_StageReadBack(benchmark::State& state) {
  const BenchScene& scene = SceneFor(static_cast<int>(state.range(0)));
  const std::vector<TileRequest> requests = Requests(scene, static_cast<int>(state.range(1)));
  RenderFixture::Get();
  int max_width = 1, max_height = 1;
  for (const TileRequest& r : requests) {
    max_width = std::max(max_width, r.roi.width);
    max_height = std::max(max_height, r.roi.height);
  }
  const int64_t pixels = int64_t{max_width} * max_height * static_cast<int64_t>(requests.size());
  const int width = static_cast<int>(std::min<int64_t>(pixels, 1024));
  Framebuffer target(width, static_cast<int>((pixels + width - 1) / width),
                     Framebuffer::Color::kR8ui);
  target.Bind();
  const GLuint zero[4] = {0, 0, 0, 0};
  glClearBufferuiv(GL_COLOR, 0, zero);
  for (auto _ : state) {
    const cv::Mat read = target.ReadColor();
    benchmark::DoNotOptimize(read.data);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(requests.size()));
}

struct TileSet {
  TileAtlas atlas;
  std::vector<TileRequest> requests;
};
const TileSet& TilesFor(int width) {
  static std::map<int, std::unique_ptr<TileSet>> sets;
  auto& set = sets[width];
  if (!set) {
    set = std::make_unique<TileSet>();
    set->requests = Requests(SceneFor(width), 256);
    set->atlas = RenderFixture::Get().renderer->RenderTiles(set->requests);
  }
  return *set;
}

// Per-tile CPU stages, one core, over 256 rendered tiles.
template <typename Stage>
void TileStage(benchmark::State& state, Stage stage) {
  const int width = static_cast<int>(state.range(0));
  const TileSet& tiles = TilesFor(width);
  const Observation& observation = SceneFor(width).observation;
  TileChamferWorkspace workspace;
  for (auto _ : state) {
    for (size_t i = 0; i < tiles.requests.size(); ++i) {
      stage(observation, tiles.atlas.Tile(static_cast<int>(i)), tiles.requests[i].roi.tl(),
            &workspace);
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(tiles.requests.size()));
}

void BM_StageEdges(benchmark::State& state) {
  TileStage(state, [](const Observation& obs, const cv::Mat& tile, cv::Point origin,
                      TileChamferWorkspace* ws) {
    ExtractTileEdges(tile, origin, cv::Size(obs.width(), obs.height()), &ws->edges,
                     &ws->edge_points);
  });
}

// The model-side distance transform, three ways (after the edges, not timed
// separately here: the edge stage runs first in each).
void BM_StageDistanceColumnField(benchmark::State& state) {
  TileStage(state, [](const Observation& obs, const cv::Mat& tile, cv::Point origin,
                      TileChamferWorkspace* ws) {
    ExtractTileEdges(tile, origin, cv::Size(obs.width(), obs.height()), &ws->edges,
                     &ws->edge_points);
    ws->model_edge_distance.Build(ws->edges, origin, obs.truncation_px);
  });
}

void BM_StageDistanceFullEdt(benchmark::State& state) {
  cv::Mat distance;
  TileStage(state, [&](const Observation& obs, const cv::Mat& tile, cv::Point origin,
                       TileChamferWorkspace* ws) {
    ExtractTileEdges(tile, origin, cv::Size(obs.width(), obs.height()), &ws->edges,
                     &ws->edge_points);
    TruncatedDistanceTransform(ws->edges, static_cast<float>(obs.truncation_px), &distance);
  });
}

void BM_StageDistanceOpenCv(benchmark::State& state) {
  cv::Mat distance, inverted;
  TileStage(state, [&](const Observation& obs, const cv::Mat& tile, cv::Point origin,
                       TileChamferWorkspace* ws) {
    ExtractTileEdges(tile, origin, cv::Size(obs.width(), obs.height()), &ws->edges,
                     &ws->edge_points);
    cv::bitwise_not(ws->edges, inverted);
    cv::distanceTransform(inverted, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  });
}

// The two chamfer terms, given edges and the model-side field.
void BM_StageChamfer(benchmark::State& state) {
  const int width = static_cast<int>(state.range(0));
  const TileSet& tiles = TilesFor(width);
  const Observation& observation = SceneFor(width).observation;
  std::vector<TileChamferWorkspace> prepared(tiles.requests.size());
  for (size_t i = 0; i < tiles.requests.size(); ++i) {
    ExtractTileEdges(tiles.atlas.Tile(static_cast<int>(i)), tiles.requests[i].roi.tl(),
                     cv::Size(observation.width(), observation.height()), &prepared[i].edges,
                     &prepared[i].edge_points);
    prepared[i].model_edge_distance.Build(prepared[i].edges, tiles.requests[i].roi.tl(),
                                          observation.truncation_px);
  }
  for (auto _ : state) {
    for (const TileChamferWorkspace& ws : prepared) {
      benchmark::DoNotOptimize(ModelToObservation(observation, ws.edge_points) +
                               ObservationToModel(observation, ws.model_edge_distance));
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(prepared.size()));
}

void StageArgs(benchmark::internal::Benchmark* b) {
  for (int width : {160, 320}) {
    for (int batch : {1, 64, 256, 1024}) b->Args({width, batch});
  }
  b->ArgNames({"width", "batch"})
      ->UseRealTime()
      ->MeasureProcessCPUTime()
      ->Unit(benchmark::kMicrosecond);
}
void TileStageArgs(benchmark::internal::Benchmark* b) {
  b->Arg(160)->Arg(320)->ArgName("width")->Unit(benchmark::kMicrosecond);
}
BENCHMARK(BM_StageRenderAndReadBack)->Apply(StageArgs);
BENCHMARK(BM_StageReadBack)->Apply(StageArgs);
BENCHMARK(BM_StageDraw)->Apply(StageArgs);
BENCHMARK(BM_StageDrawAndShaderChamfer)->Apply(StageArgs);
BENCHMARK(BM_StageEdges)->Apply(TileStageArgs);
BENCHMARK(BM_StageDistanceColumnField)->Apply(TileStageArgs);
BENCHMARK(BM_StageDistanceFullEdt)->Apply(TileStageArgs);
BENCHMARK(BM_StageDistanceOpenCv)->Apply(TileStageArgs);
BENCHMARK(BM_StageChamfer)->Apply(TileStageArgs);

// Once per frame: observation from a 640x480 silhouette.
void BM_Observation(benchmark::State& state) {
  const int width = static_cast<int>(state.range(0));
  const Camera camera =
      LookAtCamera(Eigen::Vector3d(3200, 1300, 3200), Eigen::Vector3d(0, 900, 0), 640, 480, 50.0);
  cv::Mat silhouette(480, 640, CV_8UC1, cv::Scalar(0));
  cv::ellipse(silhouette, cv::RotatedRect({320, 240}, {90, 330}, 5), cv::Scalar(255), cv::FILLED);
  ObservationOptions options;
  options.width = width;
  options.height = width * 3 / 4;
  for (auto _ : state) benchmark::DoNotOptimize(MakeObservation(silhouette, camera, options));
}
BENCHMARK(BM_Observation)->Arg(160)->Arg(320)->ArgName("width")->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace llctrack

// llvmpipe rasterises on the drawing threads, as in `llctrack track`
// (render/gl_context.h); LP_NUM_THREADS in the environment overrides it.
int main(int argc, char** argv) {
  llctrack::PreferRasterizingOnDrawingThreads();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
