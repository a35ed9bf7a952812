#include "llctrack/learn/gplvm.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <random>
#include <sstream>

#include "learn/gplvm_lbfgs.h"
#include "learn/gplvm_objective.h"
#include "llctrack/util/check_failure.h"
#include "llctrack/util/error.h"
#include "llctrack/util/signals.h"

namespace llctrack {
namespace {

// Y~ = (Y - mean) ./ scale and the two vectors.
struct Standardised {
  Eigen::VectorXd mean;
  Eigen::VectorXd scale;
  Eigen::MatrixXd poses;
};

Standardised Standardise(const Eigen::MatrixXd& y, bool unit_variance) {
  Standardised s;
  s.mean = y.colwise().mean().transpose();
  s.poses = y.rowwise() - s.mean.transpose();
  s.scale = Eigen::VectorXd::Ones(y.cols());
  if (unit_variance) {
    const Eigen::VectorXd sd = (s.poses.colwise().squaredNorm() / y.rows()).cwiseSqrt();
    // A constant component carries no information; scale 1 leaves it at zero.
    for (Eigen::Index d = 0; d < sd.size(); ++d) s.scale[d] = sd[d] > 1e-12 ? sd[d] : 1.0;
    s.poses = s.poses * s.scale.cwiseInverse().asDiagonal();
  }
  return s;
}

// Probabilistic PCA (Tipping & Bishop 1999) posterior means of the latent
// points, the GPLVM's initialisation (Lawrence 2005, Sec. 3): with the top q
// eigenpairs (U_q, Lambda_q) of the data covariance and sigma^2 the mean of
// the others, x_n = Lambda_q^-1 (Lambda_q - sigma^2)^1/2 U_q^T y~_n, which
// has (lambda_j - sigma^2) / lambda_j <= 1 variance per axis, matching the
// N(0, I) latent prior. Each axis's sign makes its eigenvector's largest
// entry positive, so the result does not depend on the eigensolver's sign.
Eigen::MatrixXd PpcaLatents(const Eigen::MatrixXd& centred, int q, double* noise_variance) {
  const Eigen::Index n = centred.rows();
  const Eigen::Index d = centred.cols();
  const Eigen::MatrixXd covariance = centred.transpose() * centred / static_cast<double>(n);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(covariance);
  LLCTRACK_CHECK(eigen.info() == Eigen::Success);
  const Eigen::VectorXd& values = eigen.eigenvalues();  // ascending
  *noise_variance = d > q ? std::max(0.0, values.head(d - q).mean()) : 0.0;
  Eigen::MatrixXd projection(d, q);
  for (int j = 0; j < q; ++j) {
    const Eigen::Index column = d - 1 - j;
    Eigen::VectorXd axis = eigen.eigenvectors().col(column);
    Eigen::Index largest;
    axis.cwiseAbs().maxCoeff(&largest);
    if (axis[largest] < 0) axis = -axis;
    const double lambda = values[column];
    const double factor =
        lambda > 0 ? std::sqrt(std::max(0.0, lambda - *noise_variance)) / lambda : 0.0;
    projection.col(j) = factor * axis;
  }
  return centred * projection;
}

// Greedy farthest-point selection (Gonzalez 1985): a seeded first point, then
// repeatedly the point farthest from all chosen so far, so the active set
// covers the latent trajectory evenly. Ties go to the lowest index. Chosen
// points are marked -1 so they are never chosen twice: when the data have
// fewer distinct rows than `count`, copies of chosen rows fill the rest.
std::vector<int> FarthestPoints(const Eigen::MatrixXd& points, int count, std::mt19937_64& rng) {
  const Eigen::Index n = points.rows();
  std::uniform_int_distribution<Eigen::Index> uniform(0, n - 1);
  std::vector<int> chosen{static_cast<int>(uniform(rng))};
  Eigen::VectorXd nearest = (points.rowwise() - points.row(chosen[0])).rowwise().squaredNorm();
  nearest[chosen[0]] = -1;
  while (static_cast<int>(chosen.size()) < count) {
    Eigen::Index farthest;
    nearest.maxCoeff(&farthest);
    chosen.push_back(static_cast<int>(farthest));
    nearest = nearest.cwiseMin((points.rowwise() - points.row(farthest)).rowwise().squaredNorm());
    nearest[farthest] = -1;
  }
  return chosen;
}

void ValidateTrainingInput(const Eigen::MatrixXd& y, const std::vector<int>& sequence_lengths,
                           const GplvmOptions& options) {
  std::string problem;
  if (!options.Check(&problem)) throw Error("GPLVM options: " + problem);
  std::ostringstream message;
  message << "GPLVM training: ";
  if (y.rows() < options.active_set) {
    message << y.rows() << " frames cannot fill an active set of " << options.active_set;
    throw Error(message.str());
  }
  if (y.cols() < options.latent_dim) {
    message << "poses of " << y.cols() << " components cannot have a " << options.latent_dim
            << "-D latent space";
    throw Error(message.str());
  }
  if (!y.allFinite()) throw Error("GPLVM training: the poses contain NaN or infinite values");
  long long total = 0;
  for (const int length : sequence_lengths) {
    if (length < 1) {
      message << "sequence length " << length << " is not positive";
      throw Error(message.str());
    }
    total += length;
  }
  if (total != y.rows()) {
    message << "sequence lengths sum to " << total << ", not to the " << y.rows() << " frames";
    throw Error(message.str());
  }
}

// Starting kernel: the PPCA noise estimate for w (floored at 1% of the mean
// per-component variance v so the optimiser starts well inside the noise
// floor), the rest of v for the RBF part (a + b + w = v, the data's
// variance), a bias of 1% of v (the data are centred), and a length scale
// of one latent standard deviation.
GplvmKernel InitialKernel(double mean_variance, double ppca_noise) {
  GplvmKernel kernel;
  kernel.noise_variance = std::max(ppca_noise, 1e-2 * mean_variance);
  kernel.bias = 1e-2 * mean_variance;
  kernel.rbf_variance =
      std::max(mean_variance - kernel.noise_variance - kernel.bias, 0.1 * mean_variance);
  kernel.inverse_width = 1;
  return kernel;
}

double RootMeanSquare(const Eigen::MatrixXd& m) {
  return std::sqrt(m.squaredNorm() / static_cast<double>(m.size()));
}

// -ln p(y~ | x) + 1/2 |x|^2 (up to the constant sum ln scale) for one scaled
// pose y~ and its gradient in x: the objective of Gplvm::ProjectPose.
struct ProjectionModel {
  const Eigen::MatrixXd& active;              // M x q
  const Eigen::MatrixXd& weights;             // M x D
  const Eigen::MatrixXd& variance_reduction;  // M x M
  const GplvmKernel& kernel;
  Eigen::VectorXd scaled_pose;  // D

  double operator()(const Eigen::VectorXd& x, Eigen::VectorXd* gradient) const {
    const double d = static_cast<double>(scaled_pose.size());
    const Eigen::VectorXd squared = (active.rowwise() - x.transpose()).rowwise().squaredNorm();
    const Eigen::VectorXd rbf =
        kernel.rbf_variance * (-0.5 * kernel.inverse_width * squared.array()).exp();
    const Eigen::VectorXd k = rbf.array() + kernel.bias;
    const Eigen::VectorXd reduced = variance_reduction * k;
    const double f_variance = kernel.rbf_variance + kernel.bias - k.dot(reduced);
    const double variance = std::max(f_variance, 0.0) + kernel.noise_variance;
    const Eigen::VectorXd residual = scaled_pose - weights.transpose() * k;
    const double value = 0.5 * d * std::log(2 * M_PI * variance) +
                         0.5 * residual.squaredNorm() / variance + 0.5 * x.squaredNorm();
    if (gradient) {
      // dk_m/dx = -g rbf_m (x - u_m) = g rbf_m (u_m - x), M x q.
      const Eigen::MatrixXd dk =
          kernel.inverse_width * rbf.asDiagonal() * (active.rowwise() - x.transpose());
      const Eigen::VectorXd d_variance = f_variance > 0
                                             ? Eigen::VectorXd(-2 * dk.transpose() * reduced)
                                             : Eigen::VectorXd::Zero(x.size());
      const Eigen::VectorXd d_mean_residual = (weights.transpose() * dk).transpose() * residual;
      *gradient =
          (0.5 * d / variance - 0.5 * residual.squaredNorm() / (variance * variance)) * d_variance -
          d_mean_residual / variance + x;
    }
    return value;
  }
};

}  // namespace

bool GplvmOptions::Check(std::string* error) const {
  const CheckFailure fail(error);
  if (latent_dim < 1) return fail("latent_dim must be >= 1 (got ", latent_dim, ")");
  if (active_set < 2) return fail("active_set must be >= 2 (got ", active_set, ")");
  if (iterations < 0) return fail("iterations must be >= 0 (got ", iterations, ")");
  if (!(back_constraint_width >= 0 && std::isfinite(back_constraint_width)))
    return fail("back_constraint_width must be finite and >= 0 (got ", back_constraint_width, ")");
  return true;
}

LatentDynamics ComputeLatentDynamics(const Eigen::MatrixXd& latent,
                                     const std::vector<int>& sequence_lengths) {
  const Eigen::Index q = latent.cols();
  LLCTRACK_CHECK(std::accumulate(sequence_lengths.begin(), sequence_lengths.end(), 0LL) ==
                 latent.rows());
  std::vector<Eigen::VectorXd> displacements, accelerations;
  Eigen::Index start = 0;
  for (const int length : sequence_lengths) {
    LLCTRACK_CHECK(length >= 1);
    for (Eigen::Index t = start; t + 1 < start + length; ++t) {
      displacements.push_back(latent.row(t + 1) - latent.row(t));
      if (t > start)
        accelerations.push_back(latent.row(t + 1) - 2 * latent.row(t) + latent.row(t - 1));
    }
    start += length;
  }
  const auto moments = [q](const std::vector<Eigen::VectorXd>& samples, Eigen::VectorXd* mean,
                           Eigen::MatrixXd* covariance) {
    *mean = Eigen::VectorXd::Zero(q);
    *covariance = Eigen::MatrixXd::Zero(q, q);
    if (samples.empty()) return;
    for (const auto& s : samples) *mean += s;
    *mean /= static_cast<double>(samples.size());
    for (const auto& s : samples) *covariance += (s - *mean) * (s - *mean).transpose();
    *covariance /= static_cast<double>(samples.size());
  };
  LatentDynamics dynamics;
  moments(displacements, &dynamics.displacement_mean, &dynamics.displacement_covariance);
  moments(accelerations, &dynamics.acceleration_mean, &dynamics.acceleration_covariance);
  dynamics.displacement_count = static_cast<int>(displacements.size());
  dynamics.acceleration_count = static_cast<int>(accelerations.size());
  return dynamics;
}

Gplvm TrainGplvm(const Eigen::MatrixXd& Y, const GplvmOptions& options, GplvmSummary* summary) {
  return TrainGplvm(Y, std::vector<int>{static_cast<int>(Y.rows())}, options, summary);
}

Gplvm TrainGplvm(const Eigen::MatrixXd& Y, const std::vector<int>& sequence_lengths,
                 const GplvmOptions& options, GplvmSummary* summary) {
  const auto started = std::chrono::steady_clock::now();
  ValidateTrainingInput(Y, sequence_lengths, options);
  const Standardised data = Standardise(Y, options.scale_to_unit_variance);
  const double mean_variance = data.poses.squaredNorm() / static_cast<double>(data.poses.size());
  if (!(mean_variance > 0)) throw Error("GPLVM training: every pose is the same");

  internal::GplvmParameters initial;
  double ppca_noise = 0;
  initial.latent = PpcaLatents(data.poses, options.latent_dim, &ppca_noise);
  std::mt19937_64 rng(options.seed);
  const std::vector<int> active = FarthestPoints(initial.latent, options.active_set, rng);
  initial.kernel = InitialKernel(mean_variance, ppca_noise);

  const internal::GplvmObjective objective(data.poses, options.latent_dim, active,
                                           1e-6 * mean_variance);
  Eigen::VectorXd theta = objective.Pack(initial);
  internal::LbfgsOptions lbfgs;
  lbfgs.max_iterations = options.iterations;
  const auto minimise = [&lbfgs](const auto& f, Eigen::VectorXd* x) {
    return internal::MinimizeLbfgs(
        [&f](const Eigen::VectorXd& at, Eigen::VectorXd* gradient) {
          ThrowIfStopRequested();
          return f(at, gradient);
        },
        lbfgs, x);
  };
  internal::LbfgsResult result;
  if (options.back_constraint_width > 0) {
    // Mean squared distance between two rows of Y~ = 2 tr Cov = 2 D v.
    const double rms_distance = std::sqrt(2 * mean_variance * static_cast<double>(Y.cols()));
    const double length = options.back_constraint_width * rms_distance;
    const internal::BackConstrainedObjective constrained(objective, data.poses,
                                                         1 / (length * length));
    // A small ridge: K_y's rows for nearby frames are nearly equal.
    Eigen::VectorXd outer = constrained.FromInner(theta, 1e-3);
    result = minimise(constrained, &outer);
    theta = constrained.ToInner(outer);
  } else {
    result = minimise(objective, &theta);
  }

  const internal::GplvmParameters fitted = objective.Unpack(theta);
  internal::DtcPredictor predictor;
  LLCTRACK_CHECK(objective.Predictor(fitted, &predictor)) << "the final objective was finite";
  Gplvm model;
  model.latent_ = fitted.latent;
  model.active_set_ = fitted.active;
  model.active_indices_ = active;
  model.kernel_ = fitted.kernel;
  model.weights_ = std::move(predictor.weights);
  model.variance_reduction_ = std::move(predictor.variance_reduction);
  model.pose_mean_ = data.mean;
  model.pose_scale_ = data.scale;
  model.dynamics_ = ComputeLatentDynamics(model.latent_, sequence_lengths);

  if (summary) {
    summary->initial_objective = result.initial_value;
    summary->final_objective = result.final_value;
    summary->iterations = result.iterations;
    summary->evaluations = result.evaluations;
    summary->converged = result.converged;
    summary->message = result.message;
    summary->reconstruction_rms = RootMeanSquare(model.MeanPose(model.latent_) - Y);
    summary->data_rms = RootMeanSquare(Y.rowwise() - data.mean.transpose());
    summary->seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  }
  return model;
}

void Gplvm::CheckLatentArgument(const Eigen::MatrixXd& latent) const {
  LLCTRACK_CHECK(LatentDims() > 0) << "the GPLVM is empty";
  LLCTRACK_CHECK(latent.cols() == LatentDims())
      << "latent points have " << latent.cols() << " columns, the GPLVM " << LatentDims();
}

Eigen::MatrixXd Gplvm::CrossCovariance(const Eigen::MatrixXd& latent) const {
  const Eigen::MatrixXd squared = internal::SquaredDistances(latent, active_set_);
  return (kernel_.rbf_variance * (-0.5 * kernel_.inverse_width * squared.array()).exp() +
          kernel_.bias)
      .matrix();
}

Eigen::MatrixXd Gplvm::MeanPose(const Eigen::MatrixXd& latent) const {
  CheckLatentArgument(latent);
  const Eigen::MatrixXd scaled = CrossCovariance(latent) * weights_;
  return (scaled * pose_scale_.asDiagonal()).rowwise() + pose_mean_.transpose();
}

Eigen::VectorXd Gplvm::PredictiveVariance(const Eigen::MatrixXd& latent) const {
  CheckLatentArgument(latent);
  const Eigen::MatrixXd k = CrossCovariance(latent);
  const Eigen::VectorXd reduction = (k * variance_reduction_).cwiseProduct(k).rowwise().sum();
  const Eigen::ArrayXd f_variance =
      (kernel_.rbf_variance + kernel_.bias - reduction.array()).max(0.0);
  return (f_variance + kernel_.noise_variance).matrix();
}

Eigen::VectorXd Gplvm::NegLogLikelihood(const Eigen::MatrixXd& latent,
                                        const Eigen::MatrixXd& poses) const {
  CheckLatentArgument(latent);
  LLCTRACK_CHECK(poses.rows() == latent.rows() && poses.cols() == PoseDims());
  const Eigen::MatrixXd residual =
      (poses - MeanPose(latent)) * pose_scale_.cwiseInverse().asDiagonal();
  const Eigen::ArrayXd variance = PredictiveVariance(latent).array();
  const double d = PoseDims();
  return (0.5 * d * (2 * M_PI * variance).log() +
          0.5 * residual.rowwise().squaredNorm().array() / variance +
          pose_scale_.array().log().sum())
      .matrix();
}

Eigen::VectorXd Gplvm::ProjectPose(const Eigen::VectorXd& pose) const {
  LLCTRACK_CHECK(LatentDims() > 0) << "the GPLVM is empty";
  LLCTRACK_CHECK(pose.size() == PoseDims());
  if (!pose.allFinite()) throw Error("GPLVM projection: the pose contains NaN or infinite values");
  const ProjectionModel model{active_set_, weights_, variance_reduction_, kernel_,
                              (pose - pose_mean_).cwiseQuotient(pose_scale_)};
  Eigen::Index nearest;
  ((MeanPose(latent_).rowwise() - pose.transpose()) * pose_scale_.cwiseInverse().asDiagonal())
      .rowwise()
      .squaredNorm()
      .minCoeff(&nearest);
  Eigen::VectorXd x = latent_.row(nearest).transpose();
  internal::LbfgsOptions options;
  options.max_iterations = 200;
  internal::MinimizeLbfgs(model, options, &x);
  return x;
}

}  // namespace llctrack
