#include "llctrack/track/trajectory_smoother.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "llctrack/util/error.h"
#include "smoother_test_walk.h"

namespace llctrack {
namespace {

using testing::kDt;
using testing::KnownStart;
using testing::MeanHorizontalDistance;
using testing::Observe;
using testing::ObserveTrack;
using testing::StartAt;
using testing::TruePelvis;

double MeanHorizontalError(const std::vector<Eigen::Vector3d>& estimate) {
  double total = 0;
  for (size_t f = 0; f < estimate.size(); ++f) {
    const Eigen::Vector3d d = estimate[f] - TruePelvis(static_cast<int>(f));
    total += std::hypot(d.x(), d.z());
  }
  return total / estimate.size();
}

TEST(TrajectorySmootherTest, RecoversDepthFromBearingsOfAStraightWalk) {
  const std::vector<TrackedPelvis> observed = Observe(100, 150, 10, 1);
  std::vector<Eigen::Vector3d> raw;
  for (const TrackedPelvis& p : observed) raw.push_back(p.pelvis_mm);
  TrajectorySmootherOptions options;
  options.along_ray_sd_mm = 150;
  options.across_ray_sd_mm = 10;
  const std::vector<Eigen::Vector3d> smoothed =
      SmoothPelvisTrajectory(observed, Eigen::Vector3d::Zero(), kDt, KnownStart(), options)
          .pelvis_mm;
  ASSERT_EQ(smoothed.size(), observed.size());
  // Raw: ~120 mm (the along-ray noise); smoothed: a few mm.
  EXPECT_GT(MeanHorizontalError(raw), 80);
  EXPECT_LT(MeanHorizontalError(smoothed), 20);
  for (size_t f = 0; f < smoothed.size(); ++f) {
    EXPECT_EQ(smoothed[f].y(), observed[f].pelvis_mm.y()) << "the height stays as tracked";
  }
}

// The posterior mean of every frame's horizontal position under the
// smoother's linear-Gaussian model without pace or manoeuvres, computed
// independently by conditioning the joint Gaussian of all states and
// measurements (no recursion): the tracked pelvis of each measured frame
// and, with `options.uses_placements()`, its placement.
std::vector<Eigen::Vector2d> BatchPosterior(const std::vector<TrackedPelvis>& observed,
                                            const Eigen::Vector3d& camera,
                                            const TrajectoryStart& start,
                                            const TrajectorySmootherOptions& options) {
  const int n = static_cast<int>(observed.size());
  Eigen::Matrix4d f = Eigen::Matrix4d::Identity();
  f(0, 2) = f(1, 3) = kDt;
  Eigen::Matrix<double, 4, 2> g = Eigen::Matrix<double, 4, 2>::Zero();
  g(0, 0) = g(1, 1) = 0.5 * kDt * kDt;
  g(2, 0) = g(3, 1) = kDt;
  const double a = options.acceleration_sd_mm_s2;
  const Eigen::Matrix4d q = a * a * g * g.transpose();
  Eigen::Vector4d m0;
  m0 << start.position_mm, start.velocity_mm_s;
  Eigen::Matrix4d p0 = Eigen::Matrix4d::Zero();
  p0.diagonal() << Eigen::Vector2d::Constant(start.position_sd_mm).array().square(),
      Eigen::Vector2d::Constant(start.velocity_sd_mm_s).array().square();
  // Power[t] = F^t; state covariance Cov(x_t, x_s) from x_t = F^t x_0 + sum_k F^(t-k) w_k.
  std::vector<Eigen::Matrix4d> power(n, Eigen::Matrix4d::Identity());
  for (int t = 1; t < n; ++t) power[t] = f * power[t - 1];
  Eigen::MatrixXd cov(4 * n, 4 * n);
  for (int t = 0; t < n; ++t) {
    for (int s = 0; s < n; ++s) {
      Eigen::Matrix4d c = power[t] * p0 * power[s].transpose();
      for (int k = 1; k <= std::min(t, s); ++k) c += power[t - k] * q * power[s - k].transpose();
      cov.block<4, 4>(4 * t, 4 * s) = c;
    }
  }
  // Each measurement: the frame it measures, the point, and its sds.
  struct Measurement {
    int frame;
    Eigen::Vector3d point;
    double along, across;
  };
  std::vector<Measurement> measurements;
  for (int t = 0; t < n; ++t) {
    if (!observed[t].measured) continue;
    measurements.push_back(
        {t, observed[t].pelvis_mm, options.along_ray_sd_mm, options.across_ray_sd_mm});
    if (options.uses_placements() && observed[t].placement_mm) {
      measurements.push_back({t, *observed[t].placement_mm, options.placement_along_ray_sd_mm,
                              options.placement_across_ray_sd_mm});
    }
  }
  const int m = static_cast<int>(measurements.size());
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(2 * m, 4 * n);
  Eigen::MatrixXd r = Eigen::MatrixXd::Zero(2 * m, 2 * m);
  Eigen::VectorXd z(2 * m), mean(4 * n);
  for (int t = 0; t < n; ++t) mean.segment<4>(4 * t) = power[t] * m0;
  for (int i = 0; i < m; ++i) {
    const Measurement& k = measurements[i];
    z.segment<2>(2 * i) << k.point.x(), k.point.z();
    h(2 * i, 4 * k.frame) = h(2 * i + 1, 4 * k.frame + 1) = 1;
    const Eigen::Vector2d ray =
        Eigen::Vector2d(k.point.x() - camera.x(), k.point.z() - camera.z()).normalized();
    const Eigen::Vector2d across(-ray.y(), ray.x());
    r.block<2, 2>(2 * i, 2 * i) = k.along * k.along * ray * ray.transpose() +
                                  k.across * k.across * across * across.transpose();
  }
  const Eigen::MatrixXd szz = h * cov * h.transpose() + r;
  const Eigen::VectorXd posterior = mean + cov * h.transpose() * szz.ldlt().solve(z - h * mean);
  std::vector<Eigen::Vector2d> positions(n);
  for (int t = 0; t < n; ++t) positions[t] = posterior.segment<2>(4 * t);
  return positions;
}

// The plain smoother (one pass, no pace, no placements): no manoeuvre
// detection.
TrajectorySmootherOptions PlainSmoother() {
  TrajectorySmootherOptions options;
  options.placement_along_ray_sd_mm = std::numeric_limits<double>::infinity();
  options.along_ray_sd_mm = 120;
  options.across_ray_sd_mm = 20;
  options.acceleration_sd_mm_s2 = 500;
  options.max_passes = 1;
  options.speed_sd_mm_s = std::numeric_limits<double>::infinity();
  return options;
}

void ExpectSmoothedIsBatchPosterior(const std::vector<TrackedPelvis>& observed,
                                    const TrajectorySmootherOptions& options) {
  TrajectoryStart start = KnownStart();
  start.position_sd_mm = 30;
  const Eigen::Vector3d camera(-500, 1400, 200);
  const std::vector<Eigen::Vector3d> smoothed =
      SmoothPelvisTrajectory(observed, camera, kDt, start, options).pelvis_mm;
  const std::vector<Eigen::Vector2d> posterior = BatchPosterior(observed, camera, start, options);
  ASSERT_EQ(smoothed.size(), posterior.size());
  for (size_t t = 0; t < smoothed.size(); ++t) {
    EXPECT_NEAR(smoothed[t].x(), posterior[t].x(), 1e-6) << t;
    EXPECT_NEAR(smoothed[t].z(), posterior[t].y(), 1e-6) << t;
  }
}

// The smoother's result is the posterior mean of a linear-Gaussian model.
TEST(TrajectorySmootherTest, EqualsGaussianConditioningOnAllFrames) {
  std::vector<TrackedPelvis> observed = Observe(9, 120, 20, 7);
  observed[4].measured = false;  // an absent frame: propagated, not measured
  ExpectSmoothedIsBatchPosterior(observed, PlainSmoother());
}

// With placements, each measured frame's placement is a second measurement
// of its own noise; an absent frame's placement is not read.
TEST(TrajectorySmootherTest, WithPlacementsEqualsGaussianConditioningOnAllFrames) {
  std::vector<TrackedPelvis> observed = Observe(9, 120, 20, 7);
  const std::vector<TrackedPelvis> placed = Observe(9, 150, 60, 8);
  for (int t = 0; t < 9; ++t) {
    if (t != 2) observed[t].placement_mm = placed[t].pelvis_mm;  // frame 2 has none
  }
  observed[4].measured = false;
  TrajectorySmootherOptions options = PlainSmoother();
  options.placement_along_ray_sd_mm = 150;
  options.placement_across_ray_sd_mm = 60;
  ExpectSmoothedIsBatchPosterior(observed, options);
  // Off (an infinite sd): the placements change nothing.
  const std::vector<Eigen::Vector3d> off =
      SmoothPelvisTrajectory(observed, Eigen::Vector3d::Zero(), kDt, KnownStart(), PlainSmoother())
          .pelvis_mm;
  for (TrackedPelvis& frame : observed) frame.placement_mm.reset();
  const std::vector<Eigen::Vector3d> none =
      SmoothPelvisTrajectory(observed, Eigen::Vector3d::Zero(), kDt, KnownStart(), PlainSmoother())
          .pelvis_mm;
  EXPECT_EQ(off, none);
}

// A tracked pelvis whose depth drifts away from the camera is pulled back by
// unbiased placements.
TEST(TrajectorySmootherTest, PlacementsAnchorATrackWhoseDepthDrifts) {
  const int n = 90;
  std::vector<TrackedPelvis> observed = Observe(n, 20, 10, 11);
  const std::vector<TrackedPelvis> placed = Observe(n, 150, 60, 12);
  for (int f = 0; f < n; ++f) {
    const Eigen::Vector3d truth = TruePelvis(f);
    const Eigen::Vector3d ray = Eigen::Vector3d(truth.x(), 0, truth.z()).normalized();
    observed[f].pelvis_mm += 4.0 * f * ray;  // 4 mm farther each frame: 360 mm at the end
    observed[f].placement_mm = placed[f].pelvis_mm;
  }
  observed[30].measured = false;  // its placement is not read
  TrajectorySmootherOptions options;
  options.placement_along_ray_sd_mm = std::numeric_limits<double>::infinity();
  const SmoothedTrajectory without =
      SmoothPelvisTrajectory(observed, Eigen::Vector3d::Zero(), kDt, KnownStart(), options);
  options.placement_along_ray_sd_mm = TrajectorySmootherOptions().placement_along_ray_sd_mm;
  const SmoothedTrajectory with =
      SmoothPelvisTrajectory(observed, Eigen::Vector3d::Zero(), kDt, KnownStart(), options);
  EXPECT_GT(MeanHorizontalError(without.pelvis_mm), 100);
  // Inverse-variance weighting of the two depths at the default sds (200 and
  // 250 mm) removes the placements' share of the drift, 1 / (1 + 250^2 /
  // 200^2) = 0.39: about 0.61 of it stays.
  EXPECT_LT(MeanHorizontalError(with.pelvis_mm), 0.7 * MeanHorizontalError(without.pelvis_mm));
  EXPECT_EQ(without.placement_frames, 0);
  EXPECT_EQ(with.placement_frames, n - 1);
}

// Mean horizontal error over frames [begin, end).
double MeanHorizontalError(const std::vector<Eigen::Vector3d>& estimate, int begin, int end) {
  double total = 0;
  for (int f = begin; f < end; ++f) {
    const Eigen::Vector3d d = estimate[f] - TruePelvis(f);
    total += std::hypot(d.x(), d.z());
  }
  return total / (end - begin);
}

// A tracked pelvis that leaves the person for frames 30-59 (2 m along the
// ray and 300 mm across it, as a track that slid along the viewing ray and
// ran ahead) while the followed box stays on the person: with boxes, those
// frames' tracked pelvises are left out by the gate and the smoothed
// trajectory stays with the boxes.
TEST(TrajectorySmootherTest, FollowedBoxesHoldATrackThatLeavesThePerson) {
  const int n = 90;
  std::vector<TrackedPelvis> observed = Observe(n, 150, 10, 21);
  const std::vector<TrackedPelvis> boxed = Observe(n, 250, 40, 22);
  for (int f = 0; f < n; ++f) {
    const Eigen::Vector3d truth = TruePelvis(f);
    const Eigen::Vector3d ray = Eigen::Vector3d(truth.x(), 0, truth.z()).normalized();
    const Eigen::Vector3d across_ray(-ray.z(), 0, ray.x());
    if (f >= 30 && f < 60) observed[f].pelvis_mm += 2000 * ray + 300 * across_ray;
    observed[f].box_ground_mm = boxed[f].pelvis_mm - Eigen::Vector3d(0, 950, 0);
  }
  TrajectorySmootherOptions options;
  options.placement_along_ray_sd_mm = std::numeric_limits<double>::infinity();
  options.box_along_ray_sd_mm = std::numeric_limits<double>::infinity();
  const SmoothedTrajectory without =
      SmoothPelvisTrajectory(observed, Eigen::Vector3d::Zero(), kDt, KnownStart(), options);
  options.box_along_ray_sd_mm = TrajectorySmootherOptions().box_along_ray_sd_mm;
  const SmoothedTrajectory with =
      SmoothPelvisTrajectory(observed, Eigen::Vector3d::Zero(), kDt, KnownStart(), options);
  EXPECT_GT(MeanHorizontalError(without.pelvis_mm, 30, 60), 500);
  EXPECT_LT(MeanHorizontalError(with.pelvis_mm, 30, 60), 150);
  EXPECT_EQ(without.box_frames, 0);
  EXPECT_EQ(with.box_frames, n);
  // The 30 frames off the person are gated, and few others.
  EXPECT_GE(with.gated_frames, 30);
  EXPECT_LE(with.gated_frames, 36);
  // Without the gate the off-person frames still measure: worse.
  options.box_gate_sd = std::numeric_limits<double>::infinity();
  const SmoothedTrajectory ungated =
      SmoothPelvisTrajectory(observed, Eigen::Vector3d::Zero(), kDt, KnownStart(), options);
  EXPECT_EQ(ungated.gated_frames, 0);
  EXPECT_GT(MeanHorizontalError(ungated.pelvis_mm, 30, 60),
            2 * MeanHorizontalError(with.pelvis_mm, 30, 60));
  // Boxes off (an infinite sd): the boxes are not read.
  options.box_along_ray_sd_mm = std::numeric_limits<double>::infinity();
  EXPECT_EQ(SmoothPelvisTrajectory(observed, Eigen::Vector3d::Zero(), kDt, KnownStart(), options)
                .pelvis_mm,
            without.pelvis_mm);
  // A frame's placement is not read where its box is: the same smoothing.
  const std::vector<TrackedPelvis> placed = Observe(n, 150, 60, 23);
  for (int f = 0; f < n; ++f) observed[f].placement_mm = placed[f].pelvis_mm;
  const SmoothedTrajectory with_placements = SmoothPelvisTrajectory(
      observed, Eigen::Vector3d::Zero(), kDt, KnownStart(), TrajectorySmootherOptions());
  EXPECT_EQ(with_placements.placement_frames, 0);
  EXPECT_EQ(with_placements.pelvis_mm, with.pelvis_mm);
}

// A walk from `position` at `velocity` (x, z; mm and mm/s) that turns right
// by 90 degrees in `turn` frames from frame `corner` on, and its
// observation with sd 100 mm along the ray from the camera at the origin
// and 10 mm across it.
struct CornerWalk {
  std::vector<Eigen::Vector3d> truth;
  std::vector<TrackedPelvis> observed;
  TrajectoryStart start;
};
CornerWalk WalkAroundACorner(Eigen::Vector2d position, Eigen::Vector2d velocity, int n, int corner,
                             int turn) {
  CornerWalk walk;
  walk.start.position_mm = position;
  walk.start.position_sd_mm = 1;
  walk.start.velocity_mm_s = velocity;
  walk.start.velocity_sd_mm_s = 200;
  for (int f = 0; f < n; ++f) {
    walk.truth.emplace_back(position.x(), 950, position.y());
    if (f >= corner && f < corner + turn)
      velocity = Eigen::Rotation2Dd(-0.5 * M_PI / turn) * velocity;
    position += kDt * velocity;
  }
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal;
  for (const Eigen::Vector3d& truth : walk.truth) {
    const Eigen::Vector3d ray = Eigen::Vector3d(truth.x(), 0, truth.z()).normalized();
    const Eigen::Vector3d across(-ray.z(), 0, ray.x());
    TrackedPelvis observed;
    observed.pelvis_mm = truth + 100 * normal(rng) * ray + 10 * normal(rng) * across;
    walk.observed.push_back(observed);
  }
  return walk;
}

// The largest horizontal error within 10 frames of the turn.
double CornerError(const CornerWalk& walk, const SmoothedTrajectory& smoothed, int corner,
                   int turn) {
  double worst = 0;
  for (int f = corner - 10; f < corner + turn + 10; ++f) {
    const Eigen::Vector3d d = smoothed.pelvis_mm[f] - walk.truth[f];
    worst = std::max(worst, std::hypot(d.x(), d.z()));
  }
  return worst;
}

// A walk that turns 90 degrees in 0.4 s (as the chained long walk does at
// its corners): a stiff constant-velocity smoother cuts the corner; with
// manoeuvre detection the frames around the turn follow it. On a straight
// walk nothing is detected and the two agree.
TEST(TrajectorySmootherTest, ManeuverDetectionFollowsACorner) {
  const int n = 120, corner = 60, turn = 12;
  const CornerWalk walk =
      WalkAroundACorner(Eigen::Vector2d(-1500, 6000), Eigen::Vector2d(1400, 0), n, corner, turn);
  TrajectorySmootherOptions adaptive;
  TrajectorySmootherOptions stiff = adaptive;
  stiff.max_passes = 1;
  const Eigen::Vector3d camera = Eigen::Vector3d::Zero();
  const double stiff_error = CornerError(
      walk, SmoothPelvisTrajectory(walk.observed, camera, kDt, walk.start, stiff), corner, turn);
  const SmoothedTrajectory followed =
      SmoothPelvisTrajectory(walk.observed, camera, kDt, walk.start, adaptive);
  const double adaptive_error = CornerError(walk, followed, corner, turn);
  EXPECT_GT(followed.passes, 1);
  EXPECT_GT(followed.maneuver_frames, turn);
  EXPECT_GT(stiff_error, 400);     // measured 788 mm
  EXPECT_LT(adaptive_error, 250);  // measured 130 mm

  const std::vector<TrackedPelvis> straight = Observe(100, 150, 10, 1);
  const SmoothedTrajectory a =
      SmoothPelvisTrajectory(straight, camera, kDt, KnownStart(), adaptive);
  const SmoothedTrajectory b = SmoothPelvisTrajectory(straight, camera, kDt, KnownStart(), stiff);
  EXPECT_EQ(a.maneuver_frames, 0);
  EXPECT_EQ(a.passes, 1);
  EXPECT_EQ(a.pelvis_mm, b.pelvis_mm);
}

// A walker going away from the camera and to its right turns to come back,
// still to the right: its across-ray velocity stays, only the along-ray one
// reverses, so the across-ray residuals barely show the turn and the
// along-ray test must find it.
TEST(TrajectorySmootherTest, ManeuverDetectionFindsATurnAlongTheRay) {
  const int n = 120, corner = 60, turn = 12;
  const CornerWalk walk =
      WalkAroundACorner(Eigen::Vector2d(-2000, 6000), Eigen::Vector2d(1000, 1000), n, corner, turn);
  TrajectorySmootherOptions both;
  TrajectorySmootherOptions across_only = both;
  across_only.maneuver_along_threshold = std::numeric_limits<double>::infinity();
  const Eigen::Vector3d camera = Eigen::Vector3d::Zero();
  const SmoothedTrajectory blind =
      SmoothPelvisTrajectory(walk.observed, camera, kDt, walk.start, across_only);
  const SmoothedTrajectory found =
      SmoothPelvisTrajectory(walk.observed, camera, kDt, walk.start, both);
  EXPECT_GT(CornerError(walk, blind, corner, turn), 500);  // measured 895 mm
  EXPECT_LT(CornerError(walk, found, corner, turn), 250);  // measured 139 mm
  EXPECT_GT(found.maneuver_frames, blind.maneuver_frames);
}

// After a corner that reverses the along-ray velocity the tracked depth
// lags (the tracker's pelvis keeps receding for a while): here 250 mm too
// far over the 40 frames after the turn. Bearings cannot tell; the pace
// can, since the across-ray velocity and the speed the walker keeps fix
// the along-ray velocity.
TEST(TrajectorySmootherTest, PaceHoldsTheDepthAfterATurnAlongTheRay) {
  const int n = 150, corner = 60, turn = 12;
  CornerWalk walk =
      WalkAroundACorner(Eigen::Vector2d(-2000, 6000), Eigen::Vector2d(1000, 1000), n, corner, turn);
  for (int f = corner + turn; f < corner + turn + 40; ++f) {
    const Eigen::Vector3d& truth = walk.truth[f];
    walk.observed[f].pelvis_mm += 250 * Eigen::Vector3d(truth.x(), 0, truth.z()).normalized();
  }
  TrajectorySmootherOptions with_pace;
  TrajectorySmootherOptions without_pace = with_pace;
  without_pace.speed_sd_mm_s = std::numeric_limits<double>::infinity();
  const Eigen::Vector3d camera = Eigen::Vector3d::Zero();
  auto error_after_turn = [&](const TrajectorySmootherOptions& options) {
    const SmoothedTrajectory smoothed =
        SmoothPelvisTrajectory(walk.observed, camera, kDt, walk.start, options);
    double total = 0;
    for (int f = corner + turn; f < corner + turn + 40; ++f) {
      const Eigen::Vector3d d = smoothed.pelvis_mm[f] - walk.truth[f];
      total += std::hypot(d.x(), d.z());
    }
    return total / 40;
  };
  const double with = error_after_turn(with_pace), without = error_after_turn(without_pace);
  EXPECT_LT(with, 0.9 * without) << with << " vs " << without;  // measured 195 vs 237 mm
}

// A walker who slows down from 1,400 to 900 mm/s over 5 s: the pace
// follows it (its random walk), at a small cost against the smoother
// without a pace, whose constant-velocity model is no better suited.
TEST(TrajectorySmootherTest, PaceFollowsAWalkerWhoSlowsDown) {
  const int n = 150;
  std::vector<Eigen::Vector3d> truth;
  Eigen::Vector2d position(-2000, 5000);
  for (int f = 0; f < n; ++f) {
    truth.emplace_back(position.x(), 950, position.y());
    const double speed = 1400 - 500.0 * f / (n - 1);
    position += kDt * speed * Eigen::Vector2d(std::sqrt(0.5), std::sqrt(0.5));
  }
  const std::vector<TrackedPelvis> observed = ObserveTrack(truth, 100, 10, 9);
  const TrajectoryStart start = StartAt(truth[0], Eigen::Vector2d(1000, 1000));
  TrajectorySmootherOptions with_pace;
  TrajectorySmootherOptions without_pace = with_pace;
  without_pace.speed_sd_mm_s = std::numeric_limits<double>::infinity();
  auto mean_error = [&](const SmoothedTrajectory& smoothed) {
    return MeanHorizontalDistance(smoothed.pelvis_mm, truth);
  };
  const SmoothedTrajectory paced =
      SmoothPelvisTrajectory(observed, Eigen::Vector3d::Zero(), kDt, start, with_pace);
  const SmoothedTrajectory plain =
      SmoothPelvisTrajectory(observed, Eigen::Vector3d::Zero(), kDt, start, without_pace);
  ASSERT_EQ(paced.pace_mm_s.size(), observed.size());
  EXPECT_TRUE(plain.pace_mm_s.empty());
  EXPECT_GT(paced.pace_mm_s.front() - paced.pace_mm_s.back(), 100);  // measured 1,273 -> 1,120
  EXPECT_LT(mean_error(paced), 1.25 * mean_error(plain));            // measured 58.5 vs 51.5 mm
}

TEST(TrajectorySmootherTest, AbsentFramesFollowTheLine) {
  std::vector<TrackedPelvis> observed = Observe(60, 1, 1, 3);
  for (int f = 20; f < 40; ++f) {
    observed[f].pelvis_mm = Eigen::Vector3d(1e5, 0, 1e5);  // garbage a measurement must not use
    observed[f].measured = false;
  }
  const std::vector<Eigen::Vector3d> smoothed =
      SmoothPelvisTrajectory(observed, Eigen::Vector3d::Zero(), kDt, KnownStart(),
                             TrajectorySmootherOptions())
          .pelvis_mm;
  for (int f = 20; f < 40; ++f) {
    const Eigen::Vector3d d = smoothed[f] - TruePelvis(f);
    EXPECT_LT(std::hypot(d.x(), d.z()), 10) << f;
  }
}

TEST(TrajectorySmootherTest, EmptyTrackAndBadOptions) {
  EXPECT_TRUE(SmoothPelvisTrajectory({}, Eigen::Vector3d::Zero(), kDt, TrajectoryStart(),
                                     TrajectorySmootherOptions())
                  .pelvis_mm.empty());
  TrajectorySmootherOptions options;
  std::string error;
  EXPECT_TRUE(options.Check(&error));
  options.along_ray_sd_mm = 0;
  EXPECT_FALSE(options.Check(&error));
  EXPECT_NE(error.find("trajectory smoother"), std::string::npos);
  EXPECT_THROW(SmoothPelvisTrajectory(Observe(3, 1, 1, 1), Eigen::Vector3d::Zero(), kDt,
                                      TrajectoryStart(), options),
               Error);
  options.along_ray_sd_mm = 200;
  options.acceleration_sd_mm_s2 = std::nan("");
  EXPECT_FALSE(options.Check(&error));
  options.acceleration_sd_mm_s2 = 100;
  options.maneuver_along_threshold = std::numeric_limits<double>::infinity();  // off
  EXPECT_TRUE(options.Check(&error));
  options.maneuver_along_threshold = std::nan("");
  EXPECT_FALSE(options.Check(&error));
  options.maneuver_along_threshold = 0;
  EXPECT_FALSE(options.Check(&error));
  options.maneuver_along_threshold = 2;
  options.placement_along_ray_sd_mm = 0;
  EXPECT_FALSE(options.Check(&error));
  options.placement_along_ray_sd_mm = 150;
  options.placement_across_ray_sd_mm = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(options.Check(&error));
  options.placement_across_ray_sd_mm = 60;
  EXPECT_TRUE(options.Check(&error));
  options.box_along_ray_sd_mm = 0;
  EXPECT_FALSE(options.Check(&error));
  options.box_along_ray_sd_mm = 300;
  options.box_gate_sd = 0;
  EXPECT_FALSE(options.Check(&error));
  options.box_gate_sd = std::numeric_limits<double>::infinity();
  options.box_across_ray_sd_mm = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(options.Check(&error));
  options.box_across_ray_sd_mm = 60;
  EXPECT_TRUE(options.Check(&error));
  options.pace_change_min_gain = -1;
  EXPECT_FALSE(options.Check(&error));
  options.pace_change_min_gain = std::numeric_limits<double>::infinity();  // off
  EXPECT_TRUE(options.Check(&error));
  options.pace_change_acceleration_sd_mm_s2 = 0;
  EXPECT_FALSE(options.Check(&error));
  options.pace_change_acceleration_sd_mm_s2 = 1000;
  options.pace_change_drift_mm_s = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(options.Check(&error));
  options.pace_change_drift_mm_s = 1000;
  EXPECT_TRUE(options.Check(&error));
}

}  // namespace
}  // namespace llctrack
