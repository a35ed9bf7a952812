// The learned globally coordinated latent space of a motion (paper, Sec. 3.1-3.2,
// Fig. 3) with its mappings both ways:
//   * forward, pose y (D) -> latent g (d'): Eq. 6, through the MFA's
//     responsibilities r_s(y) and expected local coordinates z_s(y);
//   * inverse, latent g -> pose y: p(s | g) from the cluster Gaussians, then
//     per component the Gaussian conditional E[z_s | g, s] of the joint model
//     of Eq. 1-2 and the factor analyzer's own map z_s -> y.
// All mappings are batched: one row per pose / latent point.
//
// The MFA and the coordination live in a scaled pose space
// x = (y - center) ./ scale (see PoseScaling); Embed and Reconstruct take and
// return unscaled poses.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "llctrack/learn/llc.h"
#include "llctrack/learn/mfa.h"

namespace llctrack {

// x = (y - center) ./ scale, per pose coordinate. The identity has
// center = 0, scale = 1.
struct PoseScaling {
  Eigen::VectorXd center;  // D
  Eigen::VectorXd scale;   // D, all > 0

  static PoseScaling Identity(int dim);
  // center = column means; scale = column standard deviations, where a
  // coordinate whose deviation is below 1e-6 of the largest keeps scale 1
  // (a constant coordinate must not be blown up to unit variance).
  static PoseScaling Standardizing(const Eigen::MatrixXd& poses);

  Eigen::MatrixXd Apply(const Eigen::MatrixXd& poses) const;    // N x D -> N x D
  Eigen::MatrixXd Invert(const Eigen::MatrixXd& scaled) const;  // N x D -> N x D
};

// Affine map of one local model into the latent space (Eq. 1, second line):
//   g = latent_from_local z_s + offset + v_s,  v_s ~ N(0, residual_covariance).
struct LocalToLatent {
  Eigen::MatrixXd latent_from_local;  // T_Gs, d' x d
  Eigen::VectorXd offset;             // kappa_s, d'
  // Lambda_vs, d' x d': responsibility-weighted covariance of
  // g_n - (T_Gs z_ns + kappa_s) over the training data (the blend of Eq. 6
  // departs from any single local model's prediction), plus a 1e-6 ridge.
  Eigen::MatrixXd residual_covariance;
};

// A factor analyzer's cluster in the latent space (Fig. 3): the
// responsibility-weighted mean and covariance of the training latent points.
struct LatentCluster {
  double weight = 0;           // sum_n r_ns / N
  Eigen::VectorXd mean;        // d'
  Eigen::MatrixXd covariance;  // d' x d', with a 1e-6 ridge (latent units: G has unit covariance)
};

class LatentModel {
 public:
  LatentModel() = default;
  // Sizes must agree: S maps and clusters, D-dimensional scaling. Checked.
  LatentModel(PoseScaling scaling, Mfa mfa, std::vector<LocalToLatent> maps,
              std::vector<LatentCluster> clusters);

  // Derives the maps and clusters from a coordination (learn/llc.h) of the
  // N training rows whose MFA posterior is `posterior`.
  static LatentModel FromCoordination(PoseScaling scaling, Mfa mfa, const MfaPosterior& posterior,
                                      const Coordination& coordination);

  int dim() const { return mfa_.dim(); }                        // D
  int local_dim() const { return mfa_.local_dim(); }            // d
  int latent_dim() const;                                       // d'
  int num_components() const { return mfa_.num_components(); }  // S

  // Eq. 6 for every row of `poses` (N x D): N x d'.
  Eigen::MatrixXd Embed(const Eigen::MatrixXd& poses) const;
  // E[y | g] for every row of `latent` (N x d'): N x D.
  Eigen::MatrixXd Reconstruct(const Eigen::MatrixXd& latent) const;
  // N x S, p(s | g) proportional to weight_s N(g; mean_s, covariance_s),
  // normalised with log-sum-exp.
  Eigen::MatrixXd ClusterPosterior(const Eigen::MatrixXd& latent) const;
  // N x S, MFA responsibilities r_ns = P(s | y_n) of poses (N x D).
  Eigen::MatrixXd PoseResponsibilities(const Eigen::MatrixXd& poses) const;

  const PoseScaling& scaling() const { return scaling_; }
  const Mfa& mfa() const { return mfa_; }
  const std::vector<LocalToLatent>& maps() const { return maps_; }
  const std::vector<LatentCluster>& clusters() const { return clusters_; }

 private:
  void BuildCache();

  PoseScaling scaling_;
  Mfa mfa_;
  std::vector<LocalToLatent> maps_;
  std::vector<LatentCluster> clusters_;
  // Derived: E[z_s | g, s] = local_from_latent_s (g - kappa_s), and the
  // cluster Gaussians' Cholesky factors.
  std::vector<Eigen::MatrixXd> local_from_latent_;
  std::vector<Eigen::MatrixXd> cluster_inverse_cholesky_;  // L^-1 with covariance = L L^T
  std::vector<double> cluster_log_normaliser_;
};

}  // namespace llctrack
