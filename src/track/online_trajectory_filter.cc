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
  mean_ << start.position_mm, start.velocity_mm_s, start.velocity_mm_s.norm();
  covariance_ = Matrix5::Zero();
  covariance_.diagonal() << Eigen::Vector2d::Constant(start.position_sd_mm).array().square(),
      Eigen::Vector3d::Constant(start.velocity_sd_mm_s).array().square();
}

Eigen::Vector3d OnlineTrajectoryFilter::Filter(const TrackedPelvis& frame) {
  LLCTRACK_CHECK(frame.pelvis_mm.allFinite()) << "frame " << frames_ << ": non-finite pelvis";
  if (frames_++ > 0) {
    // Constant velocity over dt_ (the pace stays), white acceleration noise
    // integrated over dt_ and the pace's random walk.
    Matrix5 transition = Matrix5::Identity();
    transition(0, 2) = transition(1, 3) = dt_;
    Eigen::Matrix<double, 5, 2> g = Eigen::Matrix<double, 5, 2>::Zero();
    g(0, 0) = g(1, 1) = 0.5 * dt_ * dt_;
    g(2, 0) = g(3, 1) = dt_;
    const double a = options_.acceleration_sd_mm_s2;
    Matrix5 noise = a * a * g * g.transpose();
    noise(kPaceRow, kPaceRow) = options_.pace_drift_mm_s * options_.pace_drift_mm_s * dt_;
    mean_ = transition * mean_;
    covariance_ = transition * covariance_ * transition.transpose() + noise;
  }
  // The Kalman update by a linear measurement h x = measured of covariance
  // `noise`, in Joseph form (stays symmetric positive definite).
  auto update = [this](const auto& h, const auto& measured, const auto& noise) {
    const auto innovation_covariance = (h * covariance_ * h.transpose() + noise).eval();
    const auto gain = (covariance_ * h.transpose() * innovation_covariance.inverse()).eval();
    mean_ += gain * (measured - h * mean_);
    const Matrix5 i_kh = Matrix5::Identity() - gain * h;
    covariance_ = i_kh * covariance_ * i_kh.transpose() + gain * noise * gain.transpose();
  };
  if (frame.measured) {
    const Eigen::Vector2d measured(frame.pelvis_mm.x(), frame.pelvis_mm.z());
    const double along = options_.along_ray_sd_mm * options_.along_ray_sd_mm;
    Eigen::Matrix2d noise = along * Eigen::Matrix2d::Identity();
    const Eigen::Vector2d offset = measured - camera_;
    if (offset.norm() >= 1e-9) {
      // along * ray ray^T + across * a a^T, a across the ray.
      const Eigen::Vector2d ray = offset.normalized();
      const Eigen::Vector2d across_ray(-ray.y(), ray.x());
      const Eigen::Matrix2d projection = across_ray * across_ray.transpose();
      const double across = options_.across_ray_sd_mm * options_.across_ray_sd_mm;
      noise = along * (Eigen::Matrix2d::Identity() - projection) + across * projection;
    }
    Eigen::Matrix<double, 2, 5> h = Eigen::Matrix<double, 2, 5>::Zero();
    h(0, 0) = h(1, 1) = 1;
    update(h, measured, noise);
  }
  const Eigen::Vector2d velocity = mean_.segment<2>(2);
  if (!std::isinf(options_.speed_sd_mm_s) && velocity.norm() >= options_.pace_min_speed_mm_s) {
    // 0 = u . v - pace along the filtered direction u.
    const Eigen::Vector2d direction = velocity.normalized();
    Eigen::Matrix<double, 1, 5> h = Eigen::Matrix<double, 1, 5>::Zero();
    h(0, 2) = direction.x();
    h(0, 3) = direction.y();
    h(0, kPaceRow) = -1;
    update(h, Eigen::Matrix<double, 1, 1>::Zero(),
           Eigen::Matrix<double, 1, 1>::Constant(options_.speed_sd_mm_s * options_.speed_sd_mm_s));
  }
  return Eigen::Vector3d(mean_[0], frame.pelvis_mm.y(), mean_[1]);
}

}  // namespace llctrack
