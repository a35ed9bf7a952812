#include "llctrack/track/trajectory_smoother.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <optional>

#include "llctrack/util/error.h"

namespace llctrack {
namespace {

using Vector4 = Eigen::Vector4d;
using Matrix4 = Eigen::Matrix4d;
using Matrix24 = Eigen::Matrix<double, 2, 4>;

struct Gaussian {
  Vector4 mean;
  Matrix4 covariance;
};

// Constant-velocity transition over dt: position += velocity dt.
Matrix4 Transition(double dt) {
  Matrix4 f = Matrix4::Identity();
  f(0, 2) = f(1, 3) = dt;
  return f;
}

// White acceleration noise of sd a, integrated over dt (per axis:
// [dt^4/4, dt^3/2; dt^3/2, dt^2] a^2).
Matrix4 ProcessNoise(double dt, double acceleration_sd) {
  Eigen::Matrix<double, 4, 2> g = Eigen::Matrix<double, 4, 2>::Zero();
  g(0, 0) = g(1, 1) = 0.5 * dt * dt;
  g(2, 0) = g(3, 1) = dt;
  return acceleration_sd * acceleration_sd * g * g.transpose();
}

// The horizontal unit direction across the ray from the camera through
// `position` (the well-seen coordinate); none at the camera itself, where
// the ray is undefined.
std::optional<Eigen::Vector2d> AcrossRay(const Eigen::Vector2d& position,
                                         const Eigen::Vector2d& camera) {
  const Eigen::Vector2d offset = position - camera;
  if (offset.norm() < 1e-9) return std::nullopt;
  const Eigen::Vector2d ray = offset.normalized();
  return Eigen::Vector2d(-ray.y(), ray.x());
}

// The measurement's covariance: along_sd along the horizontal ray from the
// camera through `position`, across_sd across it (isotropic along_sd at the
// camera itself).
Eigen::Matrix2d MeasurementNoise(const Eigen::Vector2d& position, const Eigen::Vector2d& camera,
                                 const TrajectorySmootherOptions& options) {
  const double along = options.along_ray_sd_mm * options.along_ray_sd_mm;
  const std::optional<Eigen::Vector2d> across_ray = AcrossRay(position, camera);
  if (!across_ray) return along * Eigen::Matrix2d::Identity();
  const double across = options.across_ray_sd_mm * options.across_ray_sd_mm;
  // along * ray ray^T + across * a a^T, with ray ray^T = I - a a^T.
  const Eigen::Matrix2d across_projection = *across_ray * across_ray->transpose();
  return along * (Eigen::Matrix2d::Identity() - across_projection) + across * across_projection;
}

void Update(const Eigen::Vector2d& measured, const Eigen::Matrix2d& noise, Gaussian* state) {
  Matrix24 h = Matrix24::Zero();
  h(0, 0) = h(1, 1) = 1;
  const Eigen::Matrix2d innovation_covariance = h * state->covariance * h.transpose() + noise;
  const Eigen::Matrix<double, 4, 2> gain =
      state->covariance * h.transpose() * innovation_covariance.inverse();
  state->mean += gain * (measured - h * state->mean);
  // Joseph form: stays symmetric positive definite whatever the round-off.
  const Matrix4 i_kh = Matrix4::Identity() - gain * h;
  state->covariance = i_kh * state->covariance * i_kh.transpose() + gain * noise * gain.transpose();
}

Eigen::Vector2d Horizontal(const Eigen::Vector3d& p) { return Eigen::Vector2d(p.x(), p.z()); }

// One forward Kalman pass and the backward Rauch-Tung-Striebel pass under
// the per-frame acceleration sds (acceleration_sd[t]: over the step into
// frame t); the smoothed horizontal positions.
std::vector<Eigen::Vector2d> RunSmoother(const std::vector<TrackedPelvis>& frames,
                                         const Eigen::Vector2d& camera, double dt,
                                         const TrajectoryStart& start,
                                         const TrajectorySmootherOptions& options,
                                         const std::vector<double>& acceleration_sd) {
  const size_t n = frames.size();
  const Matrix4 transition = Transition(dt);
  // Forward: filtered[t] given frames 0..t, predicted[t] given 0..t-1.
  std::vector<Gaussian> filtered(n), predicted(n);
  Gaussian state;
  state.mean << start.position_mm, start.velocity_mm_s;
  state.covariance = Matrix4::Zero();
  state.covariance.diagonal() << Eigen::Vector2d::Constant(start.position_sd_mm).array().square(),
      Eigen::Vector2d::Constant(start.velocity_sd_mm_s).array().square();
  for (size_t t = 0; t < n; ++t) {
    if (t > 0) {
      state.mean = transition * state.mean;
      state.covariance = transition * state.covariance * transition.transpose() +
                         ProcessNoise(dt, acceleration_sd[t]);
    }
    predicted[t] = state;
    if (frames[t].measured) {
      const Eigen::Vector2d measured = Horizontal(frames[t].pelvis_mm);
      Update(measured, MeasurementNoise(measured, camera, options), &state);
    }
    filtered[t] = state;
  }
  // Backward: smoothed[t] given every frame.
  std::vector<Eigen::Vector2d> smoothed(n);
  Vector4 next = filtered[n - 1].mean;
  smoothed[n - 1] = next.head<2>();
  for (size_t t = n - 1; t-- > 0;) {
    // A = P_t F^T P_{t+1|t}^{-1}, through a Cholesky solve (P_{t+1|t} is SPD).
    const Matrix4 gain =
        predicted[t + 1].covariance.llt().solve(transition * filtered[t].covariance).transpose();
    next = filtered[t].mean + gain * (next - predicted[t + 1].mean);
    smoothed[t] = next.head<2>();
  }
  return smoothed;
}

// Frames inside a manoeuvre: the RMS of the measured frames' across-ray
// residuals over +-maneuver_window frames exceeds the threshold; each such
// frame marks the frames within +-maneuver_spread.
std::vector<bool> ManeuverFrames(const std::vector<TrackedPelvis>& frames,
                                 const std::vector<Eigen::Vector2d>& smoothed,
                                 const Eigen::Vector2d& camera,
                                 const TrajectorySmootherOptions& options) {
  const int n = static_cast<int>(frames.size());
  std::vector<double> squared(n, 0.0);
  for (int t = 0; t < n; ++t) {
    if (!frames[t].measured) continue;
    const Eigen::Vector2d measured = Horizontal(frames[t].pelvis_mm);
    const std::optional<Eigen::Vector2d> across = AcrossRay(measured, camera);
    if (!across) continue;
    const double residual = across->dot(measured - smoothed[t]);
    squared[t] = residual * residual;
  }
  const double limit = options.maneuver_threshold * options.across_ray_sd_mm;
  std::vector<bool> marked(n, false);
  for (int t = 0; t < n; ++t) {
    double sum = 0;
    int count = 0;
    for (int k = std::max(0, t - options.maneuver_window);
         k <= std::min(n - 1, t + options.maneuver_window); ++k) {
      if (!frames[k].measured) continue;
      sum += squared[k];
      ++count;
    }
    if (count == 0 || std::sqrt(sum / count) <= limit) continue;
    for (int k = std::max(0, t - options.maneuver_spread);
         k <= std::min(n - 1, t + options.maneuver_spread); ++k) {
      marked[k] = true;
    }
  }
  return marked;
}

}  // namespace

bool TrajectorySmootherOptions::Check(std::string* error) const {
  auto fail = [&](const char* message) {
    if (error) *error = message;
    return false;
  };
  auto positive = [](double x) { return x > 0 && std::isfinite(x); };
  if (!positive(along_ray_sd_mm) || !positive(across_ray_sd_mm) ||
      !positive(acceleration_sd_mm_s2) || !positive(maneuver_acceleration_sd_mm_s2)) {
    return fail("trajectory smoother: the measurement and acceleration sds must be positive");
  }
  if (!positive(maneuver_threshold) || maneuver_window < 0 || maneuver_spread < 0) {
    return fail(
        "trajectory smoother: maneuver_threshold must be positive, the window and spread >= 0");
  }
  if (max_passes < 1) return fail("trajectory smoother: max_passes must be >= 1");
  return true;
}

SmoothedTrajectory SmoothPelvisTrajectory(const std::vector<TrackedPelvis>& frames,
                                          const Eigen::Vector3d& camera_center_mm,
                                          double frame_interval_s, const TrajectoryStart& start,
                                          const TrajectorySmootherOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw Error(error);
  LLCTRACK_CHECK(frame_interval_s > 0 && std::isfinite(frame_interval_s));
  LLCTRACK_CHECK(start.position_sd_mm > 0 && start.velocity_sd_mm_s > 0);
  for (size_t t = 0; t < frames.size(); ++t) {
    LLCTRACK_CHECK(frames[t].pelvis_mm.allFinite()) << "frame " << t << ": non-finite pelvis";
  }
  if (frames.empty()) return {};
  const Eigen::Vector2d camera = Horizontal(camera_center_mm);
  std::vector<bool> maneuver(frames.size(), false);
  std::vector<Eigen::Vector2d> smoothed;
  SmoothedTrajectory result;
  for (int pass = 0; pass < options.max_passes; ++pass) {
    std::vector<double> acceleration_sd(frames.size());
    for (size_t t = 0; t < frames.size(); ++t) {
      acceleration_sd[t] =
          maneuver[t] ? options.maneuver_acceleration_sd_mm_s2 : options.acceleration_sd_mm_s2;
    }
    smoothed = RunSmoother(frames, camera, frame_interval_s, start, options, acceleration_sd);
    ++result.passes;
    std::vector<bool> marked = ManeuverFrames(frames, smoothed, camera, options);
    // Marks only grow: a frame once in a manoeuvre stays in it.
    for (size_t t = 0; t < marked.size(); ++t) marked[t] = marked[t] || maneuver[t];
    if (marked == maneuver || pass + 1 == options.max_passes) break;
    maneuver = std::move(marked);
  }
  result.pelvis_mm.resize(frames.size());
  for (size_t t = 0; t < frames.size(); ++t) {
    result.pelvis_mm[t] = frames[t].pelvis_mm;
    result.pelvis_mm[t].x() = smoothed[t].x();
    result.pelvis_mm[t].z() = smoothed[t].y();
  }
  result.maneuver_frames = static_cast<int>(std::count(maneuver.begin(), maneuver.end(), true));
  return result;
}

}  // namespace llctrack
