// Locally linear reconstruction weights (LLE, Roweis & Saul 2000), the
// neighbourhood structure that the global coordination preserves (paper,
// Eq. 7; Algorithm 1, first step).
//
// Each row y_n is reconstructed from its K nearest neighbours (Euclidean,
// found with a nanoflann kd-tree, O(N log N)):
//     minimise |y_n - sum_m w_nm y_m|^2   subject to sum_m w_nm = 1.
// With the local Gram matrix C_jk = (y_n - y_j) . (y_n - y_k) the solution is
// w = C^-1 1 / (1^T C^-1 1). When K > D, C (K x K, rank <= D) is singular and
// the solution is not unique: C is regularised by adding
// regularization * trace(C) to its diagonal (Roweis & Saul's reference lle.m,
// tol = 1e-3; Saul & Roweis 2003, "Think globally, fit locally", Sec. 5.2),
// which favours evenly spread weights among the near-optimal ones. When K <= D only a 1e-12 *
// trace(C) guard is added, so a point that lies exactly in the affine hull of its neighbours is
// still reproduced to rounding error.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <string>

namespace llctrack {

struct LleOptions {
  // K, neighbours per point. LLE needs K > d' (the embedding dimension) for
  // the weights to pin down a d'-dimensional embedding, and neighbourhoods
  // small enough to be linear; Roweis & Saul use K = 12, and the CMU walking
  // data are reconstructed best near it (see docs/formats/model.md).
  int neighbors = 12;
  // Relative ridge on the local Gram matrix when K > D (see above).
  double regularization = 1e-3;

  bool Check(std::string* error) const;
};

// N x K indices of the K nearest other rows of `data` (N x D), nearest first.
// A row never lists itself; exact duplicates of it are listed like any other
// row. Requires N > K.
Eigen::MatrixXi FindNearestNeighbors(const Eigen::MatrixXd& data, int neighbors);

// N x N reconstruction weights W (Eq. 7): row n holds the K weights of row
// n's neighbours (never w_nn) and sums to one. Throws llctrack::Error for
// invalid options, non-finite data or N <= K.
Eigen::SparseMatrix<double, Eigen::RowMajor> ComputeLleWeights(const Eigen::MatrixXd& data,
                                                               const LleOptions& options);

}  // namespace llctrack
