#include "llctrack/learn/latent_model.h"

#include <Eigen/Cholesky>
#include <cmath>

#include "llctrack/util/error.h"

namespace llctrack {
namespace {

constexpr double kLog2Pi = 1.8378770664093454836;
// Ridge on latent covariances, in latent units (the training G has unit
// covariance, Eq. 10): keeps a cluster of near-identical points invertible.
constexpr double kLatentRidge = 1e-6;

Eigen::MatrixXd WeightedCovariance(const Eigen::MatrixXd& points, const Eigen::VectorXd& weight,
                                   const Eigen::VectorXd& mean) {
  const Eigen::MatrixXd centred = points.rowwise() - mean.transpose();
  Eigen::MatrixXd covariance =
      centred.transpose() * weight.asDiagonal() * centred / std::max(weight.sum(), 1e-300);
  covariance.diagonal().array() += kLatentRidge;
  return covariance;
}

Eigen::VectorXd RowLogSumExp(const Eigen::MatrixXd& values) {
  const Eigen::VectorXd row_max = values.rowwise().maxCoeff();
  return row_max.array() + (values.colwise() - row_max).array().exp().rowwise().sum().log();
}

}  // namespace

PoseScaling PoseScaling::Identity(int dim) {
  return PoseScaling{Eigen::VectorXd::Zero(dim), Eigen::VectorXd::Ones(dim)};
}

PoseScaling PoseScaling::Standardizing(const Eigen::MatrixXd& poses) {
  LLCTRACK_CHECK(poses.rows() > 0);
  PoseScaling scaling;
  scaling.center = poses.colwise().mean().transpose();
  scaling.scale = ((poses.rowwise() - scaling.center.transpose()).colwise().squaredNorm() /
                   static_cast<double>(poses.rows()))
                      .cwiseSqrt()
                      .transpose();
  const double largest = scaling.scale.maxCoeff();
  for (Eigen::Index i = 0; i < scaling.scale.size(); ++i) {
    if (!(scaling.scale[i] > 1e-6 * largest)) scaling.scale[i] = 1.0;
  }
  return scaling;
}

Eigen::MatrixXd PoseScaling::Apply(const Eigen::MatrixXd& poses) const {
  LLCTRACK_CHECK(poses.cols() == center.size());
  return (poses.rowwise() - center.transpose()) * scale.cwiseInverse().asDiagonal();
}

Eigen::MatrixXd PoseScaling::Invert(const Eigen::MatrixXd& scaled) const {
  LLCTRACK_CHECK(scaled.cols() == center.size());
  return (scaled * scale.asDiagonal()).rowwise() + center.transpose();
}

LatentModel::LatentModel(PoseScaling scaling, Mfa mfa, std::vector<LocalToLatent> maps,
                         std::vector<LatentCluster> clusters)
    : scaling_(std::move(scaling)),
      mfa_(std::move(mfa)),
      maps_(std::move(maps)),
      clusters_(std::move(clusters)) {
  LLCTRACK_CHECK(mfa_.num_components() > 0);
  LLCTRACK_CHECK(static_cast<int>(maps_.size()) == mfa_.num_components());
  LLCTRACK_CHECK(static_cast<int>(clusters_.size()) == mfa_.num_components());
  LLCTRACK_CHECK(scaling_.center.size() == mfa_.dim() && scaling_.scale.size() == mfa_.dim());
  LLCTRACK_CHECK(scaling_.scale.minCoeff() > 0);
  const Eigen::Index latent = maps_[0].offset.size();
  for (int s = 0; s < mfa_.num_components(); ++s) {
    LLCTRACK_CHECK(maps_[s].latent_from_local.rows() == latent &&
                   maps_[s].latent_from_local.cols() == mfa_.local_dim());
    LLCTRACK_CHECK(maps_[s].offset.size() == latent);
    LLCTRACK_CHECK(maps_[s].residual_covariance.rows() == latent &&
                   maps_[s].residual_covariance.cols() == latent);
    LLCTRACK_CHECK(clusters_[s].mean.size() == latent);
    LLCTRACK_CHECK(clusters_[s].covariance.rows() == latent &&
                   clusters_[s].covariance.cols() == latent);
    LLCTRACK_CHECK(clusters_[s].weight > 0);
  }
  BuildCache();
}

void LatentModel::BuildCache() {
  local_from_latent_.clear();
  cluster_inverse_cholesky_.clear();
  cluster_log_normaliser_.clear();
  for (int s = 0; s < num_components(); ++s) {
    // Joint Gaussian of (z_s, g) given s from Eq. 1: z ~ N(0, I),
    // Cov(g) = T T^T + Lambda_v, Cov(z, g) = T^T, hence
    // E[z | g] = T^T (T T^T + Lambda_v)^-1 (g - kappa).
    const Eigen::MatrixXd& t = maps_[s].latent_from_local;
    const Eigen::MatrixXd g_covariance = t * t.transpose() + maps_[s].residual_covariance;
    const Eigen::LLT<Eigen::MatrixXd> g_llt(g_covariance);
    LLCTRACK_CHECK(g_llt.info() == Eigen::Success) << "latent map " << s << " is degenerate";
    local_from_latent_.push_back(g_llt.solve(t).transpose());

    const Eigen::LLT<Eigen::MatrixXd> llt(clusters_[s].covariance);
    LLCTRACK_CHECK(llt.info() == Eigen::Success) << "cluster " << s << " covariance not PD";
    const Eigen::MatrixXd lower = llt.matrixL();
    cluster_inverse_cholesky_.push_back(lower.triangularView<Eigen::Lower>().solve(
        Eigen::MatrixXd::Identity(lower.rows(), lower.cols())));
    cluster_log_normaliser_.push_back(std::log(clusters_[s].weight) - 0.5 * lower.rows() * kLog2Pi -
                                      lower.diagonal().array().log().sum());
  }
}

LatentModel LatentModel::FromCoordination(PoseScaling scaling, Mfa mfa,
                                          const MfaPosterior& posterior,
                                          const Coordination& coordination) {
  const int count = mfa.num_components();
  const int d = mfa.local_dim();
  const Eigen::MatrixXd& latent = coordination.latent;
  LLCTRACK_CHECK(coordination.alignment.rows() == count * (d + 1));
  LLCTRACK_CHECK(posterior.responsibilities.rows() == latent.rows());
  std::vector<LocalToLatent> maps(count);
  std::vector<LatentCluster> clusters(count);
  for (int s = 0; s < count; ++s) {
    const Eigen::MatrixXd block = coordination.alignment.middleRows(s * (d + 1), d + 1);
    maps[s].latent_from_local = block.topRows(d).transpose();
    maps[s].offset = block.row(d).transpose();
    const Eigen::VectorXd r = posterior.responsibilities.col(s);
    const Eigen::MatrixXd predicted =
        (posterior.local_coordinates[s] * maps[s].latent_from_local.transpose()).rowwise() +
        maps[s].offset.transpose();
    const Eigen::MatrixXd residual = latent - predicted;
    maps[s].residual_covariance =
        WeightedCovariance(residual, r, Eigen::VectorXd::Zero(latent.cols()));

    clusters[s].weight = r.sum() / static_cast<double>(latent.rows());
    clusters[s].mean = latent.transpose() * r / std::max(r.sum(), 1e-300);
    clusters[s].covariance = WeightedCovariance(latent, r, clusters[s].mean);
  }
  return LatentModel(std::move(scaling), std::move(mfa), std::move(maps), std::move(clusters));
}

int LatentModel::latent_dim() const {
  return maps_.empty() ? 0 : static_cast<int>(maps_[0].offset.size());
}

Eigen::MatrixXd LatentModel::PoseResponsibilities(const Eigen::MatrixXd& poses) const {
  return mfa_.Posterior(scaling_.Apply(poses)).responsibilities;
}

Eigen::MatrixXd LatentModel::Embed(const Eigen::MatrixXd& poses) const {
  LLCTRACK_CHECK(poses.cols() == dim())
      << "poses have " << poses.cols() << " columns, model " << dim();
  const MfaPosterior posterior = mfa_.Posterior(scaling_.Apply(poses));
  Eigen::MatrixXd latent = Eigen::MatrixXd::Zero(poses.rows(), latent_dim());
  for (int s = 0; s < num_components(); ++s) {
    // Eq. 6: g_n = sum_s r_ns (T_Gs z_ns + kappa_s).
    const Eigen::MatrixXd local_prediction =
        (posterior.local_coordinates[s] * maps_[s].latent_from_local.transpose()).rowwise() +
        maps_[s].offset.transpose();
    latent += posterior.responsibilities.col(s).asDiagonal() * local_prediction;
  }
  return latent;
}

Eigen::MatrixXd LatentModel::ClusterPosterior(const Eigen::MatrixXd& latent) const {
  LLCTRACK_CHECK(latent.cols() == latent_dim());
  Eigen::MatrixXd log_joint(latent.rows(), num_components());
  for (int s = 0; s < num_components(); ++s) {
    const Eigen::MatrixXd whitened = (latent.rowwise() - clusters_[s].mean.transpose()) *
                                     cluster_inverse_cholesky_[s].transpose();
    log_joint.col(s) = cluster_log_normaliser_[s] - 0.5 * whitened.rowwise().squaredNorm().array();
  }
  return (log_joint.colwise() - RowLogSumExp(log_joint)).array().exp();
}

Eigen::MatrixXd LatentModel::Reconstruct(const Eigen::MatrixXd& latent) const {
  const Eigen::MatrixXd membership = ClusterPosterior(latent);
  Eigen::MatrixXd scaled = Eigen::MatrixXd::Zero(latent.rows(), dim());
  for (int s = 0; s < num_components(); ++s) {
    const FactorAnalyzer& fa = mfa_.component(s);
    const Eigen::MatrixXd local =
        (latent.rowwise() - maps_[s].offset.transpose()) * local_from_latent_[s].transpose();
    const Eigen::MatrixXd pose = (local * fa.loading.transpose()).rowwise() + fa.mean.transpose();
    scaled += membership.col(s).asDiagonal() * pose;
  }
  return scaling_.Invert(scaled);
}

}  // namespace llctrack
