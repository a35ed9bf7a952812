#include "llctrack/track/sampling.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "llctrack/util/error.h"

namespace llctrack {

Eigen::VectorXd CostsToLogWeights(const Eigen::VectorXd& costs, double temperature) {
  LLCTRACK_CHECK(temperature > 0) << "temperature " << temperature;
  Eigen::VectorXd log_weights(costs.size());
  for (Eigen::Index i = 0; i < costs.size(); ++i) {
    log_weights[i] = std::isfinite(costs[i]) ? -costs[i] / temperature
                                             : -std::numeric_limits<double>::infinity();
  }
  return log_weights;
}

double LogSumExp(const Eigen::VectorXd& log_values) {
  double max_value = -std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < log_values.size(); ++i) {
    if (std::isfinite(log_values[i])) max_value = std::max(max_value, log_values[i]);
  }
  if (!std::isfinite(max_value)) return -std::numeric_limits<double>::infinity();
  double sum = 0;
  for (Eigen::Index i = 0; i < log_values.size(); ++i) {
    if (std::isfinite(log_values[i])) sum += std::exp(log_values[i] - max_value);
  }
  return max_value + std::log(sum);
}

Eigen::VectorXd NormalizeLogWeights(const Eigen::VectorXd& log_weights) {
  const Eigen::Index n = log_weights.size();
  Eigen::VectorXd weights = Eigen::VectorXd::Zero(n);
  const double log_total = LogSumExp(log_weights);
  if (!std::isfinite(log_total)) {
    if (n > 0) weights.setConstant(1.0 / static_cast<double>(n));
    return weights;
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    if (std::isfinite(log_weights[i])) weights[i] = std::exp(log_weights[i] - log_total);
  }
  return weights;
}

double EffectiveSampleSize(const Eigen::VectorXd& weights) {
  const double sum = weights.sum();
  const double sum_squares = weights.squaredNorm();
  if (sum_squares <= 0) return 0;
  return sum * sum / sum_squares;
}

std::vector<int> SystematicResample(const Eigen::VectorXd& weights, int count,
                                    std::mt19937_64& rng) {
  LLCTRACK_CHECK(weights.size() > 0 && count >= 0);
  const double total = weights.sum();
  LLCTRACK_CHECK(total > 0 && std::isfinite(total)) << "weights sum to " << total;
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const double step = total / count;
  double position = uniform(rng) * step;
  std::vector<int> indices;
  indices.reserve(count);
  const int last = static_cast<int>(weights.size()) - 1;
  int i = 0;
  double cumulative = weights[0];
  for (int k = 0; k < count; ++k) {
    // Rounding can leave `position` a hair above the final cumulative sum;
    // the last index then takes it.
    while (position > cumulative && i < last) cumulative += weights[++i];
    indices.push_back(i);
    position += step;
  }
  return indices;
}

Eigen::MatrixXd GatherColumns(const Eigen::MatrixXd& source, const std::vector<int>& indices) {
  Eigen::MatrixXd out(source.rows(), static_cast<Eigen::Index>(indices.size()));
  for (size_t k = 0; k < indices.size(); ++k) {
    LLCTRACK_CHECK(indices[k] >= 0 && indices[k] < source.cols());
    out.col(static_cast<Eigen::Index>(k)) = source.col(indices[k]);
  }
  return out;
}

void AddGaussianNoise(const Eigen::VectorXd& sd, std::mt19937_64& rng, Eigen::MatrixXd* samples) {
  LLCTRACK_CHECK(sd.size() == samples->rows());
  std::normal_distribution<double> normal(0.0, 1.0);
  for (Eigen::Index c = 0; c < samples->cols(); ++c) {
    for (Eigen::Index r = 0; r < samples->rows(); ++r) {
      LLCTRACK_CHECK(sd[r] >= 0);
      if (sd[r] > 0) (*samples)(r, c) += sd[r] * normal(rng);
    }
  }
}

Eigen::MatrixXd SampleGaussian(const Eigen::VectorXd& mean, const Eigen::MatrixXd& lower_factor,
                               double scale, int count, std::mt19937_64& rng) {
  const Eigen::Index dim = mean.size();
  LLCTRACK_CHECK(lower_factor.rows() == dim && lower_factor.cols() == dim);
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::MatrixXd standard(dim, count);
  for (Eigen::Index c = 0; c < count; ++c) {
    for (Eigen::Index r = 0; r < dim; ++r) standard(r, c) = normal(rng);
  }
  Eigen::MatrixXd samples = lower_factor.triangularView<Eigen::Lower>() * standard;
  samples *= scale;
  samples.colwise() += mean;
  return samples;
}

Eigen::MatrixXd FlooredCholesky(const Eigen::MatrixXd& covariance, double variance_floor) {
  LLCTRACK_CHECK(variance_floor > 0 && covariance.rows() == covariance.cols());
  const Eigen::MatrixXd symmetric = 0.5 * (covariance + covariance.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(symmetric);
  Eigen::VectorXd values = eigen.eigenvalues();
  for (Eigen::Index i = 0; i < values.size(); ++i) {
    // A NaN eigenvalue (from a NaN covariance) also falls back to the floor.
    if (!(values[i] >= variance_floor)) values[i] = variance_floor;
  }
  const Eigen::MatrixXd repaired =
      eigen.eigenvectors() * values.asDiagonal() * eigen.eigenvectors().transpose();
  Eigen::LLT<Eigen::MatrixXd> llt(0.5 * (repaired + repaired.transpose()));
  LLCTRACK_CHECK(llt.info() == Eigen::Success);
  return llt.matrixL();
}

WeightedMoments ComputeWeightedMoments(const Eigen::MatrixXd& samples,
                                       const Eigen::VectorXd& weights, double variance_floor) {
  LLCTRACK_CHECK(samples.cols() == weights.size() && samples.cols() > 0);
  const double total = weights.sum();
  LLCTRACK_CHECK(total > 0 && std::isfinite(total));
  WeightedMoments moments;
  moments.mean = samples * weights / total;
  const Eigen::MatrixXd centred = samples.colwise() - moments.mean;
  moments.covariance = centred * (weights / total).asDiagonal() * centred.transpose();
  for (Eigen::Index i = 0; i < moments.covariance.rows(); ++i) {
    moments.covariance(i, i) = std::max(moments.covariance(i, i), variance_floor);
  }
  return moments;
}

ParticleSet ResampleParticles(const ParticleSet& particles, int count, std::mt19937_64& rng) {
  const std::vector<int> picked = SystematicResample(particles.weights, count, rng);
  ParticleSet out;
  out.states = GatherColumns(particles.states, picked);
  out.motion = GatherColumns(particles.motion, picked);
  out.weights = Eigen::VectorXd::Constant(count, 1.0 / count);
  return out;
}

std::vector<int> LowestCostIndices(const Eigen::VectorXd& costs, int count) {
  LLCTRACK_CHECK(count >= 0) << "count " << count;
  std::vector<int> order(costs.size());
  std::iota(order.begin(), order.end(), 0);
  count = std::min<int>(count, static_cast<int>(order.size()));
  std::partial_sort(order.begin(), order.begin() + count, order.end(), [&](int a, int b) {
    return costs[a] < costs[b] || (costs[a] == costs[b] && a < b);
  });
  order.resize(count);
  return order;
}

}  // namespace llctrack
