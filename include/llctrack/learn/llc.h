// Global coordination of the factor analyzers' local coordinates: Locally
// Linear Coordination (LLC, Teh & Roweis 2002), paper Sec. 3.1, Eq. 6-10.
//
// Every local model s gets an affine map into one global latent space,
//     g = T_Gs z_s + kappa_s,                                        (Eq. 1)
// and a point's latent coordinate is the responsibility-weighted blend
//     g_n = sum_s r_ns (T_Gs z_ns + kappa_s) = L^T u_n,              (Eq. 6)
//     u_n = [r_n1 z_n1; r_n1; ...; r_nS z_nS; r_nS]   (S(d+1) entries),
// i.e. G = U L with G (N x d'), U (N x S(d+1)) and L (S(d+1) x d'); block s of
// L's rows is [T_Gs^T; kappa_s^T]. The maps are chosen so that G keeps the
// LLE reconstruction weights W of the data (Eq. 7) while being centred with
// unit covariance (Eq. 9-10); see CoordinateMfa.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <string>

#include "llctrack/learn/mfa.h"

namespace llctrack {

struct LlcOptions {
  // d', the dimension of the global latent space (paper, Sec. 3.2: 3).
  int latent_dim = 3;

  bool Check(std::string* error) const;
};

struct LlcSummary {
  // The latent_dim + 1 smallest generalised eigenvalues of A v = lambda B v,
  // ascending. Entry 0 is the trivial constant solution (~0); entries 1..d'
  // are the embedding costs of the latent axes. A second eigenvalue near zero
  // means the neighbourhood graph falls apart into disconnected pieces.
  Eigen::VectorXd eigenvalues;
  // Eq. 8 at the optimum: sum_n |g_n - sum_m w_nm g_m|^2 / N (per row).
  double cost_per_row = 0;
  std::string message;
};

struct Coordination {
  Eigen::MatrixXd alignment;  // L, S(d+1) x d'
  Eigen::MatrixXd latent;     // G = U L, N x d', centred, (1/N) G^T G = I
};

// U of Eq. 6 (N x S(d+1)) from the MFA posterior of N rows.
Eigen::MatrixXd CoordinationBasis(const MfaPosterior& posterior);

// Solves Eq. 8-10 for L. `posterior` comes from the fitted MFA on the same N
// rows whose LLE weights are `weights` (N x N, rows summing to one). Throws
// llctrack::Error for invalid options, mismatched sizes, or a problem whose
// constraint matrix B is not positive definite.
Coordination CoordinateMfa(const MfaPosterior& posterior,
                           const Eigen::SparseMatrix<double, Eigen::RowMajor>& weights,
                           const LlcOptions& options, LlcSummary* summary = nullptr);

}  // namespace llctrack
