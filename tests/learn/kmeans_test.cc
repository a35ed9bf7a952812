#include "llctrack/learn/kmeans.h"

#include <gtest/gtest.h>

#include <set>

#include "llctrack/util/error.h"

namespace llctrack {
namespace {

// Three tight blobs far apart in 4-D.
Eigen::MatrixXd ThreeBlobs(std::mt19937_64& rng, Eigen::VectorXi* labels) {
  const Eigen::MatrixXd centres =
      (Eigen::MatrixXd(3, 4) << 0, 0, 0, 0, 10, 0, 0, 0, 0, 10, 10, 0).finished();
  std::normal_distribution<double> gauss(0.0, 0.3);
  Eigen::MatrixXd data(300, 4);
  labels->resize(300);
  for (int n = 0; n < 300; ++n) {
    (*labels)[n] = n % 3;
    for (int j = 0; j < 4; ++j) data(n, j) = centres((*labels)[n], j) + gauss(rng);
  }
  return data;
}

TEST(KMeansTest, FindsWellSeparatedBlobs) {
  std::mt19937_64 data_rng(1);
  Eigen::VectorXi labels;
  const Eigen::MatrixXd data = ThreeBlobs(data_rng, &labels);
  KMeansOptions options;
  options.clusters = 3;
  std::mt19937_64 rng(5);
  const KMeansResult result = KMeans(data, options, rng);
  EXPECT_TRUE(result.converged);
  // Each true blob maps to exactly one cluster, and the clusters differ.
  std::set<int> used;
  for (int blob = 0; blob < 3; ++blob) {
    std::set<int> clusters;
    for (int n = 0; n < 300; ++n) {
      if (labels[n] == blob) clusters.insert(result.assignment[n]);
    }
    ASSERT_EQ(clusters.size(), 1u) << "blob " << blob << " was split";
    used.insert(*clusters.begin());
  }
  EXPECT_EQ(used.size(), 3u);
  EXPECT_EQ(result.counts.sum(), 300);
  // The objective equals its definition from the returned pieces.
  double objective = 0;
  for (int n = 0; n < 300; ++n) {
    objective += (data.row(n) - result.centroids.row(result.assignment[n])).squaredNorm();
  }
  EXPECT_NEAR(result.sum_squared_distance, objective, 1e-9 * objective);
  // Each point sits with its nearest centroid.
  for (int n = 0; n < 300; ++n) {
    Eigen::Index nearest;
    (result.centroids.rowwise() - data.row(n)).rowwise().squaredNorm().minCoeff(&nearest);
    EXPECT_EQ(nearest, result.assignment[n]);
  }
}

TEST(KMeansTest, SameSeedSameClustering) {
  std::mt19937_64 data_rng(2);
  Eigen::VectorXi labels;
  const Eigen::MatrixXd data = ThreeBlobs(data_rng, &labels);
  KMeansOptions options;
  options.clusters = 7;  // more clusters than blobs: the seeding matters
  std::mt19937_64 a(11), b(11);
  const KMeansResult first = KMeans(data, options, a);
  const KMeansResult second = KMeans(data, options, b);
  EXPECT_EQ(first.assignment, second.assignment);
  EXPECT_EQ(first.centroids, second.centroids);
}

TEST(KMeansTest, NoClusterIsEmptyWhenRowsAreDistinct) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> unit(0, 1);
  Eigen::MatrixXd data(40, 2);
  for (int i = 0; i < data.size(); ++i) data.data()[i] = unit(rng);
  KMeansOptions options;
  options.clusters = 20;
  const KMeansResult result = KMeans(data, options, rng);
  EXPECT_GE(result.counts.minCoeff(), 1);
}

TEST(KMeansTest, RejectsTooFewRowsAndBadData) {
  std::mt19937_64 rng(4);
  KMeansOptions options;
  options.clusters = 5;
  EXPECT_THROW(KMeans(Eigen::MatrixXd::Zero(4, 2), options, rng), Error);
  Eigen::MatrixXd bad = Eigen::MatrixXd::Zero(10, 2);
  bad(3, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(KMeans(bad, options, rng), Error);
  options.clusters = 0;
  std::string why;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("clusters"), std::string::npos);
}

}  // namespace
}  // namespace llctrack
