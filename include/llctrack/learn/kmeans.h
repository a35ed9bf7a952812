// k-means clustering (Lloyd's algorithm with k-means++ seeding), used to
// initialise the mixture of factor analyzers (learn/mfa.h).
#pragma once

#include <Eigen/Core>
#include <random>
#include <string>

namespace llctrack {

struct KMeansOptions {
  int clusters = 10;
  // Lloyd iterations at most; it stops earlier when no assignment changes.
  int max_iterations = 100;

  bool Check(std::string* error) const;
};

struct KMeansResult {
  Eigen::MatrixXd centroids;   // K x D, row k = centroid of cluster k
  Eigen::VectorXi assignment;  // N, cluster index of each data row
  // K, members per cluster; >= 1 unless the data have fewer distinct rows
  // than clusters.
  Eigen::VectorXi counts;
  double sum_squared_distance = 0;  // sum over rows of |y_n - centroid|^2
  int iterations = 0;
  bool converged = false;  // assignments stopped changing
};

// Clusters the rows of `data` (N x D, N >= options.clusters). Seeding is
// k-means++ (Arthur & Vassilvitskii 2007) drawn from `rng`, so the same seed
// gives the same clustering. A cluster that loses all its members is
// re-seeded at the row farthest from its current centroid. Throws llctrack::Error when the options
// are invalid or there are fewer rows than clusters.
KMeansResult KMeans(const Eigen::MatrixXd& data, const KMeansOptions& options,
                    std::mt19937_64& rng);

}  // namespace llctrack
