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

// The back-constrained GPLVM (Lawrence & Quinonero-Candela, ICML 2006):
// X = K_y A with K_y[i][j] = exp(-gamma/2 |y~_i - y~_j|^2), so poses close in
// pose space get latent points close together and a clip's latent trajectory
// cannot tear apart. theta packs A row by row (N q values), then the same four
// log kernel parameters as GplvmObjective.
class BackConstrainedObjective {
 public:
  // `inner` must outlive this object; `poses` are its Y~.
  BackConstrainedObjective(const GplvmObjective& inner, const Eigen::MatrixXd& poses,
                           double inverse_width);

  int NumParameters() const { return inner_.NumParameters(); }
  // A = (K_y + ridge I)^-1 X for the X of `inner_theta` (the four logs are copied).
  Eigen::VectorXd FromInner(const Eigen::VectorXd& inner_theta, double ridge) const;
  // X = K_y A, for GplvmObjective.
  Eigen::VectorXd ToInner(const Eigen::VectorXd& theta) const;
  // F(K_y A, logs) and its gradient, dF/dA = K_y dF/dX (K_y is symmetric).
  double operator()(const Eigen::VectorXd& theta, Eigen::VectorXd* gradient) const;

 private:
  const GplvmObjective& inner_;
  Eigen::MatrixXd kernel_;  // K_y, N x N
  int latent_dim_;
};

}  // namespace llctrack::internal
