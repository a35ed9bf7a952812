// The straight walk the trajectory smoother's tests observe: its truth, noisy
// observations of it as a tracker's raw pelvis, and a start that knows
// where it begins.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "llctrack/track/trajectory_smoother.h"

namespace llctrack::testing {

constexpr double kDt = 1.0 / 30;

// A walker on a straight line at 1.4 m/s, 45 degrees to the camera's ray,
// from 8 m away, pelvis 950 mm high.
inline Eigen::Vector3d TruePelvis(int frame) {
  const Eigen::Vector3d start(0, 950, 8000);
  const Eigen::Vector3d velocity(1400 * std::sqrt(0.5), 0, -1400 * std::sqrt(0.5));
  return start + frame * kDt * velocity;
}

// The truth observed with sd `along` along the horizontal ray from the
// camera at the origin and `across` across it, and a jittered height.
inline std::vector<TrackedPelvis> Observe(int frames, double along, double across,
                                          std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  std::vector<TrackedPelvis> observed(frames);
  for (int f = 0; f < frames; ++f) {
    const Eigen::Vector3d truth = TruePelvis(f);
    const Eigen::Vector3d ray = Eigen::Vector3d(truth.x(), 0, truth.z()).normalized();
    const Eigen::Vector3d across_ray(-ray.z(), 0, ray.x());
    observed[f].pelvis_mm = truth + along * normal(rng) * ray + across * normal(rng) * across_ray +
                            Eigen::Vector3d(0, 5 * normal(rng), 0);
  }
  return observed;
}

inline TrajectoryStart KnownStart() {
  TrajectoryStart start;
  start.position_mm = Eigen::Vector2d(TruePelvis(0).x(), TruePelvis(0).z());
  start.position_sd_mm = 1;
  start.velocity_mm_s = Eigen::Vector2d(1000, -1000);  // about right, as a walking prior is
  start.velocity_sd_mm_s = 200;
  return start;
}

// `truth` (one pelvis a frame) observed with sd `along` along the horizontal
// ray from the camera at the origin and `across` across it, height exact.
inline std::vector<TrackedPelvis> ObserveTrack(const std::vector<Eigen::Vector3d>& truth,
                                               double along, double across, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  std::vector<TrackedPelvis> observed(truth.size());
  for (size_t f = 0; f < truth.size(); ++f) {
    const Eigen::Vector3d ray = Eigen::Vector3d(truth[f].x(), 0, truth[f].z()).normalized();
    const Eigen::Vector3d across_ray(-ray.z(), 0, ray.x());
    observed[f].pelvis_mm =
        truth[f] + along * normal(rng) * ray + across * normal(rng) * across_ray;
  }
  return observed;
}

// A start at `pelvis` (sd 1 mm) with a walking prior on its velocity (sd 200 mm/s).
inline TrajectoryStart StartAt(const Eigen::Vector3d& pelvis,
                               const Eigen::Vector2d& velocity_mm_s) {
  TrajectoryStart start;
  start.position_mm = Eigen::Vector2d(pelvis.x(), pelvis.z());
  start.position_sd_mm = 1;
  start.velocity_mm_s = velocity_mm_s;
  start.velocity_sd_mm_s = 200;
  return start;
}

// The mean horizontal (x, z) distance between `estimate` and `truth`, frame
// by frame, mm; both of one length.
inline double MeanHorizontalDistance(const std::vector<Eigen::Vector3d>& estimate,
                                     const std::vector<Eigen::Vector3d>& truth) {
  double total = 0;
  for (size_t f = 0; f < truth.size(); ++f) {
    const Eigen::Vector3d d = estimate[f] - truth[f];
    total += std::hypot(d.x(), d.z());
  }
  return total / truth.size();
}

}  // namespace llctrack::testing
