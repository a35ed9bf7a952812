// Render + read-back time of the batched atlas path (Renderer::RenderTiles)
// for batches of posed bodies, at the likelihood resolutions.
//   render_bench --benchmark_filter=RenderTiles
// Arguments: tiles per batch, tile width, tile height. items_per_second is
// tiles per second of wall time; ms_per_tile likewise. Set LP_NUM_THREADS to
// fix llvmpipe's rasteriser thread count (default: one per core).
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <random>

#include "llctrack/render/renderer.h"

namespace llctrack {
namespace {

// A 12-part body standing at `pelvis` with randomly swung limbs.
BodyGeometry RandomBody(std::mt19937_64& rng, const Eigen::Vector3d& pelvis) {
  std::uniform_real_distribution<double> swing(-0.7, 0.7);
  auto limb = [&](double length) -> Eigen::Vector3d {
    return Eigen::AngleAxisd(swing(rng), Eigen::Vector3d::UnitX()) *
           Eigen::Vector3d(0.0, -length, 0.0);
  };
  BodyGeometry body;
  const Eigen::Vector3d neck = pelvis + Eigen::Vector3d(0, 520, 0);
  body.parts.push_back(TaperedCylinder::Between(BodyPart::kTorso, pelvis, neck, 140, 160));
  body.parts.push_back(TaperedCylinder::Between(BodyPart::kHead, neck + Eigen::Vector3d(0, 40, 0),
                                                neck + Eigen::Vector3d(0, 260, 0), 85, 80));
  for (int side = 0; side < 2; ++side) {
    const double x = side == 0 ? 1.0 : -1.0;
    const Eigen::Vector3d shoulder = pelvis + Eigen::Vector3d(x * 200, 480, 0);
    const Eigen::Vector3d elbow = shoulder + limb(290), wrist = elbow + limb(260);
    const Eigen::Vector3d hip = pelvis + Eigen::Vector3d(x * 95, -20, 0);
    const Eigen::Vector3d knee = hip + limb(420), ankle = knee + limb(410);
    const int offset = side == 0 ? 0 : 2;
    body.parts.push_back(
        TaperedCylinder::Between(static_cast<BodyPart>(2 + offset), shoulder, elbow, 50, 42));
    body.parts.push_back(
        TaperedCylinder::Between(static_cast<BodyPart>(3 + offset), elbow, wrist, 40, 30));
    body.parts.push_back(
        TaperedCylinder::Between(static_cast<BodyPart>(6 + offset), hip, knee, 80, 55));
    body.parts.push_back(
        TaperedCylinder::Between(static_cast<BodyPart>(7 + offset), knee, ankle, 52, 38));
    body.parts.push_back(
        TaperedCylinder::Between(side == 0 ? BodyPart::kLeftFoot : BodyPart::kRightFoot, ankle,
                                 ankle + Eigen::Vector3d(0, -40, 190), 35, 30));
  }
  return body;
}

void BM_RenderTiles(benchmark::State& state) {
  const int tiles = static_cast<int>(state.range(0));
  const int width = static_cast<int>(state.range(1));
  const int height = static_cast<int>(state.range(2));
  GlContext context;
  Renderer renderer(context);
  const Camera camera =
      LookAtCamera(Eigen::Vector3d(0, 1200, 4500), Eigen::Vector3d(0, 900, 0), width, height, 50.0);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> shift(-200.0, 200.0);
  std::vector<TileRequest> requests(static_cast<size_t>(tiles));
  for (TileRequest& request : requests) {
    request.body = RandomBody(rng, Eigen::Vector3d(shift(rng), 950, shift(rng)));
    request.camera = camera;
    request.roi = cv::Rect(0, 0, width, height);
  }
  // Warm-up: the first call sizes the layered target (allocation, page faults).
  int passes = renderer.RenderTiles(requests).passes;
  for (auto _ : state) {
    TileAtlas atlas = renderer.RenderTiles(requests);
    passes = atlas.passes;
    benchmark::DoNotOptimize(atlas.labels.data);
  }
  state.SetItemsProcessed(state.iterations() * tiles);
  state.counters["passes"] = passes;
  state.counters["ms_per_tile"] = benchmark::Counter(
      static_cast<double>(tiles) * 1e-3,
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void TileArguments(benchmark::internal::Benchmark* b) {
  for (const auto& [w, h] : {std::pair{160, 120}, std::pair{320, 240}}) {
    for (int tiles : {1, 64, 256, 1024}) b->Args({tiles, w, h});
  }
}
// Process CPU time counts llvmpipe's rasteriser threads too; on a shared,
// overloaded machine it is the figure to compare (wall time waits for CPUs).
BENCHMARK(BM_RenderTiles)
    ->Apply(TileArguments)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

}  // namespace
}  // namespace llctrack

BENCHMARK_MAIN();
