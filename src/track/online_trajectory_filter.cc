#include "llctrack/track/online_trajectory_filter.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "llctrack/util/check_failure.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

constexpr int kPaceRow = 4;
constexpr int kDepthErrorRow = 5;

// The noise of a horizontal position measured at `measured` with sd `along`
// along the horizontal ray from `camera` through it and `across` across.
Eigen::Matrix2d RayNoise(const Eigen::Vector2d& measured, const Eigen::Vector2d& camera,
                         double along_sd, double across_sd) {
  const double along = along_sd * along_sd;
  const Eigen::Vector2d offset = measured - camera;
  if (offset.norm() < 1e-9) return along * Eigen::Matrix2d::Identity();
  // along * ray ray^T + across * a a^T, a across the ray.
  const Eigen::Vector2d ray = offset.normalized();
  const Eigen::Vector2d across_ray(-ray.y(), ray.x());
  const Eigen::Matrix2d projection = across_ray * across_ray.transpose();
  return along * (Eigen::Matrix2d::Identity() - projection) + across_sd * across_sd * projection;
}

}  // namespace

bool OnlineFilterOptions::Check(std::string* error) const {
  const CheckFailure fail(error);
  auto positive = [](double x) { return x > 0 && std::isfinite(x); };
  if (!positive(along_ray_sd_mm) || !positive(across_ray_sd_mm) ||
      !positive(acceleration_sd_mm_s2)) {
    return fail("online trajectory filter: the measurement and acceleration sds must be positive");
  }
  if (!(speed_sd_mm_s > 0) || !(pace_drift_mm_s >= 0) || !std::isfinite(pace_drift_mm_s) ||
      !(pace_min_speed_mm_s >= 0) || !std::isfinite(pace_min_speed_mm_s)) {
    return fail(
        "online trajectory filter: speed_sd_mm_s must be positive or infinite, pace_drift_mm_s "
        "and pace_min_speed_mm_s finite and >= 0");
  }
  if (!(placement_along_ray_sd_mm > 0) || !positive(placement_across_ray_sd_mm) ||
      !(track_depth_drift_mm >= 0) || !std::isfinite(track_depth_drift_mm) ||
      !(feedback_floor_sd_mm > 0)) {
    return fail(
        "online trajectory filter: placement_along_ray_sd_mm and feedback_floor_sd_mm must be "
        "positive or infinite, placement_across_ray_sd_mm positive, track_depth_drift_mm finite "
        "and >= 0");
  }
  return true;
}

TrajectoryStart WalkStart(const Eigen::Vector3d& pelvis_mm, double heading_rad,
                          const GlobalDynamics& dynamics, bool known) {
  TrajectoryStart start;
  start.position_mm = Eigen::Vector2d(pelvis_mm.x(), pelvis_mm.z());
  start.position_sd_mm = known ? kKnownStartSdMm : kUnknownStartSdMm;
  const Eigen::VectorXd mean = dynamics.MeanMotion();
  const Eigen::Vector3d velocity =
      HeadingRotation(heading_rad) * Eigen::Vector3d(mean[0], 0, mean[2]);
  start.velocity_mm_s = Eigen::Vector2d(velocity.x(), velocity.z());
  start.velocity_sd_mm_s =
      std::max(dynamics.components()[0].StationarySd(), dynamics.components()[2].StationarySd());
  return start;
}

OnlineTrajectoryFilter::OnlineTrajectoryFilter(const OnlineFilterOptions& options,
                                               const Eigen::Vector3d& camera_center_mm,
                                               double frame_interval_s,
                                               const TrajectoryStart& start)
    : options_(options),
      camera_(camera_center_mm.x(), camera_center_mm.z()),
      dt_(frame_interval_s) {
  std::string error;
  if (!options.Check(&error)) throw Error(error);
  LLCTRACK_CHECK(frame_interval_s > 0 && std::isfinite(frame_interval_s));
  LLCTRACK_CHECK(start.position_sd_mm > 0 && start.velocity_sd_mm_s > 0);
  mean_ << start.position_mm, start.velocity_mm_s, start.velocity_mm_s.norm(), 0.0;
  covariance_ = Matrix6::Zero();
  covariance_.diagonal() << Eigen::Vector2d::Constant(start.position_sd_mm).array().square(),
      Eigen::Vector3d::Constant(start.velocity_sd_mm_s).array().square(), 0.0;
}

void OnlineTrajectoryFilter::Transition(Matrix6* transition, Matrix6* noise) const {
  // Constant velocity over dt_ (the pace and b stay), white acceleration
  // noise integrated over dt_ and the pace's and b's random walks.
  *transition = Matrix6::Identity();
  (*transition)(0, 2) = (*transition)(1, 3) = dt_;
  Eigen::Matrix<double, 6, 2> g = Eigen::Matrix<double, 6, 2>::Zero();
  g(0, 0) = g(1, 1) = 0.5 * dt_ * dt_;
  g(2, 0) = g(3, 1) = dt_;
  const double a = options_.acceleration_sd_mm_s2;
  *noise = a * a * g * g.transpose();
  (*noise)(kPaceRow, kPaceRow) = options_.pace_drift_mm_s * options_.pace_drift_mm_s * dt_;
  if (options_.uses_placements()) {
    (*noise)(kDepthErrorRow, kDepthErrorRow) =
        options_.track_depth_drift_mm * options_.track_depth_drift_mm * dt_;
  }
}

OnlineTrajectoryFilter::Prediction OnlineTrajectoryFilter::Predict() const {
  if (frames_ == 0) return {mean_.head<2>(), covariance_.topLeftCorner<2, 2>()};
  Matrix6 transition, noise;
  Transition(&transition, &noise);
  const Vector6 mean = transition * mean_;
  const Matrix6 covariance = transition * covariance_ * transition.transpose() + noise;
  return {mean.head<2>(), covariance.topLeftCorner<2, 2>()};
}

DepthPrior PredictedDepthPrior(const OnlineTrajectoryFilter::Prediction& prediction,
                               const Eigen::Vector3d& camera_center_mm, double height_mm,
                               double floor_sd_mm) {
  LLCTRACK_CHECK(floor_sd_mm > 0 && std::isfinite(floor_sd_mm));
  const Eigen::Vector3d pelvis(prediction.position_mm.x(), height_mm, prediction.position_mm.y());
  const Eigen::Vector3d offset = pelvis - camera_center_mm;
  DepthPrior prior;
  prior.camera_center_mm = camera_center_mm;
  prior.distance_mm = offset.norm();
  const double variance =
      prior.distance_mm > 1e-9
          ? [&] {
              const Eigen::Vector2d g = Eigen::Vector2d(offset.x(), offset.z()) / prior.distance_mm;
              return g.dot(prediction.covariance_mm2 * g);
            }()
          : prediction.covariance_mm2.trace();
  prior.sd_mm = std::sqrt(std::max(variance, 0.0) + floor_sd_mm * floor_sd_mm);
  return prior;
}

Eigen::Vector3d OnlineTrajectoryFilter::Filter(const TrackedPelvis& frame) {
  const std::optional<Eigen::Vector3d>& placement = frame.placement_mm;
  LLCTRACK_CHECK(frame.pelvis_mm.allFinite()) << "frame " << frames_ << ": non-finite pelvis";
  if (frames_++ > 0) {
    Matrix6 transition, noise;
    Transition(&transition, &noise);
    mean_ = transition * mean_;
    covariance_ = transition * covariance_ * transition.transpose() + noise;
  }
  // The Kalman update by a linear measurement h x = measured of covariance
  // `noise`, in Joseph form (stays symmetric positive definite).
  auto update = [this](const auto& h, const auto& measured, const auto& noise) {
    const auto innovation_covariance = (h * covariance_ * h.transpose() + noise).eval();
    const auto gain = (covariance_ * h.transpose() * innovation_covariance.inverse()).eval();
    mean_ += gain * (measured - h * mean_);
    const Matrix6 i_kh = Matrix6::Identity() - gain * h;
    covariance_ = i_kh * covariance_ * i_kh.transpose() + gain * noise * gain.transpose();
  };
  if (frame.measured) {
    const Eigen::Vector2d measured(frame.pelvis_mm.x(), frame.pelvis_mm.z());
    Eigen::Matrix<double, 2, 6> h = Eigen::Matrix<double, 2, 6>::Zero();
    h(0, 0) = h(1, 1) = 1;
    const Eigen::Vector2d offset = measured - camera_;
    if (options_.uses_placements() && options_.track_depth_drift_mm > 0 && offset.norm() >= 1e-9) {
      h.col(kDepthErrorRow) = offset.normalized();  // + b along the ray
    }
    update(h, measured,
           RayNoise(measured, camera_, options_.along_ray_sd_mm, options_.across_ray_sd_mm));
    if (options_.uses_placements() && placement && placement->allFinite()) {
      const Eigen::Vector2d placed(placement->x(), placement->z());
      Eigen::Matrix<double, 2, 6> hp = Eigen::Matrix<double, 2, 6>::Zero();
      hp(0, 0) = hp(1, 1) = 1;
      update(hp, placed,
             RayNoise(placed, camera_, options_.placement_along_ray_sd_mm,
                      options_.placement_across_ray_sd_mm));
    }
  }
  const Eigen::Vector2d velocity = mean_.segment<2>(2);
  if (!std::isinf(options_.speed_sd_mm_s) && velocity.norm() >= options_.pace_min_speed_mm_s) {
    // 0 = u . v - pace along the filtered direction u.
    const Eigen::Vector2d direction = velocity.normalized();
    Eigen::Matrix<double, 1, 6> h = Eigen::Matrix<double, 1, 6>::Zero();
    h(0, 2) = direction.x();
    h(0, 3) = direction.y();
    h(0, kPaceRow) = -1;
    update(h, Eigen::Matrix<double, 1, 1>::Zero(),
           Eigen::Matrix<double, 1, 1>::Constant(options_.speed_sd_mm_s * options_.speed_sd_mm_s));
  }
  return Eigen::Vector3d(mean_[0], frame.pelvis_mm.y(), mean_[1]);
}

}  // namespace llctrack
