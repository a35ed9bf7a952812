// Forward kinematics of the body model: PoseState -> cylinders + 15 markers,
// which the trackers run for every hypothesis of every frame.
//   body_model_bench
// BM_PoseSingle: one pose per call (items_per_second = poses per second).
// BM_PoseBatch/N: N poses per call (parallel for N >= 64).
// BM_PoseChannelsReference: the same through ComputeJointTransforms on the
// full channel vector (the reference FK), for comparison.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <random>

#include "llctrack/body/body_model.h"
#include "llctrack/mocap/asf_amc.h"

namespace llctrack {
namespace {

// The bundled data, found from this file's location (CMake compiles it by
// absolute path).
std::string AssetPath(const std::string& relative) {
  return (std::filesystem::path(__FILE__).parent_path().parent_path() / "assets" / relative)
      .string();
}

struct Fixture {
  Fixture()
      : motion(ReadAsfAmc(AssetPath("cmu/amc/07/07_01.amc"))),
        pose(PoseParameterization::ForSkeleton(motion.skeleton)),
        model(motion.skeleton, pose, DefaultSubject(motion.skeleton)) {
    std::mt19937_64 rng(3);
    std::normal_distribution<double> noise(0.0, 0.2);
    for (int i = 0; i < 4096; ++i) {
      PoseState state = pose.FromChannels(motion.frames.row(i % motion.NumFrames()).transpose());
      for (int k = 0; k < state.y.size(); ++k) state.y[k] += noise(rng);
      states.push_back(state);
    }
  }
  Motion motion;
  PoseParameterization pose;
  BodyModel model;
  std::vector<PoseState> states;
};

Fixture& Shared() {
  static Fixture fixture;
  return fixture;
}

void BM_PoseSingle(benchmark::State& bench) {
  Fixture& f = Shared();
  BodyGeometry body;
  Markers markers;
  size_t i = 0;
  for (auto _ : bench) {
    f.model.Pose(f.states[i++ % f.states.size()], &body, &markers);
    benchmark::DoNotOptimize(markers.positions_mm[0]);
  }
  bench.SetItemsProcessed(bench.iterations());
}
BENCHMARK(BM_PoseSingle);

void BM_PoseBatch(benchmark::State& bench) {
  Fixture& f = Shared();
  const std::vector<PoseState> batch(f.states.begin(), f.states.begin() + bench.range(0));
  std::vector<BodyGeometry> bodies;
  std::vector<Markers> markers;
  for (auto _ : bench) {
    f.model.Pose(batch, &bodies, &markers);
    benchmark::DoNotOptimize(markers.back().positions_mm[0]);
  }
  bench.SetItemsProcessed(bench.iterations() * bench.range(0));
}
BENCHMARK(BM_PoseBatch)->Arg(16)->Arg(256)->Arg(4096)->UseRealTime();

void BM_PoseChannelsReference(benchmark::State& bench) {
  Fixture& f = Shared();
  BodyGeometry body;
  Markers markers;
  size_t i = 0;
  for (auto _ : bench) {
    f.model.PoseChannels(f.pose.ToChannels(f.states[i++ % f.states.size()]), &body, &markers);
    benchmark::DoNotOptimize(markers.positions_mm[0]);
  }
  bench.SetItemsProcessed(bench.iterations());
}
BENCHMARK(BM_PoseChannelsReference);

}  // namespace
}  // namespace llctrack

BENCHMARK_MAIN();
