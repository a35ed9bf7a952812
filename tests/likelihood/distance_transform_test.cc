#include "llctrack/likelihood/distance_transform.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

namespace llctrack {
namespace {

cv::Mat RandomMask(int rows, int cols, double density, std::mt19937_64* rng) {
  std::bernoulli_distribution feature(density);
  cv::Mat mask(rows, cols, CV_8UC1);
  for (int y = 0; y < rows; ++y) {
    for (int x = 0; x < cols; ++x) mask.at<uchar>(y, x) = feature(*rng) ? 255 : 0;
  }
  return mask;
}

double MaxAbsDifference(const cv::Mat& a, const cv::Mat& b) { return cv::norm(a, b, cv::NORM_INF); }

TEST(TruncatedDistanceTransform, EqualsBruteForceOnRandomMasks) {
  std::mt19937_64 rng(7);
  for (double density : {0.0005, 0.003, 0.02, 0.2}) {
    for (float truncation : {1.0f, 3.5f, 10.0f, 40.0f}) {
      const cv::Mat mask = RandomMask(37, 53, density, &rng);
      cv::Mat fast, brute;
      TruncatedDistanceTransform(mask, truncation, &fast);
      BruteForceDistanceTransform(mask, truncation, &brute);
      ASSERT_EQ(fast.type(), CV_32F);
      EXPECT_LT(MaxAbsDifference(fast, brute), 1e-5)
          << "density " << density << " truncation " << truncation;
    }
  }
}

TEST(TruncatedDistanceTransform, AgreesWithOpenCvBelowTheTruncation) {
  // Independent check: OpenCV's exact L2 transform (distance to the nearest
  // zero pixel, so the features are inverted).
  std::mt19937_64 rng(11);
  const cv::Mat mask = RandomMask(120, 160, 0.004, &rng);
  const float truncation = 12.0f;
  cv::Mat fast, opencv;
  TruncatedDistanceTransform(mask, truncation, &fast);
  cv::distanceTransform(mask == 0, opencv, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  cv::min(opencv, truncation, opencv);
  EXPECT_LT(MaxAbsDifference(fast, opencv), 1e-3);
}

TEST(TruncatedDistanceTransform, NoFeatureGivesTheTruncationEverywhere) {
  const cv::Mat empty(20, 30, CV_8UC1, cv::Scalar(0));
  cv::Mat distance;
  TruncatedDistanceTransform(empty, 7.0f, &distance);
  double lo, hi;
  cv::minMaxLoc(distance, &lo, &hi);
  EXPECT_EQ(lo, 7.0);
  EXPECT_EQ(hi, 7.0);
}

TEST(TruncatedDistanceTransform, SingleFeatureGivesEuclideanDistances) {
  cv::Mat mask(15, 15, CV_8UC1, cv::Scalar(0));
  mask.at<uchar>(4, 9) = 1;
  cv::Mat distance;
  TruncatedDistanceTransform(mask, 100.0f, &distance);
  for (int y = 0; y < 15; ++y) {
    for (int x = 0; x < 15; ++x) {
      EXPECT_FLOAT_EQ(distance.at<float>(y, x), std::hypot(x - 9.0f, y - 4.0f));
    }
  }
}

// Every query pixel in and around the tile (beyond the truncation on all
// sides) against the brute force over the tile's features placed in a larger image.
TEST(ColumnDistanceField, QueriesEqualBruteForceInsideAndOutsideTheTile) {
  std::mt19937_64 rng(3);
  ColumnDistanceField field;  // reused across builds on purpose
  for (double density : {0.001, 0.01, 0.05, 0.3}) {
    for (int truncation : {1, 4, 9}) {
      const cv::Mat tile = RandomMask(23, 17, density, &rng);
      const cv::Point origin(truncation + 3, truncation + 2);
      cv::Mat image(tile.rows + 2 * origin.y, tile.cols + 2 * origin.x, CV_8UC1, cv::Scalar(0));
      tile.copyTo(image(cv::Rect(origin, tile.size())));
      cv::Mat brute;
      BruteForceDistanceTransform(image, static_cast<float>(truncation), &brute);
      field.Build(tile, origin, truncation);
      for (int y = -2; y < image.rows + 2; ++y) {
        for (int x = -2; x < image.cols + 2; ++x) {
          const bool in_image = y >= 0 && x >= 0 && y < image.rows && x < image.cols;
          const float expected = in_image ? brute.at<float>(y, x) : -1.0f;
          if (!in_image) continue;
          ASSERT_NEAR(field.Distance(x, y), expected, 1e-5)
              << "(" << x << "," << y << ") density " << density << " T " << truncation;
        }
      }
    }
  }
}

TEST(ColumnDistanceField, FarQueriesAndEmptyTilesGiveTheTruncation) {
  cv::Mat tile(5, 5, CV_8UC1, cv::Scalar(0));
  ColumnDistanceField field;
  field.Build(tile, cv::Point(10, 10), 4);
  EXPECT_TRUE(field.empty());
  EXPECT_EQ(field.Distance(12, 12), 4.0f);
  EXPECT_EQ(field.MeanDistance({}), 4.0);
  tile.at<uchar>(2, 2) = 255;
  field.Build(tile, cv::Point(10, 10), 4);
  EXPECT_EQ(field.Distance(12, 12), 0.0f);
  EXPECT_EQ(field.Distance(-100, 5000), 4.0f);
  EXPECT_FLOAT_EQ(field.Distance(15, 12), 3.0f);  // 3 columns right, outside the tile
  EXPECT_FLOAT_EQ(field.Distance(12, 7), 4.0f);   // 5 rows up: truncated
  EXPECT_DOUBLE_EQ(field.MeanDistance({{12, 12}, {15, 12}}), 1.5);
}

}  // namespace
}  // namespace llctrack
