// Synthetic data sets with known structure for the learning tests.
#pragma once

#include <Eigen/Core>
#include <Eigen/QR>
#include <cmath>
#include <random>
#include <vector>

namespace llctrack::testing {

// Points on an S-curve (a 2-D manifold in 3-D: an S of arc length 3 pi,
// extruded over `height_range`), mapped into `dim`-D by a
// random isometry, plus isotropic Gaussian noise of `noise` per coordinate.
// Every call draws its own isometry: split one call's rows into training and
// held-out sets.
struct Manifold {
  Eigen::MatrixXd points;       // N x dim, noisy
  Eigen::MatrixXd clean;        // N x dim, on the manifold
  Eigen::MatrixXd coordinates;  // N x 2, true manifold coordinates (arc angle, height)

  Manifold Rows(int first, int count) const {
    return {points.middleRows(first, count), clean.middleRows(first, count),
            coordinates.middleRows(first, count)};
  }
};

inline Manifold SCurve(int n, int dim, double noise, double height_range, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  Eigen::MatrixXd random(dim, 3);
  for (int i = 0; i < random.size(); ++i) random.data()[i] = gauss(rng);
  const Eigen::MatrixXd embed = Eigen::HouseholderQR<Eigen::MatrixXd>(random).householderQ() *
                                Eigen::MatrixXd::Identity(dim, 3);  // dim x 3, orthonormal
  Manifold m;
  m.points.resize(n, dim);
  m.clean.resize(n, dim);
  m.coordinates.resize(n, 2);
  for (int i = 0; i < n; ++i) {
    const double t = 3.0 * M_PI * (unit(rng) - 0.5);
    const double height = height_range * unit(rng);
    const Eigen::Vector3d p(std::sin(t), height, (t >= 0 ? 1.0 : -1.0) * (std::cos(t) - 1.0));
    m.coordinates.row(i) << t, height;
    m.clean.row(i) = (embed * p).transpose();
    for (int j = 0; j < dim; ++j) m.points(i, j) = m.clean(i, j) + noise * gauss(rng);
  }
  return m;
}

// R^2 of the best affine fit of `target` (N) from the columns of `features`
// (N x k) plus a constant.
inline double AffineFitR2(const Eigen::MatrixXd& features, const Eigen::VectorXd& target) {
  Eigen::MatrixXd design(features.rows(), features.cols() + 1);
  design << features, Eigen::VectorXd::Ones(features.rows());
  const Eigen::VectorXd coefficients = design.colPivHouseholderQr().solve(target);
  const double residual = (design * coefficients - target).squaredNorm();
  const double total = (target.array() - target.mean()).matrix().squaredNorm();
  return 1.0 - residual / total;
}

}  // namespace llctrack::testing

namespace llctrack::testing {

// Rows drawn from a mixture of factor analyzers: component s (chosen with
// probability weights[s]) gives mean_s + loading_s z + noise, z ~ N(0, I).
struct MixtureSample {
  Eigen::MatrixXd points;  // N x D
  Eigen::VectorXi labels;  // N, generating component
};

inline MixtureSample SampleMixture(int n, const std::vector<double>& weights,
                                   const std::vector<Eigen::VectorXd>& means,
                                   const std::vector<Eigen::MatrixXd>& loadings,
                                   const std::vector<Eigen::VectorXd>& noise_variances,
                                   std::mt19937_64& rng) {
  std::discrete_distribution<int> pick(weights.begin(), weights.end());
  std::normal_distribution<double> gauss(0.0, 1.0);
  const Eigen::Index dim = means[0].size();
  MixtureSample sample;
  sample.points.resize(n, dim);
  sample.labels.resize(n);
  for (int i = 0; i < n; ++i) {
    const int s = pick(rng);
    Eigen::VectorXd z(loadings[s].cols());
    for (Eigen::Index k = 0; k < z.size(); ++k) z[k] = gauss(rng);
    Eigen::VectorXd y = means[s] + loadings[s] * z;
    for (Eigen::Index j = 0; j < dim; ++j) y[j] += std::sqrt(noise_variances[s][j]) * gauss(rng);
    sample.points.row(i) = y.transpose();
    sample.labels[i] = s;
  }
  return sample;
}

}  // namespace llctrack::testing
