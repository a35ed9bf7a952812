#include "llctrack/track/online_trajectory_filter.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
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
    walk.push_back(
        {Eigen::Vector3d(measured.x(), 950 + t, measured.y()), true, std::nullopt, std::nullopt});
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

// A weighted linear least-squares problem in `unknowns`, built term by term
// (normal equations), for the batch posteriors below.
struct LeastSquares {
  explicit LeastSquares(int unknowns)
      : normal(Eigen::MatrixXd::Zero(unknowns, unknowns)), rhs(Eigen::VectorXd::Zero(unknowns)) {}

  // The term (j u - value)' w (j u - value).
  void Add(const Eigen::MatrixXd& j, const Eigen::VectorXd& value, const Eigen::MatrixXd& w) {
    normal += j.transpose() * w * j;
    rhs += j.transpose() * w * value;
  }
  Eigen::VectorXd Solve() const { return normal.ldlt().solve(rhs); }

  Eigen::MatrixXd normal;
  Eigen::VectorXd rhs;
};

// The start's prior on x_0 = (position, velocity), the first 4 unknowns.
void AddStartPrior(const TrajectoryStart& start, LeastSquares* problem) {
  Eigen::MatrixXd j0 = Eigen::MatrixXd::Zero(4, problem->rhs.size());
  j0.leftCols(4).setIdentity();
  Eigen::Vector4d prior;
  prior << start.position_mm, start.velocity_mm_s;
  Eigen::Vector4d prior_var;
  prior_var << Eigen::Vector2d::Constant(std::pow(start.position_sd_mm, 2)),
      Eigen::Vector2d::Constant(std::pow(start.velocity_sd_mm_s, 2));
  problem->Add(j0, prior, prior_var.cwiseInverse().asDiagonal());
}

// The covariance of a horizontal measurement at `z` with sd `along` along
// the ray from the camera and `across` across it.
Eigen::Matrix2d RayNoise(const Eigen::Vector2d& z, double along, double across) {
  const Eigen::Vector2d ray = (z - Eigen::Vector2d(kCamera.x(), kCamera.z())).normalized();
  const Eigen::Vector2d a(-ray.y(), ray.x());
  return along * along * ray * ray.transpose() + across * across * a * a.transpose();
}

// Constant velocity over one frame: x_t = F x_{t-1} + G w_t.
Eigen::Matrix4d StepF() {
  Eigen::Matrix4d f = Eigen::Matrix4d::Identity();
  f(0, 2) = f(1, 3) = kDt;
  return f;
}
Eigen::Matrix<double, 4, 2> StepG() {
  Eigen::Matrix<double, 4, 2> g = Eigen::Matrix<double, 4, 2>::Zero();
  g(0, 0) = g(1, 1) = 0.5 * kDt * kDt;
  g(2, 0) = g(3, 1) = kDt;
  return g;
}

// The posterior mean of the last frame's position given frames 0..last,
// computed as one weighted least-squares problem over the first state and
// every step's acceleration (the filter's model, independently of its
// recursion): x_t = F x_{t-1} + G w_t, w_t ~ N(0, a^2 I).
Eigen::Vector2d BatchPosterior(const std::vector<TrackedPelvis>& walk, int last,
                               const TrajectoryStart& start, const OnlineFilterOptions& o) {
  const int unknowns = 4 + 2 * last;
  LeastSquares problem(unknowns);
  // Prior on x_0 and on each acceleration.
  AddStartPrior(start, &problem);
  for (int k = 0; k < last; ++k) {
    Eigen::MatrixXd jw = Eigen::MatrixXd::Zero(2, unknowns);
    jw.block(0, 4 + 2 * k, 2, 2).setIdentity();
    problem.Add(jw, Eigen::Vector2d::Zero(),
                Eigen::Matrix2d::Identity() / std::pow(o.acceleration_sd_mm_s2, 2));
  }
  // x_t as a linear map of the unknowns.
  Eigen::MatrixXd state = Eigen::MatrixXd::Zero(4, unknowns);
  state.leftCols(4).setIdentity();
  const Eigen::Matrix4d f = StepF();
  const Eigen::Matrix<double, 4, 2> g = StepG();
  for (int t = 0; t <= last; ++t) {
    if (t > 0) {
      state = (f * state).eval();
      state.block(0, 4 + 2 * (t - 1), 4, 2) += g;
    }
    const Eigen::Vector2d z(walk[t].pelvis_mm.x(), walk[t].pelvis_mm.z());
    problem.Add(state.topRows(2), z, RayNoise(z, o.along_ray_sd_mm, o.across_ray_sd_mm).inverse());
  }
  return (state * problem.Solve()).head<2>();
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

// A walk towards the camera at 1,700 mm/s whose tracked pelvis lags
// farther and farther along the ray (8 mm a frame, as a track that follows
// a slower prediction) with 15 / 40 mm of white noise across / along, and
// placements that do not drift, with 140 mm of noise along their ray and 40
// across (fixed seed).
struct DriftingWalk {
  std::vector<TrackedPelvis> tracked;
  std::vector<Eigen::Vector3d> placed;
  // Frame t's tracked pelvis with its placement.
  TrackedPelvis Placed(int t) const {
    TrackedPelvis frame = tracked[t];
    frame.placement_mm = placed[t];
    return frame;
  }
  std::vector<Eigen::Vector2d> truth;
  Eigen::Vector2d velocity = Eigen::Vector2d(300, 1673);  // 1,700 mm/s towards the camera
};

DriftingWalk MakeDriftingWalk(int frames) {
  DriftingWalk walk;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> unit(0.0, 1.0);
  const Eigen::Vector2d camera(kCamera.x(), kCamera.z());
  for (int t = 0; t < frames; ++t) {
    const Eigen::Vector2d truth = Eigen::Vector2d(-500, -2000) + walk.velocity * kDt * t;
    const Eigen::Vector2d ray = (truth - camera).normalized();
    const Eigen::Vector2d across(-ray.y(), ray.x());
    const Eigen::Vector2d tracked =
        truth + (8.0 * t + 40 * unit(rng)) * ray + 15 * unit(rng) * across;
    const Eigen::Vector2d placed = truth + 140 * unit(rng) * ray + 40 * unit(rng) * across;
    walk.truth.push_back(truth);
    walk.tracked.push_back(
        {Eigen::Vector3d(tracked.x(), 950, tracked.y()), true, std::nullopt, std::nullopt});
    walk.placed.emplace_back(placed.x(), 950, placed.y());
  }
  return walk;
}

TrajectoryStart TrainingPaceStart(const DriftingWalk& walk) {
  TrajectoryStart start;
  start.position_mm = walk.truth[0];
  start.position_sd_mm = 1.0;
  start.velocity_mm_s = walk.velocity.normalized() * 1300;  // the training mean, not the walker's
  start.velocity_sd_mm_s = 250.0;
  return start;
}

OnlineFilterOptions WithPlacements() {
  OnlineFilterOptions options;
  options.placement_along_ray_sd_mm = 140;
  options.placement_across_ray_sd_mm = 40;
  options.track_depth_drift_mm = 150;
  return options;
}

TEST(OnlineTrajectoryFilterTest, PlacementsAnchorATrackThatDrifts) {
  constexpr int kWalkFrames = 90;  // 3 s
  const DriftingWalk walk = MakeDriftingWalk(kWalkFrames);
  // Mean position error over the last second, and the filtered speed over
  // the last two.
  auto run = [&](const OnlineFilterOptions& options, bool placements, double* speed) {
    OnlineTrajectoryFilter filter(options, kCamera, kDt, TrainingPaceStart(walk));
    double error = 0;
    Eigen::Vector3d two_s_before = Eigen::Vector3d::Zero();
    for (int t = 0; t < kWalkFrames; ++t) {
      const Eigen::Vector3d out = filter.Filter(placements ? walk.Placed(t) : walk.tracked[t]);
      if (t == kWalkFrames - 61) two_s_before = out;
      if (t >= kWalkFrames - 30) {
        error += (Eigen::Vector2d(out.x(), out.z()) - walk.truth[t]).norm() / 30;
        if (t == kWalkFrames - 1) *speed = (out - two_s_before).norm() / 2;
      }
    }
    return error;
  };
  double speed_without, speed_with;
  const double without = run({}, false, &speed_without);
  const double with = run(WithPlacements(), true, &speed_with);
  EXPECT_GT(without, 500);  // the track's drift (8 mm x 60-90 frames), kept
  EXPECT_LT(with, 100);
  // The walker's pace, 1,700 mm/s: the track without placements is slower by
  // its drift (8 mm a frame, 240 mm/s).
  EXPECT_NEAR(speed_with, 1700, 100);
  EXPECT_GT(std::abs(speed_without - 1700), 150);
}

// The posterior mean of the last frame's position given the tracked pelvis
// and the placements of frames 0..last, as one weighted least-squares
// problem over the first state, every step's acceleration and every step of
// the track's depth error b (b_0 = 0; the model of the header, independently
// of the filter's recursion).
Eigen::Vector2d BatchPosteriorWithPlacements(const DriftingWalk& walk, int last,
                                             const TrajectoryStart& start,
                                             const OnlineFilterOptions& o) {
  const int unknowns = 4 + 3 * last;
  LeastSquares problem(unknowns);
  AddStartPrior(start, &problem);
  for (int k = 0; k < last; ++k) {
    Eigen::MatrixXd jw = Eigen::MatrixXd::Zero(3, unknowns);
    jw.block(0, 4 + 3 * k, 3, 3).setIdentity();
    Eigen::Vector3d var(std::pow(o.acceleration_sd_mm_s2, 2), std::pow(o.acceleration_sd_mm_s2, 2),
                        std::pow(o.track_depth_drift_mm, 2) * kDt);
    problem.Add(jw, Eigen::Vector3d::Zero(), var.cwiseInverse().asDiagonal());
  }
  const Eigen::Vector2d camera(kCamera.x(), kCamera.z());
  Eigen::MatrixXd state = Eigen::MatrixXd::Zero(4, unknowns);  // x_t
  state.leftCols(4).setIdentity();
  Eigen::MatrixXd depth_error = Eigen::MatrixXd::Zero(1, unknowns);  // b_t
  const Eigen::Matrix4d f = StepF();
  const Eigen::Matrix<double, 4, 2> g = StepG();
  for (int t = 0; t <= last; ++t) {
    if (t > 0) {
      state = (f * state).eval();
      state.block(0, 4 + 3 * (t - 1), 4, 2) += g;
      depth_error(0, 4 + 3 * (t - 1) + 2) = 1;
    }
    const Eigen::Vector2d z(walk.tracked[t].pelvis_mm.x(), walk.tracked[t].pelvis_mm.z());
    const Eigen::Vector2d ray = (z - camera).normalized();
    problem.Add(state.topRows(2) + ray * depth_error, z,
                RayNoise(z, o.along_ray_sd_mm, o.across_ray_sd_mm).inverse());
    const Eigen::Vector2d q(walk.placed[t].x(), walk.placed[t].z());
    problem.Add(state.topRows(2), q,
                RayNoise(q, o.placement_along_ray_sd_mm, o.placement_across_ray_sd_mm).inverse());
  }
  return (state * problem.Solve()).head<2>();
}

TEST(OnlineTrajectoryFilterTest, WithPlacementsEachFrameIsThePosteriorGivenTheFramesUpToIt) {
  const DriftingWalk walk = MakeDriftingWalk(30);
  const OnlineFilterOptions options = WithPlacements();
  const TrajectoryStart start = TrainingPaceStart(walk);
  OnlineTrajectoryFilter filter(options, kCamera, kDt, start);
  for (int t = 0; t < 30; ++t) {
    const Eigen::Vector3d filtered = filter.Filter(walk.Placed(t));
    const Eigen::Vector2d batch = BatchPosteriorWithPlacements(walk, t, start, options);
    EXPECT_NEAR(filtered.x(), batch.x(), 1e-6) << t;
    EXPECT_NEAR(filtered.z(), batch.y(), 1e-6) << t;
  }
}

TEST(OnlineTrajectoryFilterTest, PredictIsTheNextFramesPriorMean) {
  const DriftingWalk walk = MakeDriftingWalk(12);
  OnlineTrajectoryFilter filter(WithPlacements(), kCamera, kDt, TrainingPaceStart(walk));
  EXPECT_EQ(filter.Predict().position_mm, walk.truth[0]);  // the start
  for (int t = 0; t < 11; ++t) filter.Filter(walk.Placed(t));
  const OnlineTrajectoryFilter::Prediction prediction = filter.Predict();
  // An unmeasured frame's estimate is the prediction alone.
  TrackedPelvis absent = walk.Placed(11);
  absent.measured = false;
  const Eigen::Vector3d predicted = filter.Filter(absent);
  EXPECT_NEAR(prediction.position_mm.x(), predicted.x(), 1e-9);
  EXPECT_NEAR(prediction.position_mm.y(), predicted.z(), 1e-9);
  EXPECT_GT(prediction.covariance_mm2.determinant(), 0);
}

TEST(OnlineTrajectoryFilterTest, PredictedDepthPriorIsTheDistanceAndItsAlongRaySd) {
  // Straight ahead of the camera (along +z), 4 m away horizontally, 500 mm
  // below it: the distance's gradient is (0, 4000 / d) in (x, z).
  OnlineTrajectoryFilter::Prediction prediction;
  prediction.position_mm = Eigen::Vector2d(0, 4000);
  prediction.covariance_mm2 = Eigen::Vector2d(90 * 90, 120 * 120).asDiagonal();
  const Eigen::Vector3d camera(0, 1500, 0);
  const DepthPrior prior = PredictedDepthPrior(prediction, camera, 1000, 50);
  const double d = std::hypot(4000.0, 500.0);
  EXPECT_NEAR(prior.distance_mm, d, 1e-9);
  EXPECT_NEAR(prior.sd_mm, std::sqrt(std::pow(120 * 4000 / d, 2) + 50 * 50), 1e-9);
  EXPECT_EQ(prior.camera_center_mm, camera);
}

TEST(OnlineTrajectoryFilterTest, BadOptionsThrow) {
  OnlineFilterOptions options;
  options.along_ray_sd_mm = 0;
  EXPECT_THROW(OnlineTrajectoryFilter(options, kCamera, kDt, TrajectoryStart()), Error);
  options = {};
  options.pace_drift_mm_s = -1;
  EXPECT_THROW(OnlineTrajectoryFilter(options, kCamera, kDt, TrajectoryStart()), Error);
  options = {};
  options.placement_along_ray_sd_mm = 0;
  EXPECT_THROW(OnlineTrajectoryFilter(options, kCamera, kDt, TrajectoryStart()), Error);
  options = {};
  options.track_depth_drift_mm = std::numeric_limits<double>::infinity();
  EXPECT_THROW(OnlineTrajectoryFilter(options, kCamera, kDt, TrajectoryStart()), Error);
  options = {};
  options.feedback_floor_sd_mm = -1;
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
