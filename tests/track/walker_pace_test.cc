#include "llctrack/track/walker_pace.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "llctrack/track/mht.h"
#include "llctrack/util/error.h"
#include "toy_problem.h"

namespace llctrack {
namespace {

constexpr double kDt = 1.0 / 30;

// Forward (+z heading frame) at `speed` mm/s, nothing else.
GlobalDynamics StraightWalker(double speed) {
  std::array<Ar1Component, 4> c;
  c[0] = {0.0, 0.5, 30.0};
  c[1] = {0.0, 0.5, 30.0};
  c[2] = {speed, 0.9, 60.0};
  c[3] = {0.0, 0.9, 0.02};
  return GlobalDynamics(c, kDt);
}

// Feeds `frames` estimates of a walk at `factor` x 1250 mm/s along heading
// `heading`, each pelvis off by N(0, noise_mm) per axis, starting at *pelvis.
void Walk(double factor, double heading, int frames, double noise_mm, std::mt19937_64& rng,
          Eigen::Vector3d* pelvis, WalkerPace* pace) {
  std::normal_distribution<double> noise(0.0, noise_mm);
  const Eigen::Vector3d step =
      HeadingRotation(heading) * Eigen::Vector3d(0, 0, factor * 1250 * kDt);
  for (int f = 0; f < frames; ++f) {
    *pelvis += step;
    const Eigen::Vector3d seen = *pelvis + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    pace->Observe(seen, heading);
  }
}

TEST(WalkerPaceTest, ConvergesToTheWalkersPace) {
  WalkerPaceOptions options;
  options.latent_exponent = 0.5;
  WalkerPace pace(options, StraightWalker(1250));
  std::mt19937_64 rng(5);
  Eigen::Vector3d pelvis(100, 900, -2500);
  pace.Reset(pelvis);
  EXPECT_EQ(pace.factor(), 1.0);
  // After 10 s at 1.3 x the prior (0.5 s of weight) is 1/21 of the blend;
  // 10 mm of noise on each end of the 2 s window is 0.5 % of the factor.
  Walk(1.3, 0.7, 300, 10.0, rng, &pelvis, &pace);
  EXPECT_NEAR(pace.factor(), (0.5 + 10 * 1.3) / 10.5, 0.02);
  EXPECT_NEAR(pace.factor(), 1.3, 0.03);
  EXPECT_NEAR(pace.latent_factor(), std::sqrt(pace.factor()), 1e-12);
  // The window (2 s) forgets: 2 s later at 0.9 x, the old pace has left it.
  Walk(0.9, 0.7, 60, 10.0, rng, &pelvis, &pace);
  EXPECT_NEAR(pace.factor(), 0.9, 0.025);
}

TEST(WalkerPaceTest, ThePriorFadesWithTheTrackedTime) {
  WalkerPaceOptions options;
  options.prior_s = 0.5;
  WalkerPace pace(options, StraightWalker(1000));
  // One step of 50 mm forward (1500 mm/s, ratio 1.5) and 30 mm sideways,
  // which does not count: s = (0.5 x 1 + dt x 1.5) / (0.5 + dt).
  pace.Reset(Eigen::Vector3d::Zero());
  pace.Observe(Eigen::Vector3d(30, 0, 50), 0.0);
  EXPECT_NEAR(pace.factor(), (0.5 + kDt * 1.5) / (0.5 + kDt), 1e-12);
  // A prior from elsewhere starts the next track.
  pace.SetPrior(1.2, 1.0);
  pace.Reset(Eigen::Vector3d::Zero());
  EXPECT_NEAR(pace.factor(), 1.2, 1e-12);
  // Heading pi: forward is -z, so a step to -z is forward.
  pace.Observe(Eigen::Vector3d(0, 0, -50), M_PI);
  EXPECT_NEAR(pace.factor(), (1.0 * 1.2 + kDt * 1.5) / (1.0 + kDt), 1e-12);
}

TEST(WalkerPaceTest, BoundedOffAndScalingOnlyTheHorizontalMeans) {
  WalkerPaceOptions options;
  options.prior_s = 0;
  WalkerPace pace(options, StraightWalker(1250));
  std::mt19937_64 rng(1);
  Eigen::Vector3d pelvis = Eigen::Vector3d::Zero();
  pace.Reset(pelvis);
  Walk(3.0, 0.0, 30, 0.0, rng, &pelvis, &pace);
  EXPECT_EQ(pace.factor(), options.max_factor);
  Walk(0.0, 0.0, 60, 0.0, rng, &pelvis, &pace);
  EXPECT_EQ(pace.factor(), options.min_factor);
  const GlobalDynamics paced = pace.Paced(StraightWalker(1250));
  EXPECT_DOUBLE_EQ(paced.components()[2].mean, options.min_factor * 1250);
  EXPECT_EQ(paced.components()[2].coefficient, 0.9);
  EXPECT_EQ(paced.components()[3].mean, 0.0);

  options.enabled = false;
  WalkerPace off(options, StraightWalker(1250));
  off.Reset(pelvis);
  Walk(1.3, 0.0, 30, 0.0, rng, &pelvis, &off);
  EXPECT_EQ(off.factor(), 1.0);
  // A model of standing has no pace to scale.
  EXPECT_FALSE(WalkerPace(WalkerPaceOptions(), StraightWalker(0.0)).enabled());
}

// Estimates that walk at the prediction's pace (1 x) while the silhouette
// placements, noisy by 100 mm per axis, walk at 1.25 x: with from_placement
// the factor follows the placements (the least-squares slope over the 2 s
// window: 100 mm x sqrt(12 / 60) / 2 s = 22 mm/s, under 2 % of the pace);
// without, the estimates' 1 x.
TEST(WalkerPaceTest, PlacementsMeasureThePaceTheEstimatesDoNotShow) {
  auto run = [](bool from_placement, bool give_placements) {
    WalkerPaceOptions options;
    options.from_placement = from_placement;
    WalkerPace pace(options, StraightWalker(1250));
    std::mt19937_64 rng(11);
    std::normal_distribution<double> noise(0.0, 100.0);
    const double heading = -0.4;
    const Eigen::Vector3d forward = HeadingRotation(heading) * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d start(300, 900, -3000);
    pace.Reset(start);
    for (int f = 1; f <= 150; ++f) {
      const Eigen::Vector3d placed = start + forward * (1.25 * 1250 * kDt * f) +
                                     Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
      if (give_placements) pace.ObservePlacement(placed);
      pace.Observe(start + forward * (1250 * kDt * f), heading);
      // With the start's sample, the placements span 1 s at frame 30.
      if (from_placement && give_placements) {
        EXPECT_EQ(pace.measured_from_placement(), f >= 30) << f;
      }
    }
    return std::make_pair(pace.factor(), pace.measured_from_placement());
  };
  // After 5 s the prior (0.5 s of 1 x) is 1/11 of the blend.
  const auto [placed, placed_source] = run(true, true);
  EXPECT_NEAR(placed, (0.5 + 5 * 1.25) / 5.5, 0.02);
  EXPECT_TRUE(placed_source);
  const auto [steps, steps_source] = run(false, true);
  EXPECT_NEAR(steps, 1.0, 1e-9);
  EXPECT_FALSE(steps_source);
  // No placements given (no re-detection): the steps measure it.
  const auto [none, none_source] = run(true, false);
  EXPECT_NEAR(none, 1.0, 1e-9);
  EXPECT_FALSE(none_source);
}

TEST(WalkerPaceTest, InvalidOptionsAreErrors) {
  WalkerPaceOptions options;
  options.window_s = 0;
  EXPECT_THROW(WalkerPace(options, StraightWalker(1250)), Error);
  options = WalkerPaceOptions();
  options.min_factor = 1.1;
  EXPECT_THROW(WalkerPace(options, StraightWalker(1250)), Error);
  options = WalkerPaceOptions();
  options.latent_exponent = 2;
  MhtOptions mht;
  mht.pace = options;
  std::string error;
  EXPECT_FALSE(mht.Check(&error));
  EXPECT_NE(error.find("latent_exponent"), std::string::npos);
}

// The MHT on a toy walker at 1.3 x its dynamics' pace: the factor finds the
// walker's pace (as the blend with the prior has it) and the pelvis lags it
// less than at the training pace.
TEST(WalkerPaceTest, MhtFollowsAFasterWalker) {
  std::vector<LatentCluster> clusters(1);
  clusters[0].mean = Eigen::Vector2d::Zero();
  clusters[0].covariance = Eigen::Matrix2d::Identity();
  clusters[0].weight = 1.0;
  std::vector<Eigen::VectorXd> poses(60, Eigen::Vector2d(0.1, 0.0));
  testing::ToyProblem problem;
  problem.targets = testing::WalkerTargets(StraightWalker(1.3 * 1300), poses);
  problem.scale = Eigen::VectorXd(StateDims(2));
  problem.scale << 15, 15, 15, 0.04, 0.1, 0.1;
  auto mean_pelvis_error = [&](bool pace_on, double* factor) {
    MhtOptions options;
    options.modes = 3;
    options.temperature = 1.0;
    options.pace.enabled = pace_on;
    MhtTracker tracker(options, clusters, StraightWalker(1300));
    std::mt19937_64 rng(3);
    tracker.Initialize(problem.targets[0], rng);
    double error = 0;
    for (int f = 1; f < 60; ++f) {
      const FrameEstimate estimate = tracker.Update(problem.CostAt(f), rng);
      if (f >= 30) error += (estimate.state.head<3>() - problem.targets[f].head<3>()).norm() / 30;
    }
    *factor = tracker.pace_factor();
    return error;
  };
  double on_factor = 0, off_factor = 0;
  const double on = mean_pelvis_error(true, &on_factor);
  const double off = mean_pelvis_error(false, &off_factor);
  // 59 frames of track against the prior's 0.5 s (WalkerPaceOptions).
  const double tracked_s = 59.0 / 30;
  EXPECT_NEAR(on_factor, (0.5 + tracked_s * 1.3) / (0.5 + tracked_s), 0.03);
  EXPECT_EQ(off_factor, 1.0);
  EXPECT_LT(on, off);
}

}  // namespace
}  // namespace llctrack
