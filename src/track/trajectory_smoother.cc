#include "llctrack/track/trajectory_smoother.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <optional>

#include "llctrack/util/check_failure.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

// The state: horizontal position (x, z), velocity (v_x, v_z) and the
// walk's pace (the speed it keeps, mm/s).
constexpr int kStateDims = 5;
constexpr int kPaceRow = 4;
using Vector5 = Eigen::Matrix<double, kStateDims, 1>;
using Matrix5 = Eigen::Matrix<double, kStateDims, kStateDims>;
using Matrix25 = Eigen::Matrix<double, 2, kStateDims>;

struct Gaussian {
  Vector5 mean;
  Matrix5 covariance;
};

// Constant-velocity transition over dt: position += velocity dt; the pace
// stays.
Matrix5 Transition(double dt) {
  Matrix5 f = Matrix5::Identity();
  f(0, 2) = f(1, 3) = dt;
  return f;
}

// White acceleration noise of sd a, integrated over dt (per axis:
// [dt^4/4, dt^3/2; dt^3/2, dt^2] a^2), and the pace's random walk.
Matrix5 ProcessNoise(double dt, double acceleration_sd, double pace_drift) {
  Eigen::Matrix<double, kStateDims, 2> g = Eigen::Matrix<double, kStateDims, 2>::Zero();
  g(0, 0) = g(1, 1) = 0.5 * dt * dt;
  g(2, 0) = g(3, 1) = dt;
  Matrix5 noise = acceleration_sd * acceleration_sd * g * g.transpose();
  noise(kPaceRow, kPaceRow) = pace_drift * pace_drift * dt;
  return noise;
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
                                 double along_sd, double across_sd) {
  const double along = along_sd * along_sd;
  const std::optional<Eigen::Vector2d> across_ray = AcrossRay(position, camera);
  if (!across_ray) return along * Eigen::Matrix2d::Identity();
  const double across = across_sd * across_sd;
  // along * ray ray^T + across * a a^T, with ray ray^T = I - a a^T.
  const Eigen::Matrix2d across_projection = *across_ray * across_ray->transpose();
  return along * (Eigen::Matrix2d::Identity() - across_projection) + across * across_projection;
}

// The Kalman update by a linear measurement h x of the given covariance.
template <int Rows>
void Update(const Eigen::Matrix<double, Rows, kStateDims>& h,
            const Eigen::Matrix<double, Rows, 1>& measured,
            const Eigen::Matrix<double, Rows, Rows>& noise, Gaussian* state) {
  const Eigen::Matrix<double, Rows, Rows> innovation_covariance =
      h * state->covariance * h.transpose() + noise;
  const Eigen::Matrix<double, kStateDims, Rows> gain =
      state->covariance * h.transpose() * innovation_covariance.inverse();
  state->mean += gain * (measured - h * state->mean);
  // Joseph form: stays symmetric positive definite whatever the round-off.
  const Matrix5 i_kh = Matrix5::Identity() - gain * h;
  state->covariance = i_kh * state->covariance * i_kh.transpose() + gain * noise * gain.transpose();
}

// Adds the measurement's log-likelihood under the prediction, log N(measured;
// position mean, position covariance + noise), to `log_likelihood` unless it
// is null (only the pace-change choice reads it).
void UpdatePosition(const Eigen::Vector2d& measured, const Eigen::Matrix2d& noise, Gaussian* state,
                    double* log_likelihood) {
  if (log_likelihood) {
    const Eigen::Vector2d innovation = measured - state->mean.head<2>();
    const Eigen::Matrix2d covariance = state->covariance.topLeftCorner<2, 2>() + noise;
    *log_likelihood -= 0.5 * (innovation.dot(covariance.ldlt().solve(innovation)) +
                              std::log(covariance.determinant()) + 2 * std::log(2 * M_PI));
  }
  Matrix25 h = Matrix25::Zero();
  h(0, 0) = h(1, 1) = 1;
  Update<2>(h, measured, noise, state);
}

// The pace pseudo-measurement: the speed along `direction` (the last
// solution's direction of travel, a unit vector) equals the pace, 0 = u . v
// - pace, with sd speed_sd: linear in the state, so the smoother stays a
// Kalman smoother and the iterations relinearize it (Gauss-Newton).
void UpdatePace(const Eigen::Vector2d& direction, double speed_sd, Gaussian* state) {
  Eigen::Matrix<double, 1, kStateDims> h = Eigen::Matrix<double, 1, kStateDims>::Zero();
  h(0, 2) = direction.x();
  h(0, 3) = direction.y();
  h(0, kPaceRow) = -1;
  Update<1>(h, Eigen::Matrix<double, 1, 1>::Zero(),
            Eigen::Matrix<double, 1, 1>::Constant(speed_sd * speed_sd), state);
}

Eigen::Vector2d Horizontal(const Eigen::Vector3d& p) { return Eigen::Vector2d(p.x(), p.z()); }

// Whether `frame`'s followed box is a measurement (TrackedPelvis::box_ground_mm).
bool UsesBox(const TrackedPelvis& frame, const TrajectorySmootherOptions& options) {
  return frame.measured && options.uses_boxes() && frame.box_ground_mm &&
         frame.box_ground_mm->allFinite();
}

// Whether `frame`'s placement is a measurement (TrackedPelvis::placement_mm):
// not where its box is one.
bool UsesPlacement(const TrackedPelvis& frame, const TrajectorySmootherOptions& options) {
  return frame.measured && options.uses_placements() && frame.placement_mm &&
         frame.placement_mm->allFinite() && !UsesBox(frame, options);
}

// Whether each frame's tracked pelvis is a measurement: measured, and within
// box_gate_sd of its box's point when the box is one.
std::vector<bool> PelvisMeasured(const std::vector<TrackedPelvis>& frames,
                                 const Eigen::Vector2d& camera,
                                 const TrajectorySmootherOptions& options) {
  std::vector<bool> used(frames.size());
  for (size_t t = 0; t < frames.size(); ++t) {
    used[t] = frames[t].measured;
    if (!UsesBox(frames[t], options) || std::isinf(options.box_gate_sd)) continue;
    const Eigen::Vector2d tracked = Horizontal(frames[t].pelvis_mm);
    const Eigen::Vector2d boxed = Horizontal(*frames[t].box_ground_mm);
    const Eigen::Matrix2d covariance =
        MeasurementNoise(tracked, camera, options.along_ray_sd_mm, options.across_ray_sd_mm) +
        MeasurementNoise(boxed, camera, options.box_along_ray_sd_mm, options.box_across_ray_sd_mm);
    const Eigen::Vector2d residual = tracked - boxed;
    const double squared = residual.dot(covariance.ldlt().solve(residual));
    used[t] = squared <= options.box_gate_sd * options.box_gate_sd;
  }
  return used;
}

// One forward Kalman pass and the backward Rauch-Tung-Striebel pass under
// the per-frame acceleration sds and pace drifts (acceleration_sd[t],
// pace_drift[t]: over the step into frame t) and, on the frames with a direction of travel, the
// pace pseudo-measurement; the smoothed states, and in `log_likelihood` (unless null) the
// forward pass's log-likelihood of the position measurements.
std::vector<Vector5> RunSmoother(const std::vector<TrackedPelvis>& frames,
                                 const Eigen::Vector2d& camera, double dt,
                                 const TrajectoryStart& start,
                                 const TrajectorySmootherOptions& options,
                                 const std::vector<double>& acceleration_sd,
                                 const std::vector<double>& pace_drift,
                                 const std::vector<std::optional<Eigen::Vector2d>>& directions,
                                 const std::vector<bool>& pelvis_used, double* log_likelihood) {
  const size_t n = frames.size();
  if (log_likelihood) *log_likelihood = 0;
  const Matrix5 transition = Transition(dt);
  // Forward: filtered[t] given frames 0..t, predicted[t] given 0..t-1.
  std::vector<Gaussian> filtered(n), predicted(n);
  Gaussian state;
  state.mean << start.position_mm, start.velocity_mm_s, start.velocity_mm_s.norm();
  state.covariance = Matrix5::Zero();
  state.covariance.diagonal() << Eigen::Vector2d::Constant(start.position_sd_mm).array().square(),
      Eigen::Vector3d::Constant(start.velocity_sd_mm_s).array().square();
  for (size_t t = 0; t < n; ++t) {
    if (t > 0) {
      state.mean = transition * state.mean;
      state.covariance = transition * state.covariance * transition.transpose() +
                         ProcessNoise(dt, acceleration_sd[t], pace_drift[t]);
    }
    predicted[t] = state;
    if (frames[t].measured) {
      if (pelvis_used[t]) {
        const Eigen::Vector2d measured = Horizontal(frames[t].pelvis_mm);
        UpdatePosition(
            measured,
            MeasurementNoise(measured, camera, options.along_ray_sd_mm, options.across_ray_sd_mm),
            &state, log_likelihood);
      }
      if (UsesPlacement(frames[t], options)) {
        const Eigen::Vector2d placed = Horizontal(*frames[t].placement_mm);
        UpdatePosition(placed,
                       MeasurementNoise(placed, camera, options.placement_along_ray_sd_mm,
                                        options.placement_across_ray_sd_mm),
                       &state, log_likelihood);
      }
      if (UsesBox(frames[t], options)) {
        const Eigen::Vector2d boxed = Horizontal(*frames[t].box_ground_mm);
        UpdatePosition(boxed,
                       MeasurementNoise(boxed, camera, options.box_along_ray_sd_mm,
                                        options.box_across_ray_sd_mm),
                       &state, log_likelihood);
      }
    }
    if (directions[t]) UpdatePace(*directions[t], options.speed_sd_mm_s, &state);
    filtered[t] = state;
  }
  // Backward: smoothed[t] given every frame.
  std::vector<Vector5> smoothed(n);
  smoothed[n - 1] = filtered[n - 1].mean;
  for (size_t t = n - 1; t-- > 0;) {
    // A = P_t F^T P_{t+1|t}^{-1}, through a Cholesky solve (P_{t+1|t} is SPD).
    const Matrix5 gain =
        predicted[t + 1].covariance.llt().solve(transition * filtered[t].covariance).transpose();
    smoothed[t] = filtered[t].mean + gain * (smoothed[t + 1] - predicted[t + 1].mean);
  }
  return smoothed;
}

// Each frame's direction of travel in `smoothed`, none where it moves
// slower than pace_min_speed_mm_s (standing: no direction, no pace) or the
// pace constraint is off.
std::vector<std::optional<Eigen::Vector2d>> TravelDirections(
    const std::vector<Vector5>& smoothed, const TrajectorySmootherOptions& options) {
  std::vector<std::optional<Eigen::Vector2d>> directions(smoothed.size());
  if (std::isinf(options.speed_sd_mm_s)) return directions;
  for (size_t t = 0; t < smoothed.size(); ++t) {
    const Eigen::Vector2d velocity = smoothed[t].segment<2>(2);
    if (velocity.norm() >= options.pace_min_speed_mm_s) directions[t] = velocity.normalized();
  }
  return directions;
}

// The RMS of `squared` over the frames within +-window of t whose tracked
// pelvis was measured (`used`; 0 when none was).
double WindowedRms(const std::vector<double>& squared, const std::vector<bool>& used, int t,
                   int window) {
  const int n = static_cast<int>(used.size());
  double sum = 0;
  int count = 0;
  for (int k = std::max(0, t - window); k <= std::min(n - 1, t + window); ++k) {
    if (!used[k]) continue;
    sum += squared[k];
    ++count;
  }
  return count == 0 ? 0.0 : std::sqrt(sum / count);
}

// Frames inside a manoeuvre: the RMS of the measured tracked pelvises'
// (`used`) across-ray or along-ray residuals over +-maneuver_window frames
// exceeds its threshold; each such frame marks the frames within
// +-maneuver_spread.
std::vector<bool> ManeuverFrames(const std::vector<TrackedPelvis>& frames,
                                 const std::vector<bool>& used,
                                 const std::vector<Vector5>& smoothed,
                                 const Eigen::Vector2d& camera,
                                 const TrajectorySmootherOptions& options) {
  const int n = static_cast<int>(frames.size());
  std::vector<double> across_squared(n, 0.0), along_squared(n, 0.0);
  for (int t = 0; t < n; ++t) {
    if (!used[t]) continue;
    const Eigen::Vector2d measured = Horizontal(frames[t].pelvis_mm);
    const std::optional<Eigen::Vector2d> across = AcrossRay(measured, camera);
    if (!across) continue;
    const Eigen::Vector2d residual = measured - smoothed[t].head<2>();
    across_squared[t] = std::pow(across->dot(residual), 2);
    along_squared[t] = residual.squaredNorm() - across_squared[t];
  }
  const double across_limit = options.maneuver_threshold * options.across_ray_sd_mm;
  const double along_limit = options.maneuver_along_threshold * options.along_ray_sd_mm;
  std::vector<bool> marked(n, false);
  for (int t = 0; t < n; ++t) {
    if (WindowedRms(across_squared, used, t, options.maneuver_window) <= across_limit &&
        WindowedRms(along_squared, used, t, options.maneuver_window) <= along_limit) {
      continue;
    }
    for (int k = std::max(0, t - options.maneuver_spread);
         k <= std::min(n - 1, t + options.maneuver_spread); ++k) {
      marked[k] = true;
    }
  }
  return marked;
}

// The smoothed states under the default dynamics, except over the steps
// into frames 1..changing_frames - 1, which get the changing-pace ones: the
// manoeuvre passes, each of pace_iterations runs; the passes run, the
// manoeuvre frames and, when the pace change is tried (pace_change_min_gain
// finite), the last run's forward log-likelihood of the position
// measurements.
struct Solution {
  std::vector<Vector5> smoothed;
  std::vector<bool> maneuver;
  int passes = 0;
  double log_likelihood = 0;
};

Solution Solve(const std::vector<TrackedPelvis>& frames, const Eigen::Vector2d& camera, double dt,
               const TrajectoryStart& start, const TrajectorySmootherOptions& options,
               const std::vector<bool>& pelvis_used, size_t changing_frames) {
  Solution solution;
  solution.maneuver.assign(frames.size(), false);
  std::vector<bool>& maneuver = solution.maneuver;
  // No direction of travel is known before the first solution: the first
  // run is the plain smoother.
  std::vector<std::optional<Eigen::Vector2d>> directions(frames.size());
  double* log_likelihood =
      std::isfinite(options.pace_change_min_gain) ? &solution.log_likelihood : nullptr;
  for (int pass = 0; pass < options.max_passes; ++pass) {
    std::vector<double> acceleration_sd(frames.size()), pace_drift(frames.size());
    for (size_t t = 0; t < frames.size(); ++t) {
      acceleration_sd[t] =
          maneuver[t] ? options.maneuver_acceleration_sd_mm_s2 : options.acceleration_sd_mm_s2;
      pace_drift[t] = options.pace_drift_mm_s;
      if (t < changing_frames) {
        acceleration_sd[t] =
            std::max(acceleration_sd[t], options.pace_change_acceleration_sd_mm_s2);
        pace_drift[t] = std::max(pace_drift[t], options.pace_change_drift_mm_s);
      }
    }
    const int runs = std::isinf(options.speed_sd_mm_s) ? 1 : options.pace_iterations;
    for (int run = 0; run < runs; ++run) {
      solution.smoothed = RunSmoother(frames, camera, dt, start, options, acceleration_sd,
                                      pace_drift, directions, pelvis_used, log_likelihood);
      directions = TravelDirections(solution.smoothed, options);
    }
    ++solution.passes;
    std::vector<bool> marked =
        ManeuverFrames(frames, pelvis_used, solution.smoothed, camera, options);
    // Marks only grow: a frame once in a manoeuvre stays in it.
    for (size_t t = 0; t < marked.size(); ++t) marked[t] = marked[t] || maneuver[t];
    if (marked == maneuver || pass + 1 == options.max_passes) break;
    maneuver = std::move(marked);
  }
  return solution;
}

}  // namespace

bool TrajectorySmootherOptions::Check(std::string* error) const {
  const CheckFailure fail(error);
  auto positive = [](double x) { return x > 0 && std::isfinite(x); };
  if (!positive(along_ray_sd_mm) || !positive(across_ray_sd_mm) ||
      !positive(acceleration_sd_mm_s2) || !positive(maneuver_acceleration_sd_mm_s2)) {
    return fail("trajectory smoother: the measurement and acceleration sds must be positive");
  }
  if (!positive(maneuver_threshold) || !(maneuver_along_threshold > 0) || maneuver_window < 0 ||
      maneuver_spread < 0) {
    return fail(
        "trajectory smoother: maneuver_threshold must be positive, maneuver_along_threshold "
        "positive or infinite, the window and spread >= 0");
  }
  if (!(speed_sd_mm_s > 0) || !(pace_drift_mm_s >= 0) || !std::isfinite(pace_drift_mm_s) ||
      !(pace_min_speed_mm_s >= 0) || !std::isfinite(pace_min_speed_mm_s) || pace_iterations < 1) {
    return fail(
        "trajectory smoother: speed_sd_mm_s must be positive or infinite, pace_drift_mm_s and "
        "pace_min_speed_mm_s finite and >= 0, pace_iterations >= 1");
  }
  if (max_passes < 1) return fail("trajectory smoother: max_passes must be >= 1");
  if (!(pace_change_min_gain >= 0) || !positive(pace_change_acceleration_sd_mm_s2) ||
      !(pace_change_s >= 0) || !std::isfinite(pace_change_s) || !(pace_change_drift_mm_s >= 0) ||
      !std::isfinite(pace_change_drift_mm_s)) {
    return fail(
        "trajectory smoother: pace_change_min_gain must be >= 0 or infinite, "
        "pace_change_acceleration_sd_mm_s2 positive, pace_change_s and pace_change_drift_mm_s "
        "finite and >= 0");
  }
  if (!(placement_along_ray_sd_mm > 0) || !positive(placement_across_ray_sd_mm)) {
    return fail(
        "trajectory smoother: placement_along_ray_sd_mm must be positive or infinite, "
        "placement_across_ray_sd_mm positive");
  }
  if (!(box_along_ray_sd_mm > 0) || !positive(box_across_ray_sd_mm) || !(box_gate_sd > 0)) {
    return fail(
        "trajectory smoother: box_along_ray_sd_mm and box_gate_sd must be positive or infinite, "
        "box_across_ray_sd_mm positive");
  }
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
  const std::vector<bool> pelvis_used = PelvisMeasured(frames, camera, options);
  Solution solution = Solve(frames, camera, frame_interval_s, start, options, pelvis_used, 0);
  SmoothedTrajectory result;
  if (std::isfinite(options.pace_change_min_gain)) {
    TrajectoryStart loose = start;
    loose.velocity_sd_mm_s = std::max(start.velocity_sd_mm_s, start.velocity_mm_s.norm());
    const size_t changing_frames =
        static_cast<size_t>(std::lround(options.pace_change_s / frame_interval_s)) + 1;
    Solution alternative =
        Solve(frames, camera, frame_interval_s, loose, options, pelvis_used, changing_frames);
    result.pace_change_gain = alternative.log_likelihood - solution.log_likelihood;
    if (result.pace_change_gain > options.pace_change_min_gain) {
      solution = std::move(alternative);
      result.pace_change = true;
    }
  }
  const std::vector<Vector5>& smoothed = solution.smoothed;
  const std::vector<bool>& maneuver = solution.maneuver;
  result.passes = solution.passes;
  result.pelvis_mm.resize(frames.size());
  for (size_t t = 0; t < frames.size(); ++t) {
    result.pelvis_mm[t] = frames[t].pelvis_mm;
    result.pelvis_mm[t].x() = smoothed[t][0];
    result.pelvis_mm[t].z() = smoothed[t][1];
    if (!std::isinf(options.speed_sd_mm_s)) result.pace_mm_s.push_back(smoothed[t][kPaceRow]);
  }
  result.maneuver_frames = static_cast<int>(std::count(maneuver.begin(), maneuver.end(), true));
  result.placement_frames =
      static_cast<int>(std::count_if(frames.begin(), frames.end(), [&](const TrackedPelvis& frame) {
        return UsesPlacement(frame, options);
      }));
  for (size_t t = 0; t < frames.size(); ++t) {
    if (!UsesBox(frames[t], options)) continue;
    ++result.box_frames;
    if (!pelvis_used[t]) ++result.gated_frames;
  }
  return result;
}

}  // namespace llctrack
