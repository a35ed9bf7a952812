#include "llctrack/learn/latent_model.h"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include "learn/synthetic_data.h"
#include "llctrack/learn/lle.h"

namespace llctrack {
namespace {

struct Learned {
  testing::Manifold manifold;
  MfaPosterior posterior;
  Coordination coordination;
  LatentModel model;
};

Learned Learn() {
  std::mt19937_64 rng(31);
  Learned l;
  l.manifold = testing::SCurve(500, 8, 0.02, 3.0, rng);
  MfaOptions options;
  options.components = 6;
  options.local_dim = 2;
  options.max_iterations = 30;
  Mfa mfa = FitMfa(l.manifold.points, options);
  l.posterior = mfa.Posterior(l.manifold.points);
  LlcOptions llc;
  llc.latent_dim = 2;
  l.coordination =
      CoordinateMfa(l.posterior, ComputeLleWeights(l.manifold.points, LleOptions{}), llc);
  l.model = LatentModel::FromCoordination(PoseScaling::Identity(8), std::move(mfa), l.posterior,
                                          l.coordination);
  return l;
}

TEST(LatentModelTest, EmbedOfTheTrainingRowsIsTheCoordination) {
  const Learned l = Learn();
  EXPECT_EQ(l.model.dim(), 8);
  EXPECT_EQ(l.model.local_dim(), 2);
  EXPECT_EQ(l.model.latent_dim(), 2);
  EXPECT_EQ(l.model.num_components(), 6);
  const Eigen::MatrixXd latent = l.model.Embed(l.manifold.points);
  EXPECT_LT((latent - l.coordination.latent).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(LatentModelTest, MapsAreTheBlocksOfL) {
  const Learned l = Learn();
  for (int s = 0; s < 6; ++s) {
    const Eigen::MatrixXd block = l.coordination.alignment.middleRows(3 * s, 3);
    EXPECT_EQ(l.model.maps()[s].latent_from_local, block.topRows(2).transpose());
    EXPECT_EQ(l.model.maps()[s].offset, block.row(2).transpose());
  }
}

TEST(LatentModelTest, ClustersAreResponsibilityWeightedMoments) {
  const Learned l = Learn();
  const Eigen::MatrixXd& g = l.coordination.latent;
  double weight_sum = 0;
  for (int s = 0; s < 6; ++s) {
    const Eigen::VectorXd r = l.posterior.responsibilities.col(s);
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (int n = 0; n < g.rows(); ++n) mean += r[n] * g.row(n).transpose();
    mean /= r.sum();
    Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();
    for (int n = 0; n < g.rows(); ++n) {
      const Eigen::Vector2d e = g.row(n).transpose() - mean;
      covariance += r[n] * e * e.transpose();
    }
    covariance /= r.sum();
    const LatentCluster& cluster = l.model.clusters()[s];
    EXPECT_NEAR(cluster.weight, r.sum() / g.rows(), 1e-12);
    EXPECT_LT((cluster.mean - mean).norm(), 1e-9);
    EXPECT_LT((cluster.covariance - covariance).cwiseAbs().maxCoeff(), 2e-6);  // ridge 1e-6
    weight_sum += cluster.weight;
  }
  EXPECT_NEAR(weight_sum, 1.0, 1e-9);
}

TEST(LatentModelTest, ClusterPosteriorIsBayesRuleOverTheClusterGaussians) {
  const Learned l = Learn();
  const Eigen::MatrixXd g = l.coordination.latent.topRows(30);
  const Eigen::MatrixXd posterior = l.model.ClusterPosterior(g);
  for (int n = 0; n < 30; ++n) {
    Eigen::VectorXd joint(6);
    for (int s = 0; s < 6; ++s) {
      const LatentCluster& c = l.model.clusters()[s];
      const Eigen::Vector2d e = g.row(n).transpose() - c.mean;
      joint[s] = c.weight * std::exp(-0.5 * e.dot(c.covariance.inverse() * e)) /
                 (2 * M_PI * std::sqrt(c.covariance.determinant()));
    }
    const Eigen::VectorXd expected = joint / joint.sum();
    EXPECT_LT((posterior.row(n).transpose() - expected).cwiseAbs().maxCoeff(), 1e-9);
  }
  // Far from every cluster the naive ratio underflows to 0/0; log-sum-exp does not.
  const Eigen::MatrixXd far = l.model.ClusterPosterior(Eigen::MatrixXd::Constant(1, 2, 1e6));
  EXPECT_TRUE(far.allFinite());
  EXPECT_NEAR(far.sum(), 1.0, 1e-12);
}

TEST(LatentModelTest, ReconstructionIsTheClusterWeightedLocalPrediction) {
  // Independent evaluation of E[y | g] from the stored parameters.
  const Learned l = Learn();
  const Eigen::MatrixXd g = l.coordination.latent.topRows(20);
  const Eigen::MatrixXd membership = l.model.ClusterPosterior(g);
  const Eigen::MatrixXd reconstructed = l.model.Reconstruct(g);
  for (int n = 0; n < 20; ++n) {
    Eigen::VectorXd expected = Eigen::VectorXd::Zero(8);
    for (int s = 0; s < 6; ++s) {
      const LocalToLatent& map = l.model.maps()[s];
      const Eigen::MatrixXd t = map.latent_from_local;
      const Eigen::MatrixXd cov = t * t.transpose() + map.residual_covariance;
      const Eigen::VectorXd z = t.transpose() * cov.inverse() * (g.row(n).transpose() - map.offset);
      const FactorAnalyzer& fa = l.model.mfa().component(s);
      expected += membership(n, s) * (fa.loading * z + fa.mean);
    }
    EXPECT_LT((reconstructed.row(n).transpose() - expected).norm(), 1e-9);
  }
}

TEST(PoseScalingTest, StandardizingRoundTripsAndLeavesConstantColumns) {
  Eigen::MatrixXd poses(4, 3);
  poses << 1, 10, 7, 2, 20, 7, 3, 30, 7, 4, 40, 7;
  const PoseScaling scaling = PoseScaling::Standardizing(poses);
  EXPECT_NEAR(scaling.center[1], 25, 1e-12);
  EXPECT_NEAR(scaling.scale[1], std::sqrt(125.0), 1e-12);
  EXPECT_EQ(scaling.scale[2], 1.0) << "a constant column keeps scale 1";
  const Eigen::MatrixXd scaled = scaling.Apply(poses);
  EXPECT_NEAR((scaled.col(0).array().square().mean()), 1.0, 1e-12);
  EXPECT_LT((scaling.Invert(scaled) - poses).cwiseAbs().maxCoeff(), 1e-12);
  const PoseScaling identity = PoseScaling::Identity(3);
  EXPECT_EQ(identity.Apply(poses), poses);
}

}  // namespace
}  // namespace llctrack
