#include "llctrack/learn/llc.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "learn/synthetic_data.h"
#include "llctrack/learn/lle.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

struct Fixture {
  testing::Manifold manifold;
  Mfa mfa;
  MfaPosterior posterior;
  Eigen::SparseMatrix<double, Eigen::RowMajor> weights;
};

// A small S-curve in 10-D with its MFA and LLE weights.
Fixture MakeFixture() {
  std::mt19937_64 rng(21);
  Fixture f;
  f.manifold = testing::SCurve(600, 10, 0.02, 6.0, rng);
  MfaOptions options;
  options.components = 8;
  options.local_dim = 2;
  options.max_iterations = 40;
  f.mfa = FitMfa(f.manifold.points, options);
  f.posterior = f.mfa.Posterior(f.manifold.points);
  f.weights = ComputeLleWeights(f.manifold.points, LleOptions{});
  return f;
}

TEST(CoordinationBasisTest, RowsHoldResponsibilityWeightedCoordinatesAndOnes) {
  const Fixture f = MakeFixture();
  const Eigen::MatrixXd u = CoordinationBasis(f.posterior);
  ASSERT_EQ(u.rows(), 600);
  ASSERT_EQ(u.cols(), 8 * 3);
  for (int n = 0; n < 600; n += 37) {
    double r_sum = 0;
    for (int s = 0; s < 8; ++s) {
      const double r = f.posterior.responsibilities(n, s);
      EXPECT_DOUBLE_EQ(u(n, 3 * s + 2), r);
      EXPECT_DOUBLE_EQ(u(n, 3 * s), r * f.posterior.local_coordinates[s](n, 0));
      EXPECT_DOUBLE_EQ(u(n, 3 * s + 1), r * f.posterior.local_coordinates[s](n, 1));
      r_sum += r;
    }
    EXPECT_NEAR(r_sum, 1.0, 1e-12);
  }
}

TEST(CoordinateMfaTest, MeetsTheConstraintsAndTheCostIsTheEigenvalueSum) {
  const Fixture f = MakeFixture();
  LlcOptions options;
  options.latent_dim = 2;
  LlcSummary summary;
  const Coordination c = CoordinateMfa(f.posterior, f.weights, options, &summary);
  const Eigen::MatrixXd u = CoordinationBasis(f.posterior);
  ASSERT_EQ(c.latent.rows(), 600);
  ASSERT_EQ(c.latent.cols(), 2);
  EXPECT_LT((u * c.alignment - c.latent).cwiseAbs().maxCoeff(), 1e-9) << "G = U L";
  EXPECT_LT(c.latent.colwise().mean().cwiseAbs().maxCoeff(), 1e-10) << "Eq. 9";
  const Eigen::MatrixXd covariance = c.latent.transpose() * c.latent / 600.0;
  EXPECT_LT((covariance - Eigen::MatrixXd::Identity(2, 2)).cwiseAbs().maxCoeff(), 1e-6) << "Eq. 10";
  // The trivial eigenvalue is zero; the cost of Eq. 8 is the sum of the next
  // two (Tr(L^T A L) with L^T B L = I).
  ASSERT_EQ(summary.eigenvalues.size(), 3);
  EXPECT_NEAR(summary.eigenvalues[0], 0.0, 1e-9);
  const Eigen::MatrixXd moved = c.latent - f.weights * c.latent;
  EXPECT_NEAR(moved.squaredNorm(), summary.eigenvalues[1] + summary.eigenvalues[2],
              1e-6 * summary.eigenvalues.sum());
  EXPECT_NEAR(summary.cost_per_row * 600, moved.squaredNorm(), 1e-9);
}

TEST(CoordinateMfaTest, NoOtherFeasibleAlignmentHasALowerCost) {
  // Rayleigh-Ritz optimality, checked against random feasible L: any L with
  // L^T B L = I and zero mean costs at least the optimum.
  const Fixture f = MakeFixture();
  LlcOptions options;
  options.latent_dim = 2;
  LlcSummary summary;
  CoordinateMfa(f.posterior, f.weights, options, &summary);
  const double optimum = summary.eigenvalues[1] + summary.eigenvalues[2];
  const Eigen::MatrixXd u = CoordinationBasis(f.posterior);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::MatrixXd l(u.cols(), 2);
    for (int i = 0; i < l.size(); ++i) l.data()[i] = gauss(rng);
    Eigen::MatrixXd g = u * l;
    g.rowwise() -= g.colwise().mean();  // centring stays in the span: U e = 1
    // Whiten so that G^T G / N = I.
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(g.transpose() * g / 600.0);
    g = g * eig.operatorInverseSqrt();
    const double cost = (g - f.weights * g).squaredNorm();
    EXPECT_GE(cost, optimum * (1 - 1e-9));
  }
}

TEST(CoordinateMfaTest, RejectsMismatchedWeightsAndTooLargeLatentDim) {
  const Fixture f = MakeFixture();
  Eigen::SparseMatrix<double, Eigen::RowMajor> wrong(10, 10);
  EXPECT_THROW(CoordinateMfa(f.posterior, wrong, LlcOptions{}), Error);
  LlcOptions options;
  options.latent_dim = 8 * 3;  // needs S (d + 1) > latent_dim
  EXPECT_THROW(CoordinateMfa(f.posterior, f.weights, options), Error);
  options.latent_dim = 0;
  EXPECT_THROW(CoordinateMfa(f.posterior, f.weights, options), Error);
}

}  // namespace
}  // namespace llctrack
