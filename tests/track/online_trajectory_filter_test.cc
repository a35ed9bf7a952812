#include "llctrack/track/online_trajectory_filter.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <vector>

#include "llctrack/util/error.h"
#include "toy_problem.h"

namespace llctrack {
namespace {

constexpr double kDt = 1.0 / 30;
const Eigen::Vector3d kCamera(0, 1500, 6000);

// A straight walk at 1,400 mm/s, measured with noise of 15 mm across the
// ray and 150 mm along it (fixed seed).
std::vector<TrackedPelvis> NoisyWalk(int frames, Eigen::Vector2d* velocity) {
  *velocity = Eigen::Vector2d(600, -1265);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> unit(0.0, 1.0);
  std::vector<TrackedPelvis> walk;
  for (int t = 0; t < frames; ++t) {
    const Eigen::Vector2d truth = Eigen::Vector2d(-500, 0) + *velocity * kDt * t;
    const Eigen::Vector2d ray = (truth - Eigen::Vector2d(kCamera.x(), kCamera.z())).normalized();
    const Eigen::Vector2d across(-ray.y(), ray.x());
    const Eigen::Vector2d measured = truth + 150 * unit(rng) * ray + 15 * unit(rng) * across;
    walk.push_back({Eigen::Vector3d(measured.x(), 950 + t, measured.y()), true});
  }
  return walk;
}

TrajectoryStart KnownStart(const Eigen::Vector2d& velocity) {
  TrajectoryStart start;
  start.position_mm = Eigen::Vector2d(-500, 0);
  start.position_sd_mm = 1.0;
  start.velocity_mm_s = velocity + Eigen::Vector2d(100, 50);  // a little off
  start.velocity_sd_mm_s = 250.0;
  return start;
}

// The posterior mean of the last frame's position given frames 0..last,
// computed as one weighted least-squares problem over the first state and
// every step's acceleration (the filter's model, independently of its
// recursion): x_t = F x_{t-1} + G w_t, w_t ~ N(0, a^2 I).
Eigen::Vector2d BatchPosterior(const std::vector<TrackedPelvis>& walk, int last,
                               const TrajectoryStart& start, const OnlineFilterOptions& o) {
  const int unknowns = 4 + 2 * last;
  Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(unknowns, unknowns);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(unknowns);
  auto add = [&](const Eigen::MatrixXd& j, const Eigen::VectorXd& value, const Eigen::MatrixXd& w) {
    normal += j.transpose() * w * j;
    rhs += j.transpose() * w * value;
  };
  // Prior on x_0 and on each acceleration.
  Eigen::MatrixXd j0 = Eigen::MatrixXd::Zero(4, unknowns);
  j0.leftCols(4).setIdentity();
  Eigen::Vector4d prior;
  prior << start.position_mm, start.velocity_mm_s;
  Eigen::Vector4d prior_var;
  prior_var << Eigen::Vector2d::Constant(std::pow(start.position_sd_mm, 2)),
      Eigen::Vector2d::Constant(std::pow(start.velocity_sd_mm_s, 2));
  add(j0, prior, prior_var.cwiseInverse().asDiagonal());
  for (int k = 0; k < last; ++k) {
    Eigen::MatrixXd jw = Eigen::MatrixXd::Zero(2, unknowns);
    jw.block(0, 4 + 2 * k, 2, 2).setIdentity();
    add(jw, Eigen::Vector2d::Zero(),
        Eigen::Matrix2d::Identity() / std::pow(o.acceleration_sd_mm_s2, 2));
  }
  // x_t as a linear map of the unknowns.
  Eigen::MatrixXd state = Eigen::MatrixXd::Zero(4, unknowns);
  state.leftCols(4).setIdentity();
  Eigen::Matrix4d f = Eigen::Matrix4d::Identity();
  f(0, 2) = f(1, 3) = kDt;
  Eigen::Matrix<double, 4, 2> g = Eigen::Matrix<double, 4, 2>::Zero();
  g(0, 0) = g(1, 1) = 0.5 * kDt * kDt;
  g(2, 0) = g(3, 1) = kDt;
  for (int t = 0; t <= last; ++t) {
    if (t > 0) {
      state = (f * state).eval();
      state.block(0, 4 + 2 * (t - 1), 4, 2) += g;
    }
    const Eigen::Vector2d z(walk[t].pelvis_mm.x(), walk[t].pelvis_mm.z());
    const Eigen::Vector2d ray = (z - Eigen::Vector2d(kCamera.x(), kCamera.z())).normalized();
    const Eigen::Vector2d across(-ray.y(), ray.x());
    const Eigen::Matrix2d cov = std::pow(o.along_ray_sd_mm, 2) * ray * ray.transpose() +
                                std::pow(o.across_ray_sd_mm, 2) * across * across.transpose();
    add(state.topRows(2), z, cov.inverse());
  }
  const Eigen::VectorXd solution = normal.ldlt().solve(rhs);
  return (state * solution).head<2>();
}

TEST(OnlineTrajectoryFilterTest, EachFrameIsThePosteriorGivenTheFramesUpToIt) {
  Eigen::Vector2d velocity;
  const std::vector<TrackedPelvis> walk = NoisyWalk(40, &velocity);
  const OnlineFilterOptions options;  // the pace off
  OnlineTrajectoryFilter filter(options, kCamera, kDt, KnownStart(velocity));
  for (int t = 0; t < static_cast<int>(walk.size()); ++t) {
    const Eigen::Vector3d filtered = filter.Filter(walk[t]);
    const Eigen::Vector2d batch = BatchPosterior(walk, t, KnownStart(velocity), options);
    EXPECT_NEAR(filtered.x(), batch.x(), 1e-6) << t;
    EXPECT_NEAR(filtered.z(), batch.y(), 1e-6) << t;
    EXPECT_EQ(filtered.y(), walk[t].pelvis_mm.y()) << t;  // the height as tracked
  }
}

TEST(OnlineTrajectoryFilterTest, CutsTheAlongRayNoise) {
  Eigen::Vector2d velocity;
  const std::vector<TrackedPelvis> walk = NoisyWalk(90, &velocity);
  OnlineTrajectoryFilter filter({}, kCamera, kDt, KnownStart(velocity));
  double raw = 0, filtered = 0;
  for (int t = 0; t < static_cast<int>(walk.size()); ++t) {
    const Eigen::Vector2d truth = Eigen::Vector2d(-500, 0) + velocity * kDt * t;
    const Eigen::Vector3d out = filter.Filter(walk[t]);
    raw += (Eigen::Vector2d(walk[t].pelvis_mm.x(), walk[t].pelvis_mm.z()) - truth).norm();
    filtered += (Eigen::Vector2d(out.x(), out.z()) - truth).norm();
  }
  EXPECT_LT(filtered, 0.6 * raw);
}

TEST(OnlineTrajectoryFilterTest, AnUnmeasuredFrameOnlyPredicts) {
  Eigen::Vector2d velocity;
  std::vector<TrackedPelvis> walk = NoisyWalk(10, &velocity);
  OnlineTrajectoryFilter filter({}, kCamera, kDt, KnownStart(velocity));
  Eigen::Vector3d before;
  for (int t = 0; t < 9; ++t) before = filter.Filter(walk[t]);
  OnlineTrajectoryFilter copy = filter;
  TrackedPelvis absent = walk[9];
  absent.measured = false;
  const Eigen::Vector3d predicted = filter.Filter(absent);
  absent.pelvis_mm += Eigen::Vector3d(5000, 0, 5000);  // an unmeasured frame's pelvis is not read
  EXPECT_EQ(copy.Filter(absent).x(), predicted.x());
  // The prediction moves on from the last estimate at about the walk's speed.
  const double step = (predicted - before).norm() / kDt;
  EXPECT_NEAR(step, velocity.norm(), 300.0);
}

TEST(OnlineTrajectoryFilterTest, BadOptionsThrow) {
  OnlineFilterOptions options;
  options.along_ray_sd_mm = 0;
  EXPECT_THROW(OnlineTrajectoryFilter(options, kCamera, kDt, TrajectoryStart()), Error);
  options = {};
  options.pace_drift_mm_s = -1;
  EXPECT_THROW(OnlineTrajectoryFilter(options, kCamera, kDt, TrajectoryStart()), Error);
}

TEST(OnlineTrajectoryFilterTest, WalkStartFollowsTheHeading) {
  const GlobalDynamics dynamics = testing::ToyWalkerDynamics(kDt);  // 1,300 mm/s along +z
  const TrajectoryStart start = WalkStart(Eigen::Vector3d(10, 900, 20), M_PI / 2, dynamics, true);
  EXPECT_EQ(start.position_mm, Eigen::Vector2d(10, 20));
  EXPECT_EQ(start.position_sd_mm, 1.0);
  EXPECT_NEAR(start.velocity_mm_s.x(), 1300, 1e-9);
  EXPECT_NEAR(start.velocity_mm_s.y(), 0, 1e-9);
  EXPECT_EQ(WalkStart(Eigen::Vector3d::Zero(), 0, dynamics, false).position_sd_mm, 1e4);
}

}  // namespace
}  // namespace llctrack
