#include "learn/gplvm_objective.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "llctrack/learn/gplvm.h"

namespace llctrack {
namespace {

struct SmallProblem {
  Eigen::MatrixXd poses;
  internal::GplvmParameters parameters;  // latent and kernel; active from Unpack
  std::vector<int> active_indices;
};

// Active frames 0, 3, 6, ... (m of them).
SmallProblem MakeSmallProblem(int n, int m, int d, int q) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal(0, 1);
  SmallProblem p;
  p.poses.resize(n, d);
  for (int i = 0; i < n * d; ++i) p.poses.data()[i] = 0.5 * normal(rng);
  p.poses = p.poses.rowwise() - p.poses.colwise().mean();
  p.parameters.latent.resize(n, q);
  for (int i = 0; i < n * q; ++i) p.parameters.latent.data()[i] = normal(rng);
  for (int k = 0; k < m; ++k) p.active_indices.push_back((3 * k) % n);
  p.parameters.kernel = {0.7, 1.3, 0.05, 0.1};
  return p;
}

// Eq. 3 computed densely: Q = K_fu K_uu^-1 K_uf formed explicitly, then the
// N x N Gaussian log density, with no matrix inversion lemma.
double DenseObjective(const Eigen::MatrixXd& y, const internal::GplvmParameters& p, bool exact_gp) {
  const GplvmKernel& k = p.kernel;
  const auto covariance = [&](const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
    Eigen::MatrixXd c(a.rows(), b.rows());
    for (Eigen::Index i = 0; i < a.rows(); ++i)
      for (Eigen::Index j = 0; j < b.rows(); ++j)
        c(i, j) = k.rbf_variance *
                      std::exp(-0.5 * k.inverse_width * (a.row(i) - b.row(j)).squaredNorm()) +
                  k.bias;
    return c;
  };
  const Eigen::Index n = y.rows(), d = y.cols();
  Eigen::MatrixXd c;
  if (exact_gp) {
    c = covariance(p.latent, p.latent);
  } else {
    Eigen::MatrixXd k_uu = covariance(p.active, p.active);
    k_uu.diagonal().array() += k.rbf_variance * internal::kActiveSetJitter;
    const Eigen::MatrixXd k_fu = covariance(p.latent, p.active);
    c = k_fu * k_uu.ldlt().solve(k_fu.transpose());
  }
  c.diagonal().array() += k.noise_variance;
  const Eigen::LLT<Eigen::MatrixXd> llt(c);
  const double log_det = 2 * llt.matrixLLT().diagonal().array().log().sum();
  return 0.5 * d * log_det + 0.5 * (y.transpose() * llt.solve(y)).trace() +
         0.5 * n * d * std::log(2 * M_PI) + 0.5 * p.latent.squaredNorm();
}

TEST(GplvmObjective, MatchesDenseComputation) {
  const SmallProblem p = MakeSmallProblem(40, 9, 5, 3);
  const internal::GplvmObjective objective(p.poses, 3, p.active_indices, 1e-6);
  const Eigen::VectorXd theta = objective.Pack(p.parameters);
  const internal::GplvmParameters unpacked = objective.Unpack(theta);
  ASSERT_EQ(unpacked.active.rows(), 9);
  EXPECT_EQ(unpacked.active.row(4), p.parameters.latent.row(12));
  const double value = objective(theta, nullptr);
  EXPECT_NEAR(value, DenseObjective(p.poses, unpacked, false), 1e-9 * std::abs(value));
}

TEST(GplvmObjective, EqualsExactGpWhenActiveSetIsTheData) {
  SmallProblem p = MakeSmallProblem(30, 30, 4, 2);
  std::vector<int> all(30);
  for (int i = 0; i < 30; ++i) all[i] = i;
  const internal::GplvmObjective objective(p.poses, 2, all, 1e-6);
  const Eigen::VectorXd theta = objective.Pack(p.parameters);
  const double value = objective(theta, nullptr);
  // Only the 1e-6 a jitter on K_uu separates DTC from the exact GP here.
  EXPECT_NEAR(value, DenseObjective(p.poses, objective.Unpack(theta), true),
              1e-5 * std::abs(value));
}

TEST(GplvmObjective, GradientMatchesFiniteDifferences) {
  const SmallProblem p = MakeSmallProblem(25, 6, 4, 3);
  const double floor = 1e-3;
  const internal::GplvmObjective objective(p.poses, 3, p.active_indices, floor);
  const Eigen::VectorXd theta = objective.Pack(p.parameters);
  Eigen::VectorXd analytic;
  ASSERT_TRUE(std::isfinite(objective(theta, &analytic)));
  ASSERT_EQ(analytic.size(), 25 * 3 + 4);
  const std::vector<std::string> hyper = {"ln a", "ln g", "ln b", "ln(w - floor)"};
  for (Eigen::Index i = 0; i < theta.size(); ++i) {
    const double h = 1e-5;
    Eigen::VectorXd plus = theta, minus = theta;
    plus[i] += h;
    minus[i] -= h;
    const double numeric = (objective(plus, nullptr) - objective(minus, nullptr)) / (2 * h);
    const std::string what = i < 75 ? "X" : hyper[i - 75];
    EXPECT_NEAR(analytic[i], numeric, 1e-6 * std::max(1.0, std::abs(numeric)))
        << "parameter " << i << " (" << what << ")";
  }
}

TEST(GplvmObjective, BackConstrainedGradientMatchesFiniteDifferences) {
  const SmallProblem p = MakeSmallProblem(20, 5, 4, 3);
  const internal::GplvmObjective inner(p.poses, 3, p.active_indices, 1e-3);
  const internal::BackConstrainedObjective objective(inner, p.poses, 0.8);
  // FromInner then ToInner gives back X up to the ridge's effect.
  const Eigen::VectorXd inner_theta = inner.Pack(p.parameters);
  const Eigen::VectorXd theta = objective.FromInner(inner_theta, 1e-9);
  EXPECT_LT((objective.ToInner(theta) - inner_theta).lpNorm<Eigen::Infinity>(), 1e-5);
  EXPECT_EQ(theta.tail<4>(), inner_theta.tail<4>());

  Eigen::VectorXd analytic;
  const Eigen::VectorXd at = objective.FromInner(inner_theta, 1e-2);
  ASSERT_TRUE(std::isfinite(objective(at, &analytic)));
  for (Eigen::Index i = 0; i < at.size(); ++i) {
    const double h = 1e-5;
    Eigen::VectorXd plus = at, minus = at;
    plus[i] += h;
    minus[i] -= h;
    const double numeric = (objective(plus, nullptr) - objective(minus, nullptr)) / (2 * h);
    EXPECT_NEAR(analytic[i], numeric, 1e-6 * std::max(1.0, std::abs(numeric))) << "parameter " << i;
  }
}

TEST(GplvmObjective, UndefinedWhenActiveSetIsDegenerate) {
  // A zero RBF variance leaves K_uu = b 11^T singular even with the jitter
  // (which scales with a).
  SmallProblem p = MakeSmallProblem(10, 3, 2, 2);
  const internal::GplvmObjective objective(p.poses, 2, p.active_indices, 1e-6);
  Eigen::VectorXd theta = objective.Pack(p.parameters);
  theta[theta.size() - 4] = -800;  // a = exp(-800) = 0
  Eigen::VectorXd gradient;
  EXPECT_EQ(objective(theta, &gradient), std::numeric_limits<double>::infinity());
}

}  // namespace
}  // namespace llctrack
