// Mixture of factor analyzers (MFA) fitted by EM (Ghahramani & Hinton 1996,
// "The EM algorithm for mixtures of factor analyzers", CRG-TR-96-1), the
// first stage of the paper's Algorithm 1 (Sec. 3.1, Eq. 1-3).
//
// Component s generates a D-vector y from a d-dimensional local coordinate
// z_s ~ N(0, I):
//     y = Lambda_s z_s + mu_s + u_s,   u_s ~ N(0, diag(psi_s))        (Eq. 1)
// so that y | s ~ N(mu_s, Lambda_s Lambda_s^T + diag(psi_s))            (Eq. 3).
// Unlike Ghahramani & Hinton's shared noise, each component has its own
// diagonal noise psi_s, as in Teh & Roweis' LLC, whose local models differ in
// scale. All densities are evaluated through the Woodbury
// identity, so the cost per point is O(D d^2), never O(D^3).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace llctrack {

struct MfaOptions {
  // S, the number of factor analyzers (paper, Sec. 3.2: 10;
  // docs/decisions/learn_factors.md).
  int components = 10;
  // d, the dimension of each local coordinate z_s (paper, Sec. 3.2: 3).
  int local_dim = 3;
  // EM iterations at most.
  int max_iterations = 500;
  // EM stops when one iteration raises the mean log-likelihood per data row
  // by less than this (nats per row).
  double tolerance = 1e-6;
  // Lower bound of every noise variance, relative to the data's own variance
  // in that coordinate: psi_s[i] >= variance_floor * Var(y[i]). It keeps a
  // component from collapsing onto a few rows (the likelihood of a mixture of
  // Gaussians is unbounded without it). 1e-3 means a noise standard deviation
  // of at least 3% of the coordinate's spread.
  double variance_floor = 1e-3;
  // An absolute lower bound of every noise variance, in squared data units;
  // the floor is the larger of the two.
  double min_noise_variance = 0;
  // A component whose responsibilities sum to fewer than this many rows is
  // re-seeded (see MfaSummary::reseeds). The default, d + 2 rows, is the
  // fewest that determine the component's mean and d-dimensional loading.
  // <= 0 means local_dim + 2.
  double min_component_rows = 0;
  // Lloyd iterations of the k-means initialisation.
  int kmeans_iterations = 100;
  // Seed of the k-means++ initialisation; the same seed gives the same model.
  std::uint64_t seed = 1;
  // Called after every EM iteration with its 1-based number and the mean
  // log-likelihood per row of the model it produced; may be empty.
  std::function<void(int iteration, double loglik_per_row)> progress;

  bool Check(std::string* error) const;
};

// One factor analyzer. Shapes: D = data dimension, d = local dimension.
struct FactorAnalyzer {
  double weight = 0;               // P(s), the mixing proportion
  Eigen::VectorXd mean;            // mu_s, D
  Eigen::MatrixXd loading;         // Lambda_s, D x d
  Eigen::VectorXd noise_variance;  // psi_s, D, diagonal of the noise covariance
};

// What the mixture says about a batch of rows.
struct MfaPosterior {
  // N x S, r_ns = P(s | y_n); each row sums to one.
  Eigen::MatrixXd responsibilities;
  // S matrices N x d: E[z_s | y_n, s], the expected local coordinates z_ns.
  std::vector<Eigen::MatrixXd> local_coordinates;
  // d x d per component: Cov[z_s | y_n, s] (the same for every row).
  std::vector<Eigen::MatrixXd> local_covariances;
  // N, log p(y_n) under the mixture.
  Eigen::VectorXd log_likelihood;
};

class Mfa {
 public:
  Mfa() = default;
  // Components must share D and d and have positive noise variances; their
  // weights are used as given (they should sum to one).
  explicit Mfa(std::vector<FactorAnalyzer> components);

  int num_components() const { return static_cast<int>(components_.size()); }
  int dim() const;        // D
  int local_dim() const;  // d
  const std::vector<FactorAnalyzer>& components() const { return components_; }
  const FactorAnalyzer& component(int s) const { return components_[s]; }

  // Responsibilities (log-sum-exp normalised), local coordinates and
  // log-likelihoods for the rows of `data` (N x D).
  MfaPosterior Posterior(const Eigen::MatrixXd& data) const;
  // N x S, log P(s) + log p(y_n | s).
  Eigen::MatrixXd JointLogDensities(const Eigen::MatrixXd& data) const;
  // Sum over rows of log p(y_n).
  double LogLikelihood(const Eigen::MatrixXd& data) const;

 private:
  // Per-component quantities of the Woodbury identity, derived once.
  struct Cache {
    Eigen::VectorXd inverse_noise;         // 1 / psi_s
    Eigen::MatrixXd posterior_covariance;  // M_s^-1, M_s = I + Lambda^T Psi^-1 Lambda
    double log_normaliser = 0;             // -0.5 (D log 2 pi + log det C_s)
  };
  void BuildCache();

  std::vector<FactorAnalyzer> components_;
  std::vector<Cache> cache_;
};

struct MfaSummary {
  // Total log-likelihood of the data after each completed M-step; entry 0 is
  // the initial (k-means) model. EM never lowers it, except across a re-seed.
  std::vector<double> log_likelihood;
  int iterations = 0;      // M-steps performed
  bool converged = false;  // the tolerance was met before max_iterations
  // Iterations (1-based) whose M-step re-seeded an emptied component: the
  // component restarts at the row the mixture explains worst, sharing the
  // noise model and loading of the heaviest component, which takes half of
  // its weight. Such an iteration may lower the likelihood.
  std::vector<int> reseed_iterations;
  std::string message;
};

// Fits an MFA to the rows of `data` (N x D). Initialisation: k-means++ /
// Lloyd clusters (seeded by options.seed), then per cluster a probabilistic
// PCA (Tipping & Bishop 1999) for the loading and noise. Throws
// llctrack::Error for invalid options, non-finite data or fewer rows than
// S * (d + 2).
Mfa FitMfa(const Eigen::MatrixXd& data, const MfaOptions& options, MfaSummary* summary = nullptr);

}  // namespace llctrack
