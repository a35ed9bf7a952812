// The likelihood benchmarks' scene and CPU-time counter (bench/likelihood_bench.cc):
// a walking person built from cylinders (no data files needed), 4.5 m from a
// 640x480 camera with a 50 degree field of view, and 1024 random limb and
// pelvis perturbations of its pose as the hypotheses.
#ifndef LLCTRACK_BENCH_LIKELIHOOD_BENCH_SCENE_H_
#define LLCTRACK_BENCH_LIKELIHOOD_BENCH_SCENE_H_

#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <ctime>
#include <map>
#include <memory>
#include <random>
#include <vector>

#include "llctrack/body/cylinder.h"
#include "llctrack/camera/camera.h"
#include "llctrack/likelihood/observation.h"
#include "llctrack/render/gl_context.h"
#include "llctrack/render/renderer.h"

namespace llctrack {
namespace bench {

// Limb swing angles (radians) of a walking pose.
struct WalkPose {
  Eigen::Vector3d pelvis_mm{0, 950, 0};
  double heading = 0.6;
  double hip[2] = {0.35, -0.35}, knee[2] = {0.05, 0.5};
  double shoulder[2] = {-0.3, 0.3}, elbow[2] = {0.3, 0.2};
};

inline BodyGeometry WalkerBody(const WalkPose& pose) {
  const Eigen::Matrix3d heading =
      Eigen::AngleAxisd(pose.heading, Eigen::Vector3d::UnitY()).toRotationMatrix();
  auto world = [&](const Eigen::Vector3d& body) -> Eigen::Vector3d {
    return pose.pelvis_mm + heading * body;
  };
  auto down = [](double swing) {  // a limb hanging down, swung forward (+Z) by `swing`
    return Eigen::Vector3d(0, -std::cos(swing), std::sin(swing));
  };
  BodyGeometry body;
  const Eigen::Vector3d neck(0, 540, 0);
  body.parts.push_back(
      TaperedCylinder::Between(BodyPart::kTorso, world({0, 0, 0}), world(neck), 140, 150));
  body.parts.push_back(
      TaperedCylinder::Between(BodyPart::kHead, world({0, 600, 0}), world({0, 820, 0}), 95, 85));
  const BodyPart arms[2][2] = {{BodyPart::kLeftUpperArm, BodyPart::kLeftLowerArm},
                               {BodyPart::kRightUpperArm, BodyPart::kRightLowerArm}};
  const BodyPart legs[2][3] = {
      {BodyPart::kLeftUpperLeg, BodyPart::kLeftLowerLeg, BodyPart::kLeftFoot},
      {BodyPart::kRightUpperLeg, BodyPart::kRightLowerLeg, BodyPart::kRightFoot}};
  for (int side = 0; side < 2; ++side) {
    const double x = side == 0 ? 1.0 : -1.0;
    const Eigen::Vector3d shoulder(190 * x, 500, 0);
    const Eigen::Vector3d elbow = shoulder + 300 * down(pose.shoulder[side]);
    const Eigen::Vector3d wrist = elbow + 260 * down(pose.shoulder[side] + pose.elbow[side]);
    body.parts.push_back(
        TaperedCylinder::Between(arms[side][0], world(shoulder), world(elbow), 50, 42));
    body.parts.push_back(
        TaperedCylinder::Between(arms[side][1], world(elbow), world(wrist), 40, 30));
    const Eigen::Vector3d hip(95 * x, -40, 0);
    const Eigen::Vector3d knee = hip + 430 * down(pose.hip[side]);
    const Eigen::Vector3d ankle = knee + 420 * down(pose.hip[side] - pose.knee[side]);
    const Eigen::Vector3d toe = ankle + Eigen::Vector3d(0, -40, 190);
    body.parts.push_back(TaperedCylinder::Between(legs[side][0], world(hip), world(knee), 80, 55));
    body.parts.push_back(
        TaperedCylinder::Between(legs[side][1], world(knee), world(ankle), 50, 38));
    body.parts.push_back(TaperedCylinder::Between(legs[side][2], world(ankle), world(toe), 38, 30));
  }
  return body;
}

inline WalkPose Perturbed(const WalkPose& base, std::mt19937_64* rng) {
  std::normal_distribution<double> angle(0.0, 0.15), mm(0.0, 40.0);
  WalkPose p = base;
  p.pelvis_mm += Eigen::Vector3d(mm(*rng), 0.3 * mm(*rng), mm(*rng));
  p.heading += 0.5 * angle(*rng);
  for (int s = 0; s < 2; ++s) {
    p.hip[s] += angle(*rng);
    p.knee[s] += angle(*rng);
    p.shoulder[s] += angle(*rng);
    p.elbow[s] += angle(*rng);
  }
  return p;
}

struct BenchScene {
  Observation observation;
  std::vector<BodyGeometry> hypotheses;  // 1024 perturbations
};

// One scene per likelihood width, built on first use on the benchmark thread.
inline const BenchScene& SceneFor(int width) {
  static std::map<int, std::unique_ptr<BenchScene>> scenes;
  auto& scene = scenes[width];
  if (scene) return *scene;
  scene = std::make_unique<BenchScene>();
  const WalkPose base;
  const Camera camera =
      LookAtCamera(Eigen::Vector3d(3200, 1300, 3200), Eigen::Vector3d(0, 900, 0), 640, 480, 50.0);
  {
    GlContext context;
    Renderer renderer(context);
    const RenderedView view = renderer.Render(WalkerBody(base), camera, 640, 480);
    ObservationOptions options;
    options.width = width;
    options.height = width * 3 / 4;
    scene->observation = MakeObservation(view.silhouette, camera, options);
  }
  std::mt19937_64 rng(1);
  for (int i = 0; i < 1024; ++i) scene->hypotheses.push_back(WalkerBody(Perturbed(base, &rng)));
  return *scene;
}

inline std::vector<BodyGeometry> Batch(const BenchScene& scene, int size) {
  return std::vector<BodyGeometry>(scene.hypotheses.begin(), scene.hypotheses.begin() + size);
}

// CPU time of the whole process (every thread), seconds.
inline double ProcessCpuSeconds() {
  timespec now;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

// Hypotheses per CPU-second of the process over the timed loop, which
// started at process CPU time `start` (a kIsRate counter would be divided by
// the real time under UseRealTime, so the rate is computed here).
inline void SetCpuRate(benchmark::State& state, size_t items_per_iteration, double start) {
  const double seconds = std::max(ProcessCpuSeconds() - start, 1e-9);
  state.counters["hyp_per_cpu_s"] =
      static_cast<double>(items_per_iteration) * static_cast<double>(state.iterations()) / seconds;
}

}  // namespace bench
}  // namespace llctrack

#endif  // LLCTRACK_BENCH_LIKELIHOOD_BENCH_SCENE_H_
