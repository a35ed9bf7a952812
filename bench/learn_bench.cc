// Algorithm 1 (learn/learner.h) on the bundled CMU subject 07 walks: the
// five clips resampled to 30 fps (394 frames, what `llctrack learn` trains
// on by default) and to 150 fps (1968 frames, the "about 2000"),
// with the paper's S = 10, d = d' = 3 and the default 500 EM iterations at
// most. Also the y -> g projection on the markers per frame. Run with
//   build/learn_bench
#include <benchmark/benchmark.h>

#include "llctrack/body/body_model.h"
#include "llctrack/body/subject.h"
#include "llctrack/learn/latent_projection.h"
#include "llctrack/learn/learner.h"
#include "llctrack/learn/training_data.h"

namespace llctrack {
namespace {

std::vector<MotionClip> SubjectSevenWalks(double fps) {
  std::vector<std::string> paths;
  for (const char* clip : {"01", "02", "09", "10", "11"}) {
    paths.push_back(std::string(LLCTRACK_SOURCE_DIR) + "/assets/cmu/amc/07/07_" + clip + ".amc");
  }
  return ReadMotionClips(paths, fps);
}

void BM_LearnLatentModel(benchmark::State& state) {
  const std::vector<MotionClip> clips = SubjectSevenWalks(static_cast<double>(state.range(0)));
  const Eigen::MatrixXd poses = StackPoses(ParameterizeClips(clips), clips);
  LearnSummary summary;
  for (auto _ : state) {
    LatentModel model = LearnLatentModel(poses, LearnOptions{}, &summary);
    benchmark::DoNotOptimize(model);
  }
  state.counters["frames"] = static_cast<double>(poses.rows());
  state.counters["em_iterations"] = summary.mfa.iterations;
}
BENCHMARK(BM_LearnLatentModel)->Arg(30)->Arg(150)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ProjectToLatent(benchmark::State& state) {
  const std::vector<MotionClip> clips = SubjectSevenWalks(30);
  const PoseParameterization pose = ParameterizeClips(clips);
  const LatentModel model = LearnLatentModel(StackPoses(pose, clips), LearnOptions{});
  const Motion& motion = clips[0].motion;
  const BodyModel body(motion.skeleton, pose, DefaultSubject(motion.skeleton));
  const std::vector<PoseState> states = pose.PoseStates(motion);
  size_t n = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(ProjectToLatent(model, body, states[n++ % states.size()]));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ProjectToLatent)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace llctrack
BENCHMARK_MAIN();
