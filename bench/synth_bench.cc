// Speed of the synthetic-video pipeline (src/synth) on CMU clip 39_01
// (378 frames at 120 fps -> 95 video frames at 30 fps).
//   synth_bench --benchmark_filter=SynthFrame      one 640x480 frame (render + composite + noise)
//   synth_bench --benchmark_filter=SynthesizeClip  the whole 4-camera clip to disk, as the CLI does
// Set LP_NUM_THREADS to fix llvmpipe's rasteriser thread count (default: one per core).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "llctrack/mocap/asf_amc.h"
#include "llctrack/synth/synthesize.h"

namespace llctrack {
namespace {

namespace fs = std::filesystem;

// The bundled clip, found from this file's location in the source tree.
const Motion& Clip() {
  static const Motion motion = ReadAsfAmc(
      (fs::path(__FILE__).parent_path().parent_path() / "assets/cmu/amc/39/39_01.amc").string());
  return motion;
}

// Arguments: supersampling factor, motion blur (0/1), shadow (0/1).
void BM_SynthFrame(benchmark::State& state) {
  SynthOptions options;
  options.supersample = static_cast<int>(state.range(0));
  options.motion_blur = state.range(1) != 0;
  options.shadow = state.range(2) != 0;
  const SynthScene scene = PrepareScene(Clip(), options);
  ClipRenderer renderer(scene, options);
  int frame = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(renderer.RenderFrame(frame % 4, frame % scene.NumFrames()).data);
    ++frame;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SynthFrame)
    ->Args({1, 0, 0})
    ->Args({2, 0, 0})
    ->Args({2, 0, 1})
    ->Args({2, 1, 0})
    ->Unit(benchmark::kMillisecond);

// Everything `llctrack synth --mocap 39_01.amc` does: scene, backgrounds,
// 4 x 95 frames rendered and encoded, truth files, commit.
void BM_SynthesizeClip(benchmark::State& state) {
  const fs::path out =
      fs::temp_directory_path() / ("llctrack_synth_bench_" + std::to_string(::getpid()));
  for (auto _ : state) {
    const SynthSummary summary = SynthesizeClip(Clip(), SynthOptions(), out.string());
    benchmark::DoNotOptimize(summary.num_frames);
  }
  fs::remove_all(out);
}
BENCHMARK(BM_SynthesizeClip)->Iterations(1)->Unit(benchmark::kSecond);

void BM_PrepareScene(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(PrepareScene(Clip(), SynthOptions()).NumFrames());
}
BENCHMARK(BM_PrepareScene)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace llctrack

BENCHMARK_MAIN();
