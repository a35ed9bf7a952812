// The trajectory smoother (track/trajectory_smoother.h) on a walk of N
// frames: a straight walk (one pass) and one that turns every 100 frames
// (the manoeuvre passes run), as the chained long walk does. Run with
//   build/trajectory_smoother_bench
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "llctrack/track/trajectory_smoother.h"

namespace llctrack {
namespace {

constexpr double kDt = 1.0 / 30;

// A walk at 1.4 m/s from 6 m in front of the camera, seen with 150 mm of
// noise along the ray and 10 across; with `turns`, 90 degrees every 100
// frames over 12 frames.
std::vector<TrackedPelvis> Walk(int frames, bool turns) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> normal;
  std::vector<TrackedPelvis> walk(frames);
  Eigen::Vector2d position(-1500, 6000), velocity(1400, 0);
  for (int f = 0; f < frames; ++f) {
    const Eigen::Vector3d truth(position.x(), 950, position.y());
    const Eigen::Vector3d ray = Eigen::Vector3d(truth.x(), 0, truth.z()).normalized();
    const Eigen::Vector3d across(-ray.z(), 0, ray.x());
    walk[f].pelvis_mm = truth + 150 * normal(rng) * ray + 10 * normal(rng) * across;
    if (turns && f % 100 >= 50 && f % 100 < 62) {
      velocity = Eigen::Rotation2Dd(-0.5 * M_PI / 12) * velocity;
    }
    position += kDt * velocity;
  }
  return walk;
}

void Smooth(benchmark::State& state, bool turns) {
  const std::vector<TrackedPelvis> walk = Walk(static_cast<int>(state.range(0)), turns);
  TrajectoryStart start;
  start.position_mm = Eigen::Vector2d(walk[0].pelvis_mm.x(), walk[0].pelvis_mm.z());
  start.position_sd_mm = 1;
  start.velocity_mm_s = Eigen::Vector2d(1400, 0);
  start.velocity_sd_mm_s = 200;
  SmoothedTrajectory result;
  for (auto _ : state) {
    result = SmoothPelvisTrajectory(walk, Eigen::Vector3d::Zero(), kDt, start,
                                    TrajectorySmootherOptions());
    benchmark::DoNotOptimize(result);
  }
  state.counters["passes"] = result.passes;
  state.counters["maneuver_frames"] = result.maneuver_frames;
}

void BM_SmoothStraightWalk(benchmark::State& state) { Smooth(state, false); }
void BM_SmoothTurningWalk(benchmark::State& state) { Smooth(state, true); }
BENCHMARK(BM_SmoothStraightWalk)->Arg(100)->Arg(600)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SmoothTurningWalk)->Arg(600)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace llctrack

BENCHMARK_MAIN();
