#include "llctrack/track/particle_filter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "llctrack/util/error.h"
#include "toy_problem.h"

namespace llctrack {
namespace {

using testing::ToyProblem;

constexpr int kPoseDims = 6;

// Pose coordinates swinging sinusoidally (like joint angles in a gait).
ToyProblem SwingProblem(int frames) {
  std::vector<Eigen::VectorXd> poses;
  for (int f = 0; f < frames; ++f) {
    Eigen::VectorXd pose(kPoseDims);
    for (int i = 0; i < kPoseDims; ++i) pose[i] = 0.4 * std::sin(0.15 * f + i);
    poses.push_back(pose);
  }
  ToyProblem problem;
  problem.targets = testing::WalkerTargets(testing::ToyWalkerDynamics(1.0 / 30), poses);
  problem.scale = Eigen::VectorXd::Constant(StateDims(kPoseDims), 0.05);
  problem.scale.head<3>().setConstant(15.0);
  return problem;
}

ParticleDiffusion ToyDiffusion() {
  ParticleDiffusion d;
  d.pose_step_sd = Eigen::VectorXd::Constant(kPoseDims, 0.06);  // about one frame's swing
  return d;
}

// Mean over frames of the pose error (Euclidean, pose rows) and the same for
// a "frozen" estimate that keeps frame 0's state.
struct Errors {
  double tracked = 0, frozen = 0, pelvis = 0;
};

Errors TrackErrors(Tracker& tracker, ToyProblem& problem, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  tracker.Initialize(problem.targets[0], rng);
  Errors e;
  const int n = static_cast<int>(problem.targets.size());
  for (int f = 0; f < n; ++f) {
    const FrameEstimate estimate = tracker.Update(problem.CostAt(f), rng);
    EXPECT_TRUE(estimate.state.allFinite());
    e.tracked += (estimate.state - problem.targets[f]).tail(kPoseDims).norm() / n;
    e.pelvis += (estimate.state - problem.targets[f]).head<3>().norm() / n;
    e.frozen += (problem.targets[0] - problem.targets[f]).tail(kPoseDims).norm() / n;
  }
  return e;
}

TEST(ParticleFilterTest, TracksToyTargetAndBeatsFrozenPose) {
  ToyProblem problem = SwingProblem(40);
  ParticleFilterOptions options;
  options.particles = 2000;
  options.temperature = 1.0;
  options.diffusion = ToyDiffusion();
  ParticleFilter filter(options, kPoseDims, testing::ToyWalkerDynamics(1.0 / 30));
  const Errors e = TrackErrors(filter, problem, 5);
  EXPECT_LT(e.tracked, 0.25 * e.frozen);
  EXPECT_LT(e.tracked, 0.12);  // about one bowl sd per coordinate (0.05 x sqrt(6))
  EXPECT_LT(e.pelvis, 25.0);
  // One batch of particles plus the estimate per frame.
  EXPECT_EQ(problem.evaluations, 40 * (2000 + 1));
}

TEST(AnnealedParticleFilterTest, TracksToyTargetAndBeatsFrozenPose) {
  ToyProblem problem = SwingProblem(40);
  AnnealedParticleFilterOptions options;
  options.diffusion = ToyDiffusion();
  AnnealedParticleFilter filter(options, kPoseDims, testing::ToyWalkerDynamics(1.0 / 30));
  const Errors e = TrackErrors(filter, problem, 5);
  EXPECT_LT(e.tracked, 0.25 * e.frozen);
  EXPECT_LT(e.tracked, 0.12);
  EXPECT_EQ(problem.batches, 40 * (10 + 1));  // ten layers + the estimate
  EXPECT_EQ(problem.evaluations, 40 * (10 * 100 + 1));
}

TEST(AnnealedParticleFilterTest, AnnealingBeatsPlainFilterOnTheSameBudget) {
  // 1000 evaluations per frame each: APF's layered search concentrates them.
  ToyProblem a = SwingProblem(40), b = SwingProblem(40);
  AnnealedParticleFilterOptions apf;
  apf.diffusion = ToyDiffusion();
  ParticleFilterOptions pf;
  pf.particles = 1000;
  pf.temperature = 1.0;
  pf.diffusion = ToyDiffusion();
  AnnealedParticleFilter annealed(apf, kPoseDims, testing::ToyWalkerDynamics(1.0 / 30));
  ParticleFilter plain(pf, kPoseDims, testing::ToyWalkerDynamics(1.0 / 30));
  const Errors ea = TrackErrors(annealed, a, 9), eb = TrackErrors(plain, b, 9);
  EXPECT_LT(ea.tracked, eb.tracked);
}

TEST(AnnealingExponentTest, GivesTheRequestedSurvivalRate) {
  std::mt19937_64 rng(2);
  std::gamma_distribution<double> gamma(2.0, 3.0);
  Eigen::VectorXd costs(200);
  for (int i = 0; i < 200; ++i) costs[i] = 100 + gamma(rng);
  for (double rate : {0.2, 0.5, 0.8}) {
    const double beta = AnnealingExponent(costs, rate);
    Eigen::VectorXd w(200);
    for (int i = 0; i < 200; ++i) w[i] = std::exp(-beta * (costs[i] - costs.minCoeff()));
    EXPECT_NEAR(EffectiveSampleSize(w) / 200, rate, 1e-6) << rate;
  }
  EXPECT_DOUBLE_EQ(AnnealingExponent(Eigen::VectorXd::Constant(10, 3.0), 0.5), 1.0);
}

TEST(ParticleFilterTest, SameSeedSameEstimates) {
  ToyProblem a = SwingProblem(8), b = SwingProblem(8);
  ParticleFilterOptions options;
  options.particles = 300;
  options.diffusion = ToyDiffusion();
  ParticleFilter fa(options, kPoseDims, testing::ToyWalkerDynamics(1.0 / 30));
  ParticleFilter fb(options, kPoseDims, testing::ToyWalkerDynamics(1.0 / 30));
  std::mt19937_64 ra(4), rb(4);
  fa.Initialize(a.targets[0], ra);
  fb.Initialize(b.targets[0], rb);
  for (int f = 0; f < 8; ++f) {
    EXPECT_EQ(fa.Update(a.CostAt(f), ra).state, fb.Update(b.CostAt(f), rb).state);
  }
}

TEST(ParticleFilterTest, PredictSpreadsWithoutScoring) {
  ToyProblem problem = SwingProblem(3);
  ParticleFilterOptions options;
  options.particles = 500;
  options.diffusion = ToyDiffusion();
  ParticleFilter filter(options, kPoseDims, testing::ToyWalkerDynamics(1.0 / 30));
  std::mt19937_64 rng(1);
  filter.Initialize(problem.targets[0], rng);
  filter.Update(problem.CostAt(0), rng);
  const int before = problem.evaluations;
  const double sd_before = std::get<ParticleStats>(filter.Predict(rng).summary).pelvis_sd_mm;
  const FrameEstimate held = filter.Predict(rng);
  EXPECT_EQ(problem.evaluations, before);
  EXPECT_FALSE(held.measured);
  EXPECT_GT(std::get<ParticleStats>(held.summary).pelvis_sd_mm, sd_before);
}

// Every pose either filter scores (particles of every layer and the
// estimate) lies within the joint limits, though the target swings beyond
// them and the start state is outside; without limits the same run does
// break them, so the check has teeth.
TEST(ParticleFilterTest, NoSampledPoseBreaksAJointLimit) {
  PoseLimits limits;
  limits.lower = Eigen::VectorXd::Constant(kPoseDims, -0.2);
  limits.upper = Eigen::VectorXd::Constant(kPoseDims, 0.25);
  limits.lower[2] = -INFINITY;  // one coordinate unbounded below
  for (bool limited : {true, false}) {
    for (bool annealed : {false, true}) {
      ToyProblem problem = SwingProblem(25);
      ParticleDiffusion diffusion = ToyDiffusion();
      if (limited) diffusion.pose_limits = limits;
      std::unique_ptr<Tracker> filter;
      if (annealed) {
        AnnealedParticleFilterOptions options;
        options.diffusion = diffusion;
        filter = std::make_unique<AnnealedParticleFilter>(options, kPoseDims,
                                                          testing::ToyWalkerDynamics(1.0 / 30));
      } else {
        ParticleFilterOptions options;
        options.particles = 500;
        options.diffusion = diffusion;
        filter = std::make_unique<ParticleFilter>(options, kPoseDims,
                                                  testing::ToyWalkerDynamics(1.0 / 30));
      }
      int outside = 0, scored = 0;
      std::mt19937_64 rng(3);
      Eigen::VectorXd start = problem.targets[0];
      start.tail(kPoseDims).setConstant(0.6);
      filter->Initialize(start, rng);
      for (int f = 0; f < 25; ++f) {
        const BatchCost inner = problem.CostAt(f);
        const BatchCost checked = [&](const Eigen::MatrixXd& states) {
          for (Eigen::Index i = 0; i < states.cols(); ++i, ++scored)
            outside += limits.Contains(states.col(i).tail(kPoseDims)) ? 0 : 1;
          return inner(states);
        };
        const FrameEstimate estimate =
            f % 5 == 4 ? filter->Predict(rng) : filter->Update(checked, rng);
        outside += limits.Contains(estimate.state.tail(kPoseDims)) ? 0 : 1;
      }
      EXPECT_GT(scored, 0);
      if (limited) {
        EXPECT_EQ(outside, 0) << "annealed " << annealed;
      } else {
        EXPECT_GT(outside, scored / 10) << "annealed " << annealed;
      }
    }
  }
}

TEST(ParticleFilterTest, OptionErrors) {
  ParticleFilterOptions options;
  options.diffusion = ToyDiffusion();
  EXPECT_THROW(ParticleFilter(options, kPoseDims + 1, testing::ToyWalkerDynamics(0.04)), Error);
  options.particles = 0;
  EXPECT_THROW(ParticleFilter(options, kPoseDims, testing::ToyWalkerDynamics(0.04)), Error);
  AnnealedParticleFilterOptions apf;
  apf.diffusion = ToyDiffusion();
  apf.survival_rate = 1.0;
  EXPECT_THROW(AnnealedParticleFilter(apf, kPoseDims, testing::ToyWalkerDynamics(0.04)), Error);
  options.particles = 10;
  options.diffusion.pose_limits.lower = Eigen::VectorXd::Zero(kPoseDims);
  options.diffusion.pose_limits.upper = Eigen::VectorXd::Zero(kPoseDims - 1);
  EXPECT_THROW(ParticleFilter(options, kPoseDims, testing::ToyWalkerDynamics(0.04)), Error);
  options.diffusion.pose_limits.upper = Eigen::VectorXd::Constant(kPoseDims, -1.0);
  EXPECT_THROW(ParticleFilter(options, kPoseDims, testing::ToyWalkerDynamics(0.04)), Error);
}

}  // namespace
}  // namespace llctrack
