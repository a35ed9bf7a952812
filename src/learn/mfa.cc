#include "llctrack/learn/mfa.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <sstream>

#include "llctrack/learn/kmeans.h"
#include "llctrack/util/check_failure.h"
#include "llctrack/util/error.h"
#include "llctrack/util/signals.h"

namespace llctrack {
namespace {

constexpr double kLog2Pi = 1.8378770664093454836;

// Row-wise log-sum-exp of an N x S matrix.
Eigen::VectorXd RowLogSumExp(const Eigen::MatrixXd& values) {
  const Eigen::VectorXd row_max = values.rowwise().maxCoeff();
  return row_max.array() + (values.colwise() - row_max).array().exp().rowwise().sum().log();
}

// Per-coordinate noise floor: variance_floor * Var(y[i]). A coordinate that
// never varies still gets a positive floor (relative to the mean variance),
// so the density stays finite.
Eigen::VectorXd NoiseFloor(const Eigen::MatrixXd& data, double variance_floor,
                           double min_noise_variance) {
  const Eigen::RowVectorXd mean = data.colwise().mean();
  const Eigen::VectorXd variance =
      (data.rowwise() - mean).colwise().squaredNorm().transpose() / data.rows();
  const double typical = variance.mean();
  if (!(typical > 0)) throw Error("mixture of factor analyzers: all data rows are identical");
  return (variance_floor * variance.cwiseMax(1e-9 * typical)).cwiseMax(min_noise_variance);
}

// Probabilistic PCA of one cluster (Tipping & Bishop 1999): the loading spans
// the top-d principal directions, scaled by the variance above the noise.
FactorAnalyzer PpcaOfCluster(const Eigen::MatrixXd& members, int local_dim, double weight,
                             const Eigen::VectorXd& floor) {
  FactorAnalyzer fa;
  fa.weight = weight;
  fa.mean = members.colwise().mean().transpose();
  const Eigen::MatrixXd centred = members.rowwise() - fa.mean.transpose();
  const Eigen::MatrixXd covariance = centred.transpose() * centred / members.rows();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(covariance);
  const Eigen::Index dim = covariance.rows();
  // Eigenvalues ascend: the last local_dim are the principal ones.
  const double residual = std::max(eigen.eigenvalues().head(dim - local_dim).mean(), floor.mean());
  const Eigen::VectorXd principal = eigen.eigenvalues().tail(local_dim);
  fa.loading = eigen.eigenvectors().rightCols(local_dim) *
               (principal.array() - residual).max(0.0).sqrt().matrix().asDiagonal();
  fa.noise_variance = (covariance.diagonal() - fa.loading.rowwise().squaredNorm()).cwiseMax(floor);
  return fa;
}

Mfa InitialiseFromKMeans(const Eigen::MatrixXd& data, const MfaOptions& options,
                         const Eigen::VectorXd& floor) {
  KMeansOptions kmeans_options;
  kmeans_options.clusters = options.components;
  kmeans_options.max_iterations = options.kmeans_iterations;
  std::mt19937_64 rng(options.seed);
  const KMeansResult clusters = KMeans(data, kmeans_options, rng);
  std::vector<FactorAnalyzer> components;
  for (int s = 0; s < options.components; ++s) {
    Eigen::MatrixXd members(std::max(clusters.counts[s], 1), data.cols());
    if (clusters.counts[s] == 0) members.row(0) = clusters.centroids.row(s);
    for (Eigen::Index n = 0, row = 0; n < data.rows(); ++n) {
      if (clusters.assignment[n] == s) members.row(row++) = data.row(n);
    }
    const double weight = std::max(clusters.counts[s], 1) / static_cast<double>(data.rows());
    components.push_back(PpcaOfCluster(members, options.local_dim, weight, floor));
  }
  double total = 0;
  for (const auto& fa : components) total += fa.weight;
  for (auto& fa : components) fa.weight /= total;
  return Mfa(std::move(components));
}

// The sufficient statistics of one component's M-step (Ghahramani & Hinton,
// Eq. 15-16 with the per-component noise): with z~ = [z; 1] and
// h_n = r_ns,
//   [Lambda mu] = (sum h y E[z~]^T) (sum h E[z~ z~^T])^-1
//   psi         = diag(sum h y y^T - [Lambda mu] sum h E[z~] y^T) / sum h.
FactorAnalyzer MStepComponent(const Eigen::MatrixXd& data, const Eigen::VectorXd& h,
                              const Eigen::MatrixXd& local_coordinates,
                              const Eigen::MatrixXd& local_covariance,
                              const Eigen::VectorXd& floor) {
  const Eigen::Index d = local_coordinates.cols();
  const double total = h.sum();
  Eigen::MatrixXd augmented(data.rows(), d + 1);
  augmented << local_coordinates, Eigen::VectorXd::Ones(data.rows());
  const Eigen::MatrixXd weighted = h.asDiagonal() * augmented;       // N x (d+1)
  const Eigen::MatrixXd cross = data.transpose() * weighted;         // D x (d+1)
  Eigen::MatrixXd second_moment = augmented.transpose() * weighted;  // (d+1) x (d+1)
  second_moment.topLeftCorner(d, d) += total * local_covariance;
  const Eigen::MatrixXd loading_and_mean =
      second_moment.ldlt().solve(cross.transpose()).transpose();  // D x (d+1)
  FactorAnalyzer fa;
  fa.weight = total / data.rows();
  fa.loading = loading_and_mean.leftCols(d);
  fa.mean = loading_and_mean.col(d);
  const Eigen::VectorXd weighted_square = data.cwiseAbs2().transpose() * h;  // D
  const Eigen::VectorXd explained = loading_and_mean.cwiseProduct(cross).rowwise().sum();
  fa.noise_variance = ((weighted_square - explained) / total).cwiseMax(floor);
  return fa;
}

// Restarts component `empty` at `row`, splitting the heaviest component.
void Reseed(std::vector<FactorAnalyzer>& components, int empty, const Eigen::VectorXd& row) {
  int heaviest = 0;
  for (int s = 1; s < static_cast<int>(components.size()); ++s) {
    if (components[s].weight > components[heaviest].weight) heaviest = s;
  }
  components[heaviest].weight *= 0.5;
  FactorAnalyzer restarted = components[heaviest];
  restarted.mean = row;
  components[empty] = std::move(restarted);
}

struct MStepResult {
  Mfa mfa;
  bool reseeded = false;
};

MStepResult MStep(const Eigen::MatrixXd& data, const MfaPosterior& posterior,
                  const Eigen::VectorXd& floor, double min_rows) {
  const int count = static_cast<int>(posterior.local_coordinates.size());
  std::vector<FactorAnalyzer> components(count);
  std::vector<int> emptied;
  for (int s = 0; s < count; ++s) {
    const Eigen::VectorXd h = posterior.responsibilities.col(s);
    if (h.sum() < min_rows) {
      emptied.push_back(s);
      continue;
    }
    components[s] = MStepComponent(data, h, posterior.local_coordinates[s],
                                   posterior.local_covariances[s], floor);
  }
  MStepResult result;
  result.reseeded = !emptied.empty();
  if (result.reseeded) {
    if (static_cast<int>(emptied.size()) == count) {
      throw Error("mixture of factor analyzers: every component lost its data");
    }
    // Worst explained rows first: where the mixture most needs a component.
    std::vector<Eigen::Index> order(data.rows());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) {
      return posterior.log_likelihood[a] < posterior.log_likelihood[b];
    });
    for (size_t i = 0; i < emptied.size(); ++i) {
      Reseed(components, emptied[i], data.row(order[i]).transpose());
    }
    double total = 0;
    for (const auto& fa : components) total += fa.weight;
    for (auto& fa : components) fa.weight /= total;
  }
  result.mfa = Mfa(std::move(components));
  return result;
}

}  // namespace

bool MfaOptions::Check(std::string* error) const {
  const CheckFailure fail(error);
  if (components < 1) return fail("components must be >= 1 (got ", components, ")");
  if (local_dim < 1) return fail("local_dim must be >= 1 (got ", local_dim, ")");
  if (max_iterations < 0) return fail("max_iterations must be >= 0");
  if (!(tolerance >= 0)) return fail("tolerance must be >= 0");
  if (!(variance_floor > 0) || !std::isfinite(variance_floor))
    return fail("variance_floor must be positive (got ", variance_floor, ")");
  if (!(min_noise_variance >= 0) || !std::isfinite(min_noise_variance))
    return fail("min_noise_variance must be >= 0 (got ", min_noise_variance, ")");
  if (!std::isfinite(min_component_rows)) return fail("min_component_rows must be finite");
  if (kmeans_iterations < 1) return fail("kmeans_iterations must be >= 1");
  return true;
}

Mfa::Mfa(std::vector<FactorAnalyzer> components) : components_(std::move(components)) {
  LLCTRACK_CHECK(!components_.empty());
  for (const auto& fa : components_) {
    LLCTRACK_CHECK(fa.mean.size() == components_[0].mean.size());
    LLCTRACK_CHECK(fa.loading.rows() == fa.mean.size());
    LLCTRACK_CHECK(fa.loading.cols() == components_[0].loading.cols());
    LLCTRACK_CHECK(fa.noise_variance.size() == fa.mean.size());
    LLCTRACK_CHECK(fa.noise_variance.minCoeff() > 0) << "noise variances must be positive";
    LLCTRACK_CHECK(fa.weight > 0) << "component weights must be positive";
  }
  BuildCache();
}

int Mfa::dim() const { return components_.empty() ? 0 : components_[0].mean.size(); }
int Mfa::local_dim() const { return components_.empty() ? 0 : components_[0].loading.cols(); }

// Woodbury: C^-1 = Psi^-1 - Psi^-1 Lambda M^-1 Lambda^T Psi^-1 and
// det C = det Psi * det M, with M = I + Lambda^T Psi^-1 Lambda (d x d).
void Mfa::BuildCache() {
  cache_.clear();
  for (const auto& fa : components_) {
    Cache cache;
    cache.inverse_noise = fa.noise_variance.cwiseInverse();
    Eigen::MatrixXd m = fa.loading.transpose() * cache.inverse_noise.asDiagonal() * fa.loading;
    m.diagonal().array() += 1.0;
    const Eigen::LLT<Eigen::MatrixXd> llt(m);
    LLCTRACK_CHECK(llt.info() == Eigen::Success);
    cache.posterior_covariance = llt.solve(Eigen::MatrixXd::Identity(m.rows(), m.cols()));
    const double log_det_m = 2.0 * llt.matrixL().toDenseMatrix().diagonal().array().log().sum();
    const double log_det_c = fa.noise_variance.array().log().sum() + log_det_m;
    cache.log_normaliser = -0.5 * (fa.mean.size() * kLog2Pi + log_det_c);
    cache_.push_back(std::move(cache));
  }
}

Eigen::MatrixXd Mfa::JointLogDensities(const Eigen::MatrixXd& data) const {
  Eigen::MatrixXd joint(data.rows(), num_components());
  LLCTRACK_CHECK(data.cols() == dim())
      << "data have " << data.cols() << " columns, model " << dim();
  for (int s = 0; s < num_components(); ++s) {
    const FactorAnalyzer& fa = components_[s];
    const Cache& cache = cache_[s];
    const Eigen::MatrixXd centred = data.rowwise() - fa.mean.transpose();
    const Eigen::MatrixXd scaled = centred * cache.inverse_noise.asDiagonal();  // e^T Psi^-1
    const Eigen::MatrixXd projected = scaled * fa.loading;  // N x d, Lambda^T Psi^-1 e
    const Eigen::VectorXd mahalanobis =
        centred.cwiseProduct(scaled).rowwise().sum() -
        (projected * cache.posterior_covariance).cwiseProduct(projected).rowwise().sum();
    joint.col(s) =
        (std::log(fa.weight) + cache.log_normaliser) - 0.5 * mahalanobis.array().max(0.0);
  }
  return joint;
}

MfaPosterior Mfa::Posterior(const Eigen::MatrixXd& data) const {
  MfaPosterior posterior;
  const Eigen::MatrixXd joint = JointLogDensities(data);
  posterior.log_likelihood = RowLogSumExp(joint);
  posterior.responsibilities = (joint.colwise() - posterior.log_likelihood).array().exp();
  for (int s = 0; s < num_components(); ++s) {
    const FactorAnalyzer& fa = components_[s];
    const Cache& cache = cache_[s];
    // E[z | y, s] = M^-1 Lambda^T Psi^-1 (y - mu), one row per data row.
    posterior.local_coordinates.push_back((data.rowwise() - fa.mean.transpose()) *
                                          cache.inverse_noise.asDiagonal() * fa.loading *
                                          cache.posterior_covariance);
    posterior.local_covariances.push_back(cache.posterior_covariance);
  }
  return posterior;
}

double Mfa::LogLikelihood(const Eigen::MatrixXd& data) const {
  return RowLogSumExp(JointLogDensities(data)).sum();
}

Mfa FitMfa(const Eigen::MatrixXd& data, const MfaOptions& options, MfaSummary* summary) {
  std::string problem;
  if (!options.Check(&problem)) throw Error("mixture of factor analyzers options: " + problem);
  if (!data.allFinite()) {
    throw Error("mixture of factor analyzers: the data contain NaN or infinite values");
  }
  if (options.local_dim >= data.cols()) {
    std::ostringstream message;
    message << "mixture of factor analyzers: local_dim " << options.local_dim
            << " must be below the data dimension " << data.cols();
    throw Error(message.str());
  }
  const double min_rows =
      options.min_component_rows > 0 ? options.min_component_rows : options.local_dim + 2.0;
  if (data.rows() < options.components * min_rows) {
    std::ostringstream message;
    message << "mixture of factor analyzers: " << data.rows() << " rows are too few for "
            << options.components << " components of local dimension " << options.local_dim
            << " (need at least " << options.components * min_rows << ")";
    throw Error(message.str());
  }
  const Eigen::VectorXd floor =
      NoiseFloor(data, options.variance_floor, options.min_noise_variance);

  MfaSummary local_summary;
  MfaSummary& out = summary ? *summary : local_summary;
  out = MfaSummary();
  Mfa mfa = InitialiseFromKMeans(data, options, floor);
  MfaPosterior posterior = mfa.Posterior(data);
  double loglik = posterior.log_likelihood.sum();
  out.log_likelihood.push_back(loglik);
  const double rows = static_cast<double>(data.rows());
  for (int iteration = 1; iteration <= options.max_iterations; ++iteration) {
    ThrowIfStopRequested();
    MStepResult step = MStep(data, posterior, floor, min_rows);
    mfa = std::move(step.mfa);
    if (step.reseeded) out.reseed_iterations.push_back(iteration);
    posterior = mfa.Posterior(data);
    const double next = posterior.log_likelihood.sum();
    out.log_likelihood.push_back(next);
    out.iterations = iteration;
    if (options.progress) options.progress(iteration, next / rows);
    const bool settled = !step.reseeded && (next - loglik) / rows < options.tolerance;
    loglik = next;
    if (settled) {
      out.converged = true;
      break;
    }
  }
  std::ostringstream message;
  message << (out.converged ? "converged" : "stopped at max_iterations") << " after "
          << out.iterations << " EM iterations, log-likelihood " << loglik / rows << " per row";
  if (!out.reseed_iterations.empty()) {
    message << ", " << out.reseed_iterations.size() << " re-seeded component(s)";
  }
  out.message = message.str();
  return mfa;
}

}  // namespace llctrack
