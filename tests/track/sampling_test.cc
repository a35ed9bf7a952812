#include "llctrack/track/sampling.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

namespace llctrack {
namespace {

TEST(LogSumExpTest, MatchesDirectSumAndSurvivesHugeValues) {
  Eigen::VectorXd v(3);
  v << 0.1, -2.0, 1.5;
  EXPECT_NEAR(LogSumExp(v), std::log(std::exp(0.1) + std::exp(-2.0) + std::exp(1.5)), 1e-12);
  // exp(-1e6) underflows to zero, yet the log-sum-exp is exact.
  Eigen::VectorXd shifted = v.array() - 1e6;
  EXPECT_NEAR(LogSumExp(shifted), LogSumExp(v) - 1e6, 1e-6);
  EXPECT_EQ(LogSumExp(Eigen::VectorXd()), -std::numeric_limits<double>::infinity());
}

TEST(NormalizeLogWeightsTest, HugeCostsStillGiveProperWeights) {
  Eigen::VectorXd costs(3);
  costs << 5000.0, 5001.0, std::numeric_limits<double>::infinity();
  const Eigen::VectorXd w = NormalizeLogWeights(CostsToLogWeights(costs, 1.0));
  EXPECT_NEAR(w.sum(), 1.0, 1e-12);
  EXPECT_NEAR(w[0] / w[1], std::exp(1.0), 1e-9);
  EXPECT_EQ(w[2], 0.0);
}

TEST(NormalizeLogWeightsTest, AllImpossibleGivesUniform) {
  Eigen::VectorXd log_w = Eigen::VectorXd::Constant(4, -std::numeric_limits<double>::infinity());
  const Eigen::VectorXd w = NormalizeLogWeights(log_w);
  for (int i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(w[i], 0.25);
}

TEST(NormalizeLogWeightsTest, TemperatureScalesLogRatios) {
  Eigen::VectorXd costs(2);
  costs << 1.0, 3.0;
  const Eigen::VectorXd w = NormalizeLogWeights(CostsToLogWeights(costs, 0.5));
  EXPECT_NEAR(std::log(w[0] / w[1]), 4.0, 1e-12);  // (3 - 1) / 0.5
}

TEST(EffectiveSampleSizeTest, UniformAndDegenerate) {
  EXPECT_DOUBLE_EQ(EffectiveSampleSize(Eigen::VectorXd::Constant(8, 0.125)), 8.0);
  Eigen::VectorXd one_hot = Eigen::VectorXd::Zero(8);
  one_hot[3] = 1;
  EXPECT_DOUBLE_EQ(EffectiveSampleSize(one_hot), 1.0);
}

TEST(SystematicResampleTest, CopiesAreFloorOrCeilOfExpectedCount) {
  Eigen::VectorXd w(4);
  w << 0.1, 0.45, 0.05, 0.4;
  for (int seed = 0; seed < 20; ++seed) {
    std::mt19937_64 rng(seed);
    const int n = 37;
    const std::vector<int> picked = SystematicResample(w, n, rng);
    ASSERT_EQ(static_cast<int>(picked.size()), n);
    EXPECT_TRUE(std::is_sorted(picked.begin(), picked.end()));
    for (int i = 0; i < 4; ++i) {
      const int copies = static_cast<int>(std::count(picked.begin(), picked.end(), i));
      EXPECT_GE(copies, static_cast<int>(std::floor(n * w[i])));
      EXPECT_LE(copies, static_cast<int>(std::ceil(n * w[i])));
    }
  }
}

TEST(SystematicResampleTest, NeverPicksZeroWeight) {
  Eigen::VectorXd w(5);
  w << 0, 1, 0, 0, 1;
  std::mt19937_64 rng(3);
  for (int index : SystematicResample(w, 100, rng)) EXPECT_TRUE(index == 1 || index == 4);
}

TEST(SampleGaussianTest, MomentsMatchTheCovariance) {
  Eigen::Vector2d mean(1.0, -2.0);
  Eigen::Matrix2d covariance;
  covariance << 4.0, 1.2, 1.2, 1.0;
  const Eigen::MatrixXd lower = FlooredCholesky(covariance, 1e-9);
  std::mt19937_64 rng(11);
  const int n = 40000;
  const Eigen::MatrixXd samples = SampleGaussian(mean, lower, 0.5, n, rng);
  const WeightedMoments m = ComputeWeightedMoments(samples, Eigen::VectorXd::Ones(n), 0.0);
  EXPECT_NEAR(m.mean[0], 1.0, 0.02);
  EXPECT_NEAR(m.mean[1], -2.0, 0.02);
  // scale 0.5 -> covariance / 4.
  EXPECT_NEAR(m.covariance(0, 0), 1.0, 0.03);
  EXPECT_NEAR(m.covariance(0, 1), 0.3, 0.02);
  EXPECT_NEAR(m.covariance(1, 1), 0.25, 0.01);
}

TEST(SampleGaussianTest, SameSeedSameSamples) {
  const Eigen::MatrixXd lower = Eigen::MatrixXd::Identity(3, 3);
  std::mt19937_64 a(5), b(5);
  EXPECT_EQ(SampleGaussian(Eigen::VectorXd::Zero(3), lower, 1.0, 10, a),
            SampleGaussian(Eigen::VectorXd::Zero(3), lower, 1.0, 10, b));
}

TEST(FlooredCholeskyTest, RepairsSingularCovariance) {
  Eigen::Matrix2d singular;
  singular << 1.0, 1.0, 1.0, 1.0;  // rank one
  const Eigen::MatrixXd lower = FlooredCholesky(singular, 1e-4);
  const Eigen::MatrixXd rebuilt = lower * lower.transpose();
  EXPECT_NEAR(rebuilt(0, 1), 1.0 - 0.5e-4, 1e-9);  // eigenvalues 2 and 1e-4 (raised from 0)
  EXPECT_GT(rebuilt.determinant(), 0);
}

TEST(ComputeWeightedMomentsTest, MatchesHandComputation) {
  Eigen::MatrixXd samples(1, 3);
  samples << 0.0, 1.0, 4.0;
  Eigen::Vector3d w(1.0, 2.0, 1.0);  // unnormalised
  const WeightedMoments m = ComputeWeightedMoments(samples, w, 0.0);
  EXPECT_DOUBLE_EQ(m.mean[0], 1.5);  // (0 + 2 + 4) / 4
  EXPECT_DOUBLE_EQ(m.covariance(0, 0), (2.25 + 2 * 0.25 + 6.25) / 4);
}

// Against a full stable sort of (cost, index) pairs: the first `count`,
// ties by index, and count past the size clamped.
TEST(LowestCostIndicesTest, MatchesAFullSortWithTiesByIndex) {
  Eigen::VectorXd costs(7);
  costs << 3.0, 1.0, 2.0, 1.0, 5.0, 2.0, 0.5;
  std::vector<std::pair<double, int>> pairs;
  for (int i = 0; i < costs.size(); ++i) pairs.emplace_back(costs[i], i);
  std::sort(pairs.begin(), pairs.end());
  for (int count : {0, 1, 3, 7, 10}) {
    const std::vector<int> lowest = LowestCostIndices(costs, count);
    ASSERT_EQ(lowest.size(), static_cast<size_t>(std::min(count, 7))) << count;
    for (size_t k = 0; k < lowest.size(); ++k) EXPECT_EQ(lowest[k], pairs[k].second) << count;
  }
}

TEST(ResampleParticlesTest, StatesAndMotionStayPaired) {
  ParticleSet set;
  set.states.resize(2, 3);
  set.states << 0, 1, 2, 10, 11, 12;
  set.motion.resize(1, 3);
  set.motion << 100, 101, 102;
  set.weights = Eigen::Vector3d(0.0, 0.0, 1.0);
  std::mt19937_64 rng(1);
  const ParticleSet out = ResampleParticles(set, 5, rng);
  ASSERT_EQ(out.size(), 5);
  for (int k = 0; k < 5; ++k) {
    EXPECT_EQ(out.states(0, k), 2);
    EXPECT_EQ(out.states(1, k), 12);
    EXPECT_EQ(out.motion(0, k), 102);
    EXPECT_DOUBLE_EQ(out.weights[k], 0.2);
  }
}

}  // namespace
}  // namespace llctrack
