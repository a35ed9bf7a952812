#include "llctrack/learn/kmeans.h"

#include <limits>
#include <sstream>

#include "llctrack/util/check_failure.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

// N x K squared Euclidean distances from every row to every centroid.
Eigen::MatrixXd SquaredDistances(const Eigen::MatrixXd& data, const Eigen::MatrixXd& centroids) {
  Eigen::MatrixXd distances(data.rows(), centroids.rows());
  for (Eigen::Index k = 0; k < centroids.rows(); ++k) {
    distances.col(k) = (data.rowwise() - centroids.row(k)).rowwise().squaredNorm();
  }
  return distances;
}

// k-means++: the first centroid uniformly, each next one with probability
// proportional to the squared distance to the nearest centroid chosen so far.
Eigen::MatrixXd SeedPlusPlus(const Eigen::MatrixXd& data, int clusters, std::mt19937_64& rng) {
  const Eigen::Index n = data.rows();
  Eigen::MatrixXd centroids(clusters, data.cols());
  std::uniform_int_distribution<Eigen::Index> uniform(0, n - 1);
  centroids.row(0) = data.row(uniform(rng));
  Eigen::VectorXd nearest = (data.rowwise() - centroids.row(0)).rowwise().squaredNorm();
  for (int k = 1; k < clusters; ++k) {
    const double total = nearest.sum();
    Eigen::Index chosen = uniform(rng);  // all rows identical to a centroid: any row will do
    if (total > 0) {
      std::uniform_real_distribution<double> unit(0.0, total);
      double target = unit(rng);
      for (chosen = 0; chosen < n - 1; ++chosen) {
        target -= nearest[chosen];
        if (target < 0) break;
      }
    }
    centroids.row(k) = data.row(chosen);
    nearest = nearest.cwiseMin((data.rowwise() - centroids.row(k)).rowwise().squaredNorm());
  }
  return centroids;
}

}  // namespace

bool KMeansOptions::Check(std::string* error) const {
  const CheckFailure fail(error);
  if (clusters < 1) return fail("clusters must be >= 1 (got ", clusters, ")");
  if (max_iterations < 1) return fail("max_iterations must be >= 1 (got ", max_iterations, ")");
  return true;
}

KMeansResult KMeans(const Eigen::MatrixXd& data, const KMeansOptions& options,
                    std::mt19937_64& rng) {
  std::string problem;
  if (!options.Check(&problem)) throw Error("k-means options: " + problem);
  if (data.rows() < options.clusters) {
    std::ostringstream message;
    message << "k-means: " << data.rows() << " data rows cannot fill " << options.clusters
            << " clusters";
    throw Error(message.str());
  }
  if (!data.allFinite()) throw Error("k-means: the data contain NaN or infinite values");

  const int k_count = options.clusters;
  KMeansResult result;
  result.centroids = SeedPlusPlus(data, k_count, rng);
  result.assignment = Eigen::VectorXi::Constant(data.rows(), -1);
  for (result.iterations = 1; result.iterations <= options.max_iterations; ++result.iterations) {
    const Eigen::MatrixXd distances = SquaredDistances(data, result.centroids);
    bool changed = false;
    for (Eigen::Index n = 0; n < data.rows(); ++n) {
      int best;
      distances.row(n).minCoeff(&best);
      changed |= best != result.assignment[n];
      result.assignment[n] = best;
    }
    // Update step; an emptied cluster moves to the row worst served by its
    // current centroid, which strictly lowers the objective.
    result.counts = Eigen::VectorXi::Zero(k_count);
    Eigen::MatrixXd sums = Eigen::MatrixXd::Zero(k_count, data.cols());
    for (Eigen::Index n = 0; n < data.rows(); ++n) {
      ++result.counts[result.assignment[n]];
      sums.row(result.assignment[n]) += data.row(n);
    }
    for (int k = 0; k < k_count; ++k) {
      if (result.counts[k] > 0) {
        result.centroids.row(k) = sums.row(k) / result.counts[k];
        continue;
      }
      Eigen::VectorXd own(data.rows());
      for (Eigen::Index n = 0; n < data.rows(); ++n) own[n] = distances(n, result.assignment[n]);
      Eigen::Index farthest;
      own.maxCoeff(&farthest);
      if (result.counts[result.assignment[farthest]] <= 1) continue;  // cannot steal a singleton
      --result.counts[result.assignment[farthest]];
      result.assignment[farthest] = k;
      result.counts[k] = 1;
      result.centroids.row(k) = data.row(farthest);
      changed = true;
    }
    if (!changed) {
      result.converged = true;
      break;
    }
  }
  result.iterations = std::min(result.iterations, options.max_iterations);
  // Final assignment against the final centroids, so the returned pieces agree.
  const Eigen::MatrixXd distances = SquaredDistances(data, result.centroids);
  result.counts = Eigen::VectorXi::Zero(k_count);
  result.sum_squared_distance = 0;
  for (Eigen::Index n = 0; n < data.rows(); ++n) {
    int best;
    result.sum_squared_distance += distances.row(n).minCoeff(&best);
    result.assignment[n] = best;
    ++result.counts[best];
  }
  return result;
}

}  // namespace llctrack
