#include "llctrack/learn/lle.h"

#include <gtest/gtest.h>

#include <Eigen/QR>
#include <algorithm>
#include <random>

#include "llctrack/util/error.h"

namespace llctrack {
namespace {

Eigen::MatrixXd RandomData(int n, int dim, std::mt19937_64& rng) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  Eigen::MatrixXd data(n, dim);
  for (int i = 0; i < data.size(); ++i) data.data()[i] = gauss(rng);
  return data;
}

TEST(NearestNeighborsTest, MatchesBruteForce) {
  std::mt19937_64 rng(1);
  const Eigen::MatrixXd data = RandomData(400, 10, rng);
  const Eigen::MatrixXi found = FindNearestNeighbors(data, 7);
  for (int n = 0; n < 400; ++n) {
    std::vector<std::pair<double, int>> all;
    for (int m = 0; m < 400; ++m) {
      if (m != n) all.emplace_back((data.row(m) - data.row(n)).squaredNorm(), m);
    }
    std::sort(all.begin(), all.end());
    for (int k = 0; k < 7; ++k) EXPECT_EQ(found(n, k), all[k].second) << "row " << n;
  }
}

TEST(NearestNeighborsTest, DuplicatesAreNeighboursButNeverSelf) {
  Eigen::MatrixXd data(6, 2);
  data << 0, 0, 0, 0, 0, 0, 1, 0, 0, 1, 5, 5;  // rows 0-2 coincide
  const Eigen::MatrixXi found = FindNearestNeighbors(data, 2);
  for (int n = 0; n < 3; ++n) {
    for (int k = 0; k < 2; ++k) {
      EXPECT_NE(found(n, k), n);
      EXPECT_LT(found(n, k), 3) << "the two other copies are the nearest";
    }
  }
}

TEST(LleWeightsTest, RowsSumToOneOverKNeighbours) {
  std::mt19937_64 rng(2);
  for (int dim : {3, 12}) {  // K > D (regularised) and K <= D
    const Eigen::MatrixXd data = RandomData(300, dim, rng);
    LleOptions options;
    options.neighbors = 8;
    const auto weights = ComputeLleWeights(data, options);
    ASSERT_EQ(weights.rows(), 300);
    for (int n = 0; n < 300; ++n) {
      double sum = 0;
      int count = 0;
      for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(weights, n); it; ++it) {
        EXPECT_NE(it.col(), n) << "no self weight";
        EXPECT_TRUE(std::isfinite(it.value()));
        sum += it.value();
        ++count;
      }
      EXPECT_EQ(count, 8);
      EXPECT_NEAR(sum, 1.0, 1e-12);
    }
  }
}

TEST(LleWeightsTest, ReproducesAPointOnAPlaneExactly) {
  // Points on a 2-D affine plane in 5-D: each is an affine combination of any
  // three of its neighbours, so the sum-to-one least squares (K = 4 <= D, no
  // regularisation) reconstructs it to rounding error.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> unit(-1, 1);
  const Eigen::MatrixXd basis = RandomData(2, 5, rng);
  const Eigen::RowVectorXd origin = RandomData(1, 5, rng);
  Eigen::MatrixXd data(200, 5);
  for (int n = 0; n < 200; ++n)
    data.row(n) = origin + unit(rng) * basis.row(0) + unit(rng) * basis.row(1);
  LleOptions options;
  options.neighbors = 4;
  const auto weights = ComputeLleWeights(data, options);
  const Eigen::MatrixXd reconstructed = weights * data;
  EXPECT_LT((reconstructed - data).cwiseAbs().maxCoeff(), 1e-8);
}

TEST(LleWeightsTest, InvariantToRotationTranslationAndScale) {
  std::mt19937_64 rng(4);
  const Eigen::MatrixXd data = RandomData(150, 6, rng);
  const Eigen::MatrixXd rotation =
      Eigen::HouseholderQR<Eigen::MatrixXd>(RandomData(6, 6, rng)).householderQ();
  Eigen::RowVectorXd shift = RandomData(1, 6, rng);
  const Eigen::MatrixXd moved = (3.0 * data * rotation.transpose()).rowwise() + shift;
  for (int k : {5, 9}) {  // K <= D and K > D
    LleOptions options;
    options.neighbors = k;
    const Eigen::MatrixXd a = ComputeLleWeights(data, options);
    const Eigen::MatrixXd b = ComputeLleWeights(moved, options);
    EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-8) << "K = " << k;
  }
}

TEST(LleWeightsTest, RegularisedWeightsStillReconstructNearby) {
  // K > D: the Gram matrix is singular; the ridge must give finite weights
  // whose reconstruction stays close to the point (a 1-D curve in 2-D).
  Eigen::MatrixXd data(100, 2);
  for (int n = 0; n < 100; ++n) data.row(n) << std::cos(0.05 * n), std::sin(0.05 * n);
  LleOptions options;
  options.neighbors = 6;
  const Eigen::MatrixXd reconstructed = ComputeLleWeights(data, options) * data;
  EXPECT_LT((reconstructed - data).rowwise().norm().maxCoeff(), 0.01);
}

TEST(LleWeightsTest, RejectsTooFewRowsAndBadOptions) {
  LleOptions options;
  options.neighbors = 10;
  EXPECT_THROW(ComputeLleWeights(Eigen::MatrixXd::Random(10, 3), options), Error);
  options.regularization = -1;
  EXPECT_THROW(ComputeLleWeights(Eigen::MatrixXd::Random(50, 3), options), Error);
  Eigen::MatrixXd bad = Eigen::MatrixXd::Random(50, 3);
  bad(1, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(ComputeLleWeights(bad, LleOptions{}), Error);
}

}  // namespace
}  // namespace llctrack
