#include "learn/gplvm_objective.h"

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>
#include <utility>

#include "llctrack/util/error.h"

namespace llctrack::internal {
namespace {

using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// The factorisations shared by F, its gradient and the predictor. With
// K_uu = L L^T, V = L^-1 K_uf and B = I + V V^T / w, the DTC covariance of
// Eq. 2 satisfies Q + wI = V^T V + wI, so
//     ln|Q + wI| = N ln w + ln|B|,
//     (Q + wI)^-1 = (I - V^T B^-1 V / w) / w            (matrix inversion lemma)
// B's eigenvalues are >= 1, which keeps this well conditioned where the
// textbook form with (w K_uu + K_uf K_fu)^-1 is not.
struct DtcTerms {
  Eigen::MatrixXd squared_uf;  // |u_m - x_n|^2, M x N
  Eigen::MatrixXd rbf_uf;      // a exp(-g/2 |u_m - x_n|^2), M x N
  Eigen::MatrixXd k_uf;        // rbf_uf + b
  Eigen::MatrixXd squared_uu;  // M x M
  Eigen::MatrixXd rbf_uu;      // a exp(-g/2 |u_m - u_m'|^2) + a jitter I
  Eigen::LLT<Eigen::MatrixXd> k_uu_llt;
  Eigen::MatrixXd v;  // L^-1 K_uf, M x N
  Eigen::LLT<Eigen::MatrixXd> b_llt;
  Eigen::MatrixXd b_solve_vy;  // B^-1 V Y~ / w, M x D
  Eigen::MatrixXd weights;     // L^-T B^-1 V Y~ / w = (w K_uu + K_uf K_fu)^-1 K_uf Y~
  double residual = 0;         // tr(Y~^T (I - V^T B^-1 V / w) Y~), >= 0
  double log_det_b = 0;
};

double LogDeterminant(const Eigen::LLT<Eigen::MatrixXd>& llt) {
  return 2 * llt.matrixLLT().diagonal().array().log().sum();
}

bool ComputeTerms(const GplvmParameters& p, const Eigen::MatrixXd& poses, double poses_squared_norm,
                  DtcTerms* t) {
  const double a = p.kernel.rbf_variance;
  const double g = p.kernel.inverse_width;
  const double b = p.kernel.bias;
  const double w = p.kernel.noise_variance;
  const Eigen::Index m = p.active.rows();

  t->squared_uf = SquaredDistances(p.active, p.latent);
  t->rbf_uf = a * (-0.5 * g * t->squared_uf.array()).exp();
  t->k_uf = t->rbf_uf.array() + b;
  t->squared_uu = SquaredDistances(p.active, p.active);
  t->rbf_uu = a * (-0.5 * g * t->squared_uu.array()).exp();
  t->rbf_uu.diagonal().array() += a * kActiveSetJitter;

  t->k_uu_llt.compute((t->rbf_uu.array() + b).matrix());
  if (t->k_uu_llt.info() != Eigen::Success) return false;
  t->v = t->k_uu_llt.matrixL().solve(t->k_uf);
  Eigen::MatrixXd b_matrix = Eigen::MatrixXd::Identity(m, m);
  b_matrix.selfadjointView<Eigen::Lower>().rankUpdate(t->v, 1 / w);
  t->b_llt.compute(b_matrix);
  if (t->b_llt.info() != Eigen::Success) return false;

  const Eigen::MatrixXd vy = t->v * poses;
  t->b_solve_vy = t->b_llt.solve(vy) / w;
  t->weights = t->k_uu_llt.matrixU().solve(t->b_solve_vy);
  // Rounding can take the difference of two nearly equal traces below zero
  // only by a few ulps of poses_squared_norm; zero is its true lower bound.
  t->residual = std::max(0.0, poses_squared_norm - (vy.array() * t->b_solve_vy.array()).sum());
  t->log_det_b = LogDeterminant(t->b_llt);
  return std::isfinite(t->log_det_b) && t->weights.allFinite();
}

// L^-T (B^-1 - I) L^-1 = (w K_uu + K_uf K_fu)^-1 w - K_uu^-1, symmetric
// negative semi-definite.
Eigen::MatrixXd InverseDifference(const DtcTerms& t) {
  const Eigen::Index m = t.v.rows();
  const Eigen::MatrixXd identity = Eigen::MatrixXd::Identity(m, m);
  const Eigen::MatrixXd left = t.k_uu_llt.matrixU().solve(t.b_llt.solve(identity) - identity);
  const Eigen::MatrixXd both = t.k_uu_llt.matrixU().solve(left.transpose());
  return 0.5 * (both + both.transpose());
}

// dF/dU and dF/dX contributions of an RBF covariance block through
// H = G .* rbf (G = dF/dK for the block): for k(u, x) = a exp(-g/2 |u - x|^2),
// dk/du = -g k (u - x) and dk/dx = g k (u - x).
void AccumulateCrossGradient(const Eigen::MatrixXd& h, const GplvmParameters& p,
                             Eigen::MatrixXd* d_active, Eigen::MatrixXd* d_latent) {
  const double g = p.kernel.inverse_width;
  *d_active += g * (h * p.latent - h.rowwise().sum().asDiagonal() * p.active);
  *d_latent +=
      -g * (h.colwise().sum().transpose().asDiagonal() * p.latent - h.transpose() * p.active);
}

}  // namespace

Eigen::MatrixXd SquaredDistances(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  LLCTRACK_CHECK(a.cols() == b.cols());
  Eigen::MatrixXd distances(a.rows(), b.rows());
  // Direct differences rather than |a|^2 + |b|^2 - 2 a.b: exact zeros on
  // coincident points and no cancellation, at q = 3 just as fast.
  for (Eigen::Index j = 0; j < b.rows(); ++j) {
    distances.col(j) = (a.rowwise() - b.row(j)).rowwise().squaredNorm();
  }
  return distances;
}

GplvmObjective::GplvmObjective(Eigen::MatrixXd poses, int latent_dim,
                               std::vector<int> active_indices, double noise_floor)
    : poses_(std::move(poses)),
      latent_dim_(latent_dim),
      active_indices_(std::move(active_indices)),
      noise_floor_(noise_floor),
      poses_squared_norm_(poses_.squaredNorm()) {
  LLCTRACK_CHECK(latent_dim_ >= 1 && !active_indices_.empty() && noise_floor_ >= 0);
  std::vector<bool> used(poses_.rows(), false);
  for (const int i : active_indices_) {
    LLCTRACK_CHECK(i >= 0 && i < poses_.rows() && !used[i]) << "bad active index " << i;
    used[i] = true;
  }
}

int GplvmObjective::NumParameters() const {
  return static_cast<int>(poses_.rows() * latent_dim_ + 4);
}

Eigen::VectorXd GplvmObjective::Pack(const GplvmParameters& p) const {
  LLCTRACK_CHECK(p.latent.rows() == poses_.rows() && p.latent.cols() == latent_dim_);
  LLCTRACK_CHECK(p.kernel.noise_variance > noise_floor_);
  Eigen::VectorXd theta(NumParameters());
  Eigen::Map<RowMajorMatrix>(theta.data(), p.latent.rows(), latent_dim_) = p.latent;
  theta.tail<4>() << std::log(p.kernel.rbf_variance), std::log(p.kernel.inverse_width),
      std::log(p.kernel.bias), std::log(p.kernel.noise_variance - noise_floor_);
  return theta;
}

GplvmParameters GplvmObjective::Unpack(const Eigen::VectorXd& theta) const {
  LLCTRACK_CHECK(theta.size() == NumParameters());
  GplvmParameters p;
  const Eigen::Index n = poses_.rows();
  p.latent = Eigen::Map<const RowMajorMatrix>(theta.data(), n, latent_dim_);
  p.active.resize(static_cast<Eigen::Index>(active_indices_.size()), latent_dim_);
  for (size_t m = 0; m < active_indices_.size(); ++m) {
    p.active.row(static_cast<Eigen::Index>(m)) = p.latent.row(active_indices_[m]);
  }
  const auto logs = theta.tail<4>();
  p.kernel.rbf_variance = std::exp(logs[0]);
  p.kernel.inverse_width = std::exp(logs[1]);
  p.kernel.bias = std::exp(logs[2]);
  p.kernel.noise_variance = noise_floor_ + std::exp(logs[3]);
  return p;
}

double GplvmObjective::operator()(const Eigen::VectorXd& theta, Eigen::VectorXd* gradient) const {
  const GplvmParameters p = Unpack(theta);
  const double infinity = std::numeric_limits<double>::infinity();
  if (!p.latent.allFinite()) return infinity;
  DtcTerms t;
  if (!ComputeTerms(p, poses_, poses_squared_norm_, &t)) return infinity;

  const double n = static_cast<double>(poses_.rows());
  const double d = static_cast<double>(poses_.cols());
  const Eigen::Index active_size = p.active.rows();
  const double m = static_cast<double>(active_size);
  const double w = p.kernel.noise_variance;
  // Eq. 3 with ln|Q + wI| = N ln w + ln|B|.
  const double value = 0.5 * d * (n * std::log(w) + t.log_det_b) + 0.5 * t.residual / w +
                       0.5 * n * d * std::log(2 * M_PI) + 0.5 * p.latent.squaredNorm();
  if (!std::isfinite(value)) return infinity;
  if (!gradient) return value;

  // dF = tr(G_uf^T dK_uf) + tr(G_uu^T dK_uu) + (dF/dw) dw + tr(X^T dX) with
  //   G_uu = D/2 (w A^-1 - K_uu^-1) + 1/2 R R^T,     A = w K_uu + K_uf K_fu,
  //   G_uf = D A^-1 K_uf - R (Y~ - K_fu R)^T / w,    R = A^-1 K_uf Y~ (weights),
  //   dF/dw = D (N - M + tr B^-1) / (2w) + |B^-1 V Y~ / w|^2 / (2w) - residual / (2 w^2).
  const Eigen::MatrixXd g_uu =
      0.5 * d * InverseDifference(t) + 0.5 * t.weights * t.weights.transpose();
  const Eigen::MatrixXd a_inv_k_uf = t.k_uu_llt.matrixU().solve(t.b_llt.solve(t.v)) / w;
  const Eigen::MatrixXd fit_residual = poses_ - t.k_uf.transpose() * t.weights;  // N x D
  const Eigen::MatrixXd g_uf = d * a_inv_k_uf - t.weights * fit_residual.transpose() / w;
  const double trace_b_inv =
      t.b_llt.solve(Eigen::MatrixXd::Identity(active_size, active_size)).trace();
  const double d_noise = 0.5 * d * (n - m + trace_b_inv) / w +
                         0.5 * t.b_solve_vy.squaredNorm() / w - 0.5 * t.residual / (w * w);

  const Eigen::MatrixXd h_uf = g_uf.cwiseProduct(t.rbf_uf);
  const Eigen::MatrixXd h_uu = g_uu.cwiseProduct(t.rbf_uu);
  Eigen::MatrixXd d_latent = p.latent;  // the N(0, I) prior
  Eigen::MatrixXd d_active = Eigen::MatrixXd::Zero(active_size, latent_dim_);
  AccumulateCrossGradient(h_uf, p, &d_active, &d_latent);
  // K_uu depends on U through both of its arguments: the two halves of the
  // symmetric G_uu contribute equally. The jitter diagonal has zero distance,
  // so it drops out here.
  const double g = p.kernel.inverse_width;
  d_active += -2 * g * (h_uu.rowwise().sum().asDiagonal() * p.active - h_uu * p.active);

  // U = X[I]: each active point's gradient flows to its training point.
  for (Eigen::Index k = 0; k < active_size; ++k)
    d_latent.row(active_indices_[k]) += d_active.row(k);

  gradient->resize(NumParameters());
  Eigen::Map<RowMajorMatrix>(gradient->data(), p.latent.rows(), latent_dim_) = d_latent;
  // Chain rule through the logs: dF/d ln a = a dF/da = sum(G .* rbf) since
  // dk/da = rbf / a; dk/dg = -|.|^2 rbf / 2; dk/db = 1; dw/dtheta = w - floor.
  gradient->tail<4>() << h_uf.sum() + h_uu.sum(),
      -0.5 * g * (h_uf.cwiseProduct(t.squared_uf).sum() + h_uu.cwiseProduct(t.squared_uu).sum()),
      p.kernel.bias * (g_uf.sum() + g_uu.sum()), (w - noise_floor_) * d_noise;
  if (!gradient->allFinite()) return infinity;
  return value;
}

bool GplvmObjective::Predictor(const GplvmParameters& parameters, DtcPredictor* predictor) const {
  DtcTerms t;
  if (!ComputeTerms(parameters, poses_, poses_squared_norm_, &t)) return false;
  predictor->weights = t.weights;
  predictor->variance_reduction = -InverseDifference(t);
  return predictor->weights.allFinite() && predictor->variance_reduction.allFinite();
}

BackConstrainedObjective::BackConstrainedObjective(const GplvmObjective& inner,
                                                   const Eigen::MatrixXd& poses,
                                                   double inverse_width)
    : inner_(inner),
      kernel_((-0.5 * inverse_width * SquaredDistances(poses, poses).array()).exp()),
      latent_dim_(static_cast<int>((inner.NumParameters() - 4) / poses.rows())) {
  LLCTRACK_CHECK(inverse_width > 0);
  LLCTRACK_CHECK(latent_dim_ * poses.rows() + 4 == inner.NumParameters());
}

Eigen::VectorXd BackConstrainedObjective::FromInner(const Eigen::VectorXd& inner_theta,
                                                    double ridge) const {
  const Eigen::Index n = kernel_.rows();
  Eigen::MatrixXd regularised = kernel_;
  regularised.diagonal().array() += ridge;
  const Eigen::MatrixXd latent =
      Eigen::Map<const RowMajorMatrix>(inner_theta.data(), n, latent_dim_);
  Eigen::VectorXd theta = inner_theta;
  Eigen::Map<RowMajorMatrix>(theta.data(), n, latent_dim_) = regularised.llt().solve(latent);
  return theta;
}

Eigen::VectorXd BackConstrainedObjective::ToInner(const Eigen::VectorXd& theta) const {
  const Eigen::Index n = kernel_.rows();
  Eigen::VectorXd inner_theta = theta;
  Eigen::Map<RowMajorMatrix>(inner_theta.data(), n, latent_dim_) =
      kernel_ * Eigen::Map<const RowMajorMatrix>(theta.data(), n, latent_dim_);
  return inner_theta;
}

double BackConstrainedObjective::operator()(const Eigen::VectorXd& theta,
                                            Eigen::VectorXd* gradient) const {
  Eigen::VectorXd inner_gradient;
  const double value = inner_(ToInner(theta), gradient ? &inner_gradient : nullptr);
  if (gradient && std::isfinite(value)) {
    const Eigen::Index n = kernel_.rows();
    *gradient = inner_gradient;
    Eigen::Map<RowMajorMatrix>(gradient->data(), n, latent_dim_) =
        kernel_ * Eigen::Map<const RowMajorMatrix>(inner_gradient.data(), n, latent_dim_);
  }
  return value;
}

}  // namespace llctrack::internal
