#include "llctrack/learn/llc.h"

#include <Eigen/Eigenvalues>
#include <sstream>

#include "llctrack/util/check_failure.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

// Fixes each latent axis' sign (an eigenvector's sign is arbitrary) so that
// its largest-magnitude coordinate is positive: the same data then give the
// same picture, whatever the eigensolver's internals do.
void FixSigns(Coordination& coordination) {
  for (Eigen::Index k = 0; k < coordination.latent.cols(); ++k) {
    Eigen::Index largest;
    coordination.latent.col(k).cwiseAbs().maxCoeff(&largest);
    if (coordination.latent(largest, k) < 0) {
      coordination.latent.col(k) *= -1;
      coordination.alignment.col(k) *= -1;
    }
  }
}

}  // namespace

bool LlcOptions::Check(std::string* error) const {
  const CheckFailure fail(error);
  if (latent_dim < 1) return fail("latent_dim must be >= 1 (got ", latent_dim, ")");
  return true;
}

Eigen::MatrixXd CoordinationBasis(const MfaPosterior& posterior) {
  const Eigen::Index rows = posterior.responsibilities.rows();
  const int count = static_cast<int>(posterior.local_coordinates.size());
  LLCTRACK_CHECK(count == posterior.responsibilities.cols());
  const Eigen::Index d = count > 0 ? posterior.local_coordinates[0].cols() : 0;
  Eigen::MatrixXd basis(rows, count * (d + 1));
  for (int s = 0; s < count; ++s) {
    const Eigen::VectorXd r = posterior.responsibilities.col(s);
    basis.middleCols(s * (d + 1), d) = r.asDiagonal() * posterior.local_coordinates[s];
    basis.col(s * (d + 1) + d) = r;
  }
  return basis;
}

// Derivation of A and B (the paper's printed A = U (I - W^T)(I - W) U^T mixes
// up the transposes; with U as N x S(d+1) and G = U L it is the following):
//   Eq. 8: sum_n |g_n - sum_m w_nm g_m|^2 = |(I - W) G|_F^2
//          = Tr(G^T (I - W)^T (I - W) G) = Tr(L^T A L),
//          A = U^T (I - W)^T (I - W) U = E^T E with E = (I - W) U,
//   Eq. 10: (1/N) G^T G = L^T B L = I with B = U^T U / N.
// Minimising Tr(L^T A L) subject to L^T B L = I (Rayleigh-Ritz) takes the
// generalised eigenvectors of A v = lambda B v with the smallest eigenvalues.
// The smallest is trivial: since sum_s r_ns = 1, the vector e with ones in
// the kappa slots gives U e = 1, and (I - W) 1 = 0 because W's rows sum to
// one, so A e = 0 -- every point mapped to one spot. The eigenvectors are
// B-orthogonal, v^T B e = mean(U v) = 0, so the 2nd to (d'+1)-th ones give a
// centred G (Eq. 9) with unit covariance (Eq. 10).
Coordination CoordinateMfa(const MfaPosterior& posterior,
                           const Eigen::SparseMatrix<double, Eigen::RowMajor>& weights,
                           const LlcOptions& options, LlcSummary* summary) {
  std::string problem;
  if (!options.Check(&problem)) throw Error("LLC options: " + problem);
  const Eigen::MatrixXd basis = CoordinationBasis(posterior);  // U
  const Eigen::Index rows = basis.rows();
  if (weights.rows() != rows || weights.cols() != rows) {
    throw Error("LLC: the LLE weights do not match the number of rows of the posterior");
  }
  if (options.latent_dim + 1 > basis.cols()) {
    std::ostringstream message;
    message << "LLC: latent_dim " << options.latent_dim << " needs more than the " << basis.cols()
            << " coordination parameters per axis (S (d + 1))";
    throw Error(message.str());
  }

  const Eigen::MatrixXd residual = basis - weights * basis;  // E = (I - W) U
  const Eigen::MatrixXd a = residual.transpose() * residual;
  Eigen::MatrixXd b = basis.transpose() * basis / static_cast<double>(rows);
  // B is singular only when a local model holds no data at all; a ridge far
  // below rounding of the data keeps Cholesky well-defined without moving
  // the solution measurably (the exact centring is restored below).
  b.diagonal().array() += 1e-12 * b.trace() / b.rows();
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> solver(
      a, b, Eigen::ComputeEigenvectors | Eigen::Ax_lBx);
  if (solver.info() != Eigen::Success) {
    throw Error("LLC: the generalised eigenproblem failed (B not positive definite)");
  }

  Coordination coordination;
  coordination.alignment = solver.eigenvectors().middleCols(1, options.latent_dim);
  coordination.latent = basis * coordination.alignment;
  // Exact Eq. 9: shift every kappa_s by the mean; as sum_s r_ns = 1 this
  // moves every g_n by the same amount.
  const Eigen::RowVectorXd mean = coordination.latent.colwise().mean();
  const Eigen::Index d1 = basis.cols() / posterior.responsibilities.cols();
  for (Eigen::Index s = 0; s < posterior.responsibilities.cols(); ++s) {
    coordination.alignment.row(s * d1 + d1 - 1) -= mean;
  }
  coordination.latent.rowwise() -= mean;
  FixSigns(coordination);

  if (summary) {
    summary->eigenvalues = solver.eigenvalues().head(options.latent_dim + 1);
    const Eigen::MatrixXd moved = coordination.latent - weights * coordination.latent;
    summary->cost_per_row = moved.squaredNorm() / rows;
    std::ostringstream message;
    message << "generalised eigenvalues " << summary->eigenvalues.transpose();
    const double scale = summary->eigenvalues.cwiseAbs().maxCoeff();
    if (summary->eigenvalues.size() > 1 && summary->eigenvalues[1] <= 1e-9 * scale) {
      message << "; warning: a second near-zero eigenvalue, the neighbourhood graph is "
                 "disconnected and the latent space collapses its pieces";
    }
    summary->message = message.str();
  }
  return coordination;
}

}  // namespace llctrack
