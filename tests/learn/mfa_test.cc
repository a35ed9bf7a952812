#include "llctrack/learn/mfa.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <map>

#include "learn/synthetic_data.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

// A 3-component, d = 2 mixture in D = 8 with well separated means.
struct TrueMixture {
  std::vector<double> weights{0.5, 0.3, 0.2};
  std::vector<Eigen::VectorXd> means, noise;
  std::vector<Eigen::MatrixXd> loadings;

  explicit TrueMixture(std::mt19937_64& rng) {
    std::normal_distribution<double> gauss(0.0, 1.0);
    for (int s = 0; s < 3; ++s) {
      Eigen::VectorXd mean = Eigen::VectorXd::Zero(8);
      mean[s] = 12.0;
      Eigen::MatrixXd loading(8, 2);
      for (int i = 0; i < loading.size(); ++i) loading.data()[i] = gauss(rng);
      Eigen::VectorXd psi(8);
      for (int i = 0; i < 8; ++i) psi[i] = 0.05 + 0.05 * i / 7.0;
      means.push_back(mean);
      loadings.push_back(loading);
      noise.push_back(psi);
    }
  }
  Mfa AsMfa() const {
    std::vector<FactorAnalyzer> components;
    for (int s = 0; s < 3; ++s) components.push_back({weights[s], means[s], loadings[s], noise[s]});
    return Mfa(components);
  }
};

// log sum_s P(s) N(y; mu_s, Lambda Lambda^T + Psi) with dense D x D algebra:
// an independent check of the Woodbury evaluation.
double DenseLogLikelihood(const Mfa& mfa, const Eigen::VectorXd& y) {
  double max_term = -1e300;
  std::vector<double> terms;
  for (const FactorAnalyzer& fa : mfa.components()) {
    const Eigen::MatrixXd covariance =
        fa.loading * fa.loading.transpose() + Eigen::MatrixXd(fa.noise_variance.asDiagonal());
    const Eigen::LLT<Eigen::MatrixXd> llt(covariance);
    const Eigen::VectorXd e = y - fa.mean;
    const double log_det = 2 * Eigen::MatrixXd(llt.matrixL()).diagonal().array().log().sum();
    const double term =
        std::log(fa.weight) - 0.5 * (y.size() * std::log(2 * M_PI) + log_det + e.dot(llt.solve(e)));
    terms.push_back(term);
    max_term = std::max(max_term, term);
  }
  double sum = 0;
  for (double t : terms) sum += std::exp(t - max_term);
  return max_term + std::log(sum);
}

TEST(MfaTest, DensityAndPosteriorMatchDenseFormulas) {
  std::mt19937_64 rng(1);
  const TrueMixture truth(rng);
  const Mfa mfa = truth.AsMfa();
  const testing::MixtureSample sample =
      testing::SampleMixture(50, truth.weights, truth.means, truth.loadings, truth.noise, rng);
  const MfaPosterior posterior = mfa.Posterior(sample.points);
  for (int n = 0; n < 50; ++n) {
    const Eigen::VectorXd y = sample.points.row(n).transpose();
    EXPECT_NEAR(posterior.log_likelihood[n], DenseLogLikelihood(mfa, y), 1e-9);
    EXPECT_NEAR(posterior.responsibilities.row(n).sum(), 1.0, 1e-12);
    for (int s = 0; s < 3; ++s) {
      const FactorAnalyzer& fa = mfa.component(s);
      const Eigen::MatrixXd covariance =
          fa.loading * fa.loading.transpose() + Eigen::MatrixXd(fa.noise_variance.asDiagonal());
      // E[z | y, s] = Lambda^T C^-1 (y - mu): Gaussian conditioning, no Woodbury.
      const Eigen::VectorXd expected = fa.loading.transpose() * covariance.llt().solve(y - fa.mean);
      EXPECT_LT((posterior.local_coordinates[s].row(n).transpose() - expected).norm(), 1e-9);
      const Eigen::MatrixXd expected_cov =
          Eigen::MatrixXd::Identity(2, 2) -
          fa.loading.transpose() * covariance.llt().solve(fa.loading);
      EXPECT_LT((posterior.local_covariances[s] - expected_cov).norm(), 1e-9);
    }
  }
  EXPECT_NEAR(mfa.LogLikelihood(sample.points), posterior.log_likelihood.sum(), 1e-8);
}

TEST(MfaTest, ResponsibilitiesStayFiniteFarFromEveryComponent) {
  std::mt19937_64 rng(2);
  const Mfa mfa = TrueMixture(rng).AsMfa();
  const Eigen::MatrixXd far = Eigen::MatrixXd::Constant(2, 8, 1e4);
  const MfaPosterior posterior = mfa.Posterior(far);
  EXPECT_TRUE(posterior.responsibilities.allFinite());
  EXPECT_NEAR(posterior.responsibilities.row(0).sum(), 1.0, 1e-12);
  EXPECT_TRUE(std::isfinite(posterior.log_likelihood[0]));
}

TEST(MfaTest, EmNeverLowersTheLikelihoodAndFindsTheComponents) {
  std::mt19937_64 rng(3);
  const TrueMixture truth(rng);
  const testing::MixtureSample sample =
      testing::SampleMixture(900, truth.weights, truth.means, truth.loadings, truth.noise, rng);
  MfaOptions options;
  options.components = 3;
  options.local_dim = 2;
  options.seed = 7;
  MfaSummary summary;
  std::vector<double> reported;
  options.progress = [&](int iteration, double per_row) { reported.push_back(per_row); };
  const Mfa mfa = FitMfa(sample.points, options, &summary);

  ASSERT_TRUE(summary.reseed_iterations.empty());
  ASSERT_GE(summary.log_likelihood.size(), 3u);
  for (size_t i = 1; i < summary.log_likelihood.size(); ++i) {
    EXPECT_GE(summary.log_likelihood[i],
              summary.log_likelihood[i - 1] - 1e-9 * std::abs(summary.log_likelihood[i - 1]))
        << "EM lowered the likelihood at iteration " << i;
  }
  EXPECT_TRUE(summary.converged) << summary.message;
  EXPECT_EQ(reported.size(), static_cast<size_t>(summary.iterations));
  EXPECT_NEAR(summary.log_likelihood.back(), mfa.LogLikelihood(sample.points), 1e-6);
  // Maximum likelihood: at least as good as the generating parameters.
  EXPECT_GE(mfa.LogLikelihood(sample.points), truth.AsMfa().LogLikelihood(sample.points));

  // Hard assignments agree with the generating labels up to a permutation.
  const MfaPosterior posterior = mfa.Posterior(sample.points);
  std::map<std::pair<int, int>, int> table;
  for (int n = 0; n < 900; ++n) {
    int s;
    posterior.responsibilities.row(n).maxCoeff(&s);
    ++table[{sample.labels[n], s}];
  }
  int agreeing = 0;
  for (int label = 0; label < 3; ++label) {
    int best = 0;
    for (int s = 0; s < 3; ++s) best = std::max(best, table[{label, s}]);
    agreeing += best;
  }
  EXPECT_GE(agreeing, 895);
  // Weights and noise levels close to the truth.
  for (int s = 0; s < 3; ++s) {
    const FactorAnalyzer& fa = mfa.component(s);
    int label = 0;  // the generating component with the nearest mean
    for (int t = 1; t < 3; ++t) {
      if ((truth.means[t] - fa.mean).norm() < (truth.means[label] - fa.mean).norm()) label = t;
    }
    EXPECT_NEAR(fa.weight, truth.weights[label], 0.05);
    EXPECT_LT((fa.mean - truth.means[label]).norm(), 0.5);
    EXPECT_NEAR(fa.noise_variance.mean(), truth.noise[label].mean(), 0.03);
    // The loading spans the same subspace: Lambda Lambda^T is rotation-invariant.
    const Eigen::MatrixXd fitted = fa.loading * fa.loading.transpose();
    const Eigen::MatrixXd actual = truth.loadings[label] * truth.loadings[label].transpose();
    EXPECT_LT((fitted - actual).norm() / actual.norm(), 0.25);
  }
}

TEST(MfaTest, VarianceFloorHoldsOnDegenerateCoordinates) {
  // Coordinate 3 is constant and coordinate 2 nearly so: without a floor the
  // noise variance would collapse to zero.
  std::mt19937_64 rng(4);
  std::normal_distribution<double> gauss(0.0, 1.0);
  Eigen::MatrixXd data(400, 4);
  for (int n = 0; n < 400; ++n) {
    const double t = gauss(rng);
    data.row(n) << t, 2 * t + 0.1 * gauss(rng), 1e-9 * gauss(rng), 5.0;
  }
  MfaOptions options;
  options.components = 2;
  options.local_dim = 1;
  options.variance_floor = 1e-3;
  MfaSummary summary;
  const Mfa mfa = FitMfa(data, options, &summary);
  const Eigen::VectorXd variance =
      (data.rowwise() - data.colwise().mean()).colwise().squaredNorm() / 400.0;
  for (const FactorAnalyzer& fa : mfa.components()) {
    EXPECT_TRUE(fa.noise_variance.allFinite());
    for (int i = 0; i < 2; ++i) EXPECT_GE(fa.noise_variance[i], 1e-3 * variance[i] * (1 - 1e-12));
    EXPECT_GT(fa.noise_variance.minCoeff(), 0);
  }
  EXPECT_TRUE(std::isfinite(mfa.LogLikelihood(data)));
}

TEST(MfaTest, ReseedsAComponentThatLosesItsData) {
  // Two blobs, three components, and a re-seed threshold that the smallest
  // share cannot meet: the summary must record re-seeds and the model stay
  // valid (positive weights summing to one, finite parameters).
  std::mt19937_64 rng(5);
  std::normal_distribution<double> gauss(0.0, 1.0);
  Eigen::MatrixXd data(300, 3);
  for (int n = 0; n < 300; ++n) {
    const double offset = n < 150 ? -10 : 10;
    data.row(n) << offset + gauss(rng), gauss(rng), 0.3 * gauss(rng);
  }
  MfaOptions options;
  options.components = 3;
  options.local_dim = 1;
  options.max_iterations = 20;
  // Two blobs of 150 rows shared by three components: one blob's two halves
  // fall below 100 rows, the smallest threshold the 300 rows allow.
  options.min_component_rows = 100;
  MfaSummary summary;
  const Mfa mfa = FitMfa(data, options, &summary);
  EXPECT_FALSE(summary.reseed_iterations.empty());
  double total = 0;
  for (const FactorAnalyzer& fa : mfa.components()) {
    EXPECT_GT(fa.weight, 0);
    EXPECT_TRUE(fa.mean.allFinite() && fa.loading.allFinite() && fa.noise_variance.allFinite());
    total += fa.weight;
  }
  EXPECT_NEAR(total, 1.0, 1e-12);
  EXPECT_TRUE(std::isfinite(mfa.LogLikelihood(data)));
}

TEST(MfaTest, SameSeedSameModel) {
  std::mt19937_64 rng(6);
  const TrueMixture truth(rng);
  const Eigen::MatrixXd data =
      testing::SampleMixture(300, truth.weights, truth.means, truth.loadings, truth.noise, rng)
          .points;
  MfaOptions options;
  options.components = 4;
  options.local_dim = 2;
  options.max_iterations = 30;
  const Mfa a = FitMfa(data, options), b = FitMfa(data, options);
  for (int s = 0; s < 4; ++s) {
    EXPECT_EQ(a.component(s).mean, b.component(s).mean);
    EXPECT_EQ(a.component(s).loading, b.component(s).loading);
  }
}

TEST(MfaTest, RejectsInvalidInput) {
  MfaOptions options;
  options.components = 2;
  options.local_dim = 2;
  Eigen::MatrixXd data = Eigen::MatrixXd::Random(50, 4);
  options.local_dim = 4;  // not below D
  EXPECT_THROW(FitMfa(data, options), Error);
  options.local_dim = 2;
  EXPECT_THROW(FitMfa(data.topRows(5), options), Error);  // fewer than S (d + 2) rows
  data(7, 2) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(FitMfa(data, options), Error);
  options.variance_floor = 0;
  std::string why;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("variance_floor"), std::string::npos);
  EXPECT_THROW(FitMfa(Eigen::MatrixXd::Ones(50, 4), MfaOptions{}), Error);  // identical rows
}

}  // namespace
}  // namespace llctrack
