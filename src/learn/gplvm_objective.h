// The sparse (DTC) GPLVM objective of learn/gplvm.h, Eq. 3, with its analytic
// gradient, and the predictor it leaves behind. Private to learn/ (tests
// check the gradient against finite differences).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "llctrack/learn/gplvm.h"

namespace llctrack::internal {

// K_uu gets a * kActiveSetJitter on its diagonal: it keeps the Cholesky
// factor usable when two inducing points come close, and because it scales
// with a it is simply part of the kernel on the active set (the gradient
// with respect to ln a includes it; U and g do not touch it).
inline constexpr double kActiveSetJitter = 1e-6;

// |a_i - b_j|^2, rows(A) x rows(B).
Eigen::MatrixXd SquaredDistances(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b);

// The parameters of Eq. 3. The active set is tied to the data: U = X[I] for
// the active indices I, so `active` always holds rows of `latent`.
struct GplvmParameters {
  Eigen::MatrixXd latent;  // X, N x q
  Eigen::MatrixXd active;  // U = X[I], M x q
  GplvmKernel kernel;
};

// The prediction quantities of learn/gplvm.h (Gplvm::weights_,
// Gplvm::variance_reduction_).
struct DtcPredictor {
  Eigen::MatrixXd weights;             // M x D
  Eigen::MatrixXd variance_reduction;  // M x M
};

// F(theta) of Eq. 3 for fixed data and active indices. theta packs, in this
// order: X row by row (N q values), ln a, ln g, ln b, ln(w - noise_floor).
class GplvmObjective {
 public:
  // `poses` is Y~ (N x D, centred and scaled); `active_indices` are distinct
  // rows of it.
  GplvmObjective(Eigen::MatrixXd poses, int latent_dim, std::vector<int> active_indices,
                 double noise_floor);

  int NumParameters() const;
  Eigen::VectorXd Pack(const GplvmParameters& parameters) const;
  GplvmParameters Unpack(const Eigen::VectorXd& theta) const;

  // F and, when `gradient` is non-null, dF/dtheta. +infinity when K_uu or the
  // DTC system is not positive definite at theta.
  double operator()(const Eigen::VectorXd& theta, Eigen::VectorXd* gradient) const;

  // Weights and variance matrix of the posterior at `parameters` (from
  // Unpack); false when the factorisations fail.
  bool Predictor(const GplvmParameters& parameters, DtcPredictor* predictor) const;

 private:
  Eigen::MatrixXd poses_;
  int latent_dim_;
  std::vector<int> active_indices_;
  double noise_floor_;
  double poses_squared_norm_;  // tr(Y~ Y~^T)
};

}  // namespace llctrack::internal
