// GPLVM training and prediction cost at the size of the trackers' training
// set: ~2000 frames (five CMU walking clips at 30 fps) of a D = 30 pose.
//
// The poses are synthetic but gait-like: every component is a sum of the
// first three harmonics of a per-clip gait phase (cadence ~1 Hz at 30 fps)
// with random amplitudes and phases, plus 0.02 rad of noise, so the data lie
// near a closed curve in 30-D that PCA cannot flatten to 3-D. Results are in
// docs/performance.md when someone records them; run with
//   build/gplvm_bench --benchmark_filter=Train
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "llctrack/learn/gplvm.h"

namespace llctrack {
namespace {

Eigen::MatrixXd GaitLikePoses(int clips, int frames_per_clip, int dims, std::vector<int>* lengths) {
  std::mt19937_64 rng(2005);
  std::uniform_real_distribution<double> phase(0, 2 * M_PI), cadence(0.9, 1.1);
  std::normal_distribution<double> amplitude(0, 0.25), noise(0, 0.02);
  Eigen::MatrixXd amplitudes(dims, 3), phases(dims, 3);
  for (int d = 0; d < dims; ++d) {
    for (int h = 0; h < 3; ++h) {
      amplitudes(d, h) = amplitude(rng) / (h + 1);
      phases(d, h) = phase(rng);
    }
  }
  Eigen::MatrixXd poses(clips * frames_per_clip, dims);
  for (int c = 0; c < clips; ++c) {
    lengths->push_back(frames_per_clip);
    const double start = phase(rng), hz = cadence(rng);
    for (int f = 0; f < frames_per_clip; ++f) {
      const double t = start + 2 * M_PI * hz * f / 30.0;
      for (int d = 0; d < dims; ++d) {
        double value = noise(rng);
        for (int h = 0; h < 3; ++h)
          value += amplitudes(d, h) * std::sin((h + 1) * t + phases(d, h));
        poses(c * frames_per_clip + f, d) = value;
      }
    }
  }
  return poses;
}

void BM_TrainGplvm(benchmark::State& state) {
  std::vector<int> lengths;
  const Eigen::MatrixXd poses = GaitLikePoses(5, 400, 30, &lengths);
  GplvmOptions options;
  options.active_set = static_cast<int>(state.range(0));
  options.iterations = static_cast<int>(state.range(1));
  options.back_constraint_width = state.range(2) / 100.0;
  GplvmSummary summary;
  for (auto _ : state) {
    Gplvm model = TrainGplvm(poses, lengths, options, &summary);
    benchmark::DoNotOptimize(model);
  }
  state.counters["frames"] = static_cast<double>(poses.rows());
  state.counters["lbfgs_iterations"] = summary.iterations;
  state.counters["evaluations"] = summary.evaluations;
  state.counters["rms_rad"] = summary.reconstruction_rms;
  state.counters["data_rms_rad"] = summary.data_rms;
  state.counters["objective"] = summary.final_objective;
}
// (active set, iterations, back-constraint width x 100): the default, a
// larger active set, back constraints.
BENCHMARK(BM_TrainGplvm)
    ->Args({100, 1000, 0})
    ->Args({200, 1000, 0})
    ->Args({100, 1000, 50})
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

// Per-frame cost in a particle filter: map B particles to poses and
// variances.
void BM_MeanPoseAndVariance(benchmark::State& state) {
  std::vector<int> lengths;
  const Eigen::MatrixXd poses = GaitLikePoses(2, 200, 30, &lengths);
  GplvmOptions options;
  options.iterations = 50;
  const Gplvm model = TrainGplvm(poses, lengths, options);
  std::mt19937_64 rng(1);
  std::normal_distribution<double> normal(0, 1);
  Eigen::MatrixXd particles(state.range(0), 3);
  for (Eigen::Index i = 0; i < particles.size(); ++i) particles.data()[i] = normal(rng);
  for (auto _ : state) {
    benchmark::DoNotOptimize(model.MeanPose(particles));
    benchmark::DoNotOptimize(model.PredictiveVariance(particles));
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_MeanPoseAndVariance)->Arg(200)->Arg(2000)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace llctrack

BENCHMARK_MAIN();
