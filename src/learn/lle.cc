#include "llctrack/learn/lle.h"

#include <Eigen/Cholesky>
#include <nanoflann.hpp>
#include <sstream>
#include <vector>

#include "llctrack/util/check_failure.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using KdTree = nanoflann::KDTreeEigenMatrixAdaptor<RowMajorMatrix>;

void CheckInput(const Eigen::MatrixXd& data, int neighbors) {
  if (neighbors < 1) throw Error("LLE: neighbors must be >= 1");
  if (data.rows() <= neighbors) {
    std::ostringstream message;
    message << "LLE: " << data.rows() << " data rows are too few for " << neighbors
            << " neighbours each";
    throw Error(message.str());
  }
  if (!data.allFinite()) throw Error("LLE: the data contain NaN or infinite values");
}

// Sum-to-one least squares weights of one point from its neighbours.
Eigen::VectorXd ReconstructionWeights(const Eigen::RowVectorXd& point,
                                      const Eigen::MatrixXd& neighbours, double regularization) {
  const Eigen::MatrixXd differences = neighbours.rowwise() - point;  // K x D
  Eigen::MatrixXd gram = differences * differences.transpose();      // K x K
  const Eigen::Index k = gram.rows();
  const double trace = gram.trace();
  const double ridge = k > differences.cols() ? regularization : 1e-12;
  // trace == 0: every neighbour coincides with the point; equal weights.
  gram.diagonal().array() += trace > 0 ? ridge * trace : 1.0;
  const Eigen::VectorXd raw = gram.ldlt().solve(Eigen::VectorXd::Ones(k));
  return raw / raw.sum();
}

}  // namespace

bool LleOptions::Check(std::string* error) const {
  const CheckFailure fail(error);
  if (neighbors < 1) return fail("neighbors must be >= 1 (got ", neighbors, ")");
  if (!(regularization > 0) || !std::isfinite(regularization))
    return fail("regularization must be positive (got ", regularization, ")");
  return true;
}

Eigen::MatrixXi FindNearestNeighbors(const Eigen::MatrixXd& data, int neighbors) {
  CheckInput(data, neighbors);
  const RowMajorMatrix points = data;
  const KdTree tree(static_cast<KdTree::Dimension>(points.cols()), std::cref(points), 10);
  tree.index->buildIndex();
  Eigen::MatrixXi result(points.rows(), neighbors);
  std::vector<Eigen::Index> indices(neighbors + 1);
  std::vector<double> distances(neighbors + 1);
  for (Eigen::Index n = 0; n < points.rows(); ++n) {
    tree.query(points.row(n).data(), neighbors + 1, indices.data(), distances.data());
    // The point itself is among the K + 1 nearest (distance 0), though not
    // necessarily first when it has exact duplicates.
    int column = 0;
    for (int i = 0; i <= neighbors && column < neighbors; ++i) {
      if (indices[i] != n) result(n, column++) = static_cast<int>(indices[i]);
    }
  }
  return result;
}

Eigen::SparseMatrix<double, Eigen::RowMajor> ComputeLleWeights(const Eigen::MatrixXd& data,
                                                               const LleOptions& options) {
  std::string problem;
  if (!options.Check(&problem)) throw Error("LLE options: " + problem);
  const Eigen::MatrixXi neighbours = FindNearestNeighbors(data, options.neighbors);
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(data.rows() * options.neighbors);
  Eigen::MatrixXd local(options.neighbors, data.cols());
  for (Eigen::Index n = 0; n < data.rows(); ++n) {
    for (int k = 0; k < options.neighbors; ++k) local.row(k) = data.row(neighbours(n, k));
    const Eigen::VectorXd w = ReconstructionWeights(data.row(n), local, options.regularization);
    for (int k = 0; k < options.neighbors; ++k) {
      entries.emplace_back(static_cast<int>(n), neighbours(n, k), w[k]);
    }
  }
  Eigen::SparseMatrix<double, Eigen::RowMajor> weights(data.rows(), data.rows());
  weights.setFromTriplets(entries.begin(), entries.end());
  return weights;
}

}  // namespace llctrack
