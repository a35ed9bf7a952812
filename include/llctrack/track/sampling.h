// Sampling, weighting and resampling shared by every tracker (MHT, PF, APF,
// GPLVM-PF): one implementation of each step, no per-tracker variants.
//
// Shapes: a batch of hypotheses is a matrix with one hypothesis per COLUMN
// (Eigen is column-major, so a hypothesis is contiguous). Weights are vectors
// with one entry per column.
//
// Costs and likelihoods. The likelihood engine returns a cost per hypothesis
// that the paper (Sec. 3.3) takes as proportional to the negative
// log-likelihood:  p(z | X) ∝ exp(-cost / temperature). The temperature is in
// cost units: a hypothesis `temperature` worse than another is e times less
// likely. Every weight is normalised by log-sum-exp, so costs of any size
// never underflow to all-zero weights.
//
// Every random draw takes the caller's std::mt19937_64, so the same seed
// gives the same samples.
#pragma once

#include <Eigen/Core>
#include <random>
#include <vector>

namespace llctrack {

// log p = -cost / temperature for every entry (Sec. 3.3). Non-finite costs
// map to -infinity (zero weight). Requires temperature > 0.
Eigen::VectorXd CostsToLogWeights(const Eigen::VectorXd& costs, double temperature);

// log(sum(exp(v))) computed stably; -infinity when v is empty or all -inf.
double LogSumExp(const Eigen::VectorXd& log_values);

// Weights summing to one from log weights (log-sum-exp). Entries that are not
// finite get weight zero; when no entry is finite the weights are uniform.
Eigen::VectorXd NormalizeLogWeights(const Eigen::VectorXd& log_weights);

// (sum w)^2 / sum w^2, in [1, N] for non-negative weights not all zero.
double EffectiveSampleSize(const Eigen::VectorXd& weights);

// Systematic resampling (Kitagawa 1996): `count` indices into `weights`
// (non-negative, not all zero), drawn with one uniform offset, so index i
// appears floor or ceil of count * w_i times. Indices are non-decreasing.
std::vector<int> SystematicResample(const Eigen::VectorXd& weights, int count,
                                    std::mt19937_64& rng);

// The columns of `source` listed by `indices`, in that order.
Eigen::MatrixXd GatherColumns(const Eigen::MatrixXd& source, const std::vector<int>& indices);

// Adds independent N(0, sd[r]^2) noise to row r of every column of *samples.
// sd has samples->rows() entries, each >= 0 (a zero leaves the row alone).
void AddGaussianNoise(const Eigen::VectorXd& sd, std::mt19937_64& rng, Eigen::MatrixXd* samples);

// `count` draws of N(mean, L L^T) as columns, L lower triangular (e.g. a
// Cholesky factor), scaled by `scale` (the draws are mean + scale * L * n).
Eigen::MatrixXd SampleGaussian(const Eigen::VectorXd& mean, const Eigen::MatrixXd& lower_factor,
                               double scale, int count, std::mt19937_64& rng);

// Lower Cholesky factor of a symmetric covariance, after raising every
// eigenvalue to at least `variance_floor` (> 0), so it always exists.
Eigen::MatrixXd FlooredCholesky(const Eigen::MatrixXd& covariance, double variance_floor);

// Weighted mean and covariance of the columns (weights non-negative, not all
// zero; they need not sum to one). The covariance is the weighted second
// moment about the mean, floored on the diagonal by `variance_floor`.
struct WeightedMoments {
  Eigen::VectorXd mean;
  Eigen::MatrixXd covariance;
};
WeightedMoments ComputeWeightedMoments(const Eigen::MatrixXd& samples,
                                       const Eigen::VectorXd& weights, double variance_floor);

// Indices of the min(count, size) lowest costs, lowest first; equal costs
// by index (so the order is deterministic). count >= 0.
std::vector<int> LowestCostIndices(const Eigen::VectorXd& costs, int count);

// A weighted particle set: states (one column per particle) and per-particle
// hidden motion (e.g. velocities; may have zero rows), resampled together.
struct ParticleSet {
  Eigen::MatrixXd states;
  Eigen::MatrixXd motion;
  Eigen::VectorXd weights;  // sums to one

  int size() const { return static_cast<int>(states.cols()); }
};

// Systematic resampling of the whole set (states and motion together) to
// `count` particles of equal weight.
ParticleSet ResampleParticles(const ParticleSet& particles, int count, std::mt19937_64& rng);

}  // namespace llctrack
