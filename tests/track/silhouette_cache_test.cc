#include "llctrack/track/silhouette_cache.h"

#include <gtest/gtest.h>

#include <random>

#include "llctrack/util/error.h"

namespace llctrack {
namespace {

// A mask of 0 and assorted non-zero values, pixel count not a multiple of 8.
cv::Mat RandomMask(cv::Size size, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> value(0, 3);
  cv::Mat mask(size, CV_8UC1);
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      const int v = value(rng);
      mask.at<uchar>(y, x) = v == 0 ? 0 : (v == 1 ? 1 : (v == 2 ? 128 : 255));
    }
  }
  return mask;
}

TEST(SilhouetteCache, GivesBackEachFrameAsZeroOr255) {
  const cv::Size size(13, 7);  // 91 pixels: the last byte is partly used
  SilhouetteCache cache;
  std::vector<cv::Mat> masks;
  for (int f = 0; f < 5; ++f) {
    masks.push_back(RandomMask(size, f));
    cache.Add(masks.back());
  }
  // A view into a larger image (rows not contiguous) is read row by row.
  const cv::Mat big = RandomMask(cv::Size(40, 20), 9);
  masks.push_back(big(cv::Rect(3, 2, size.width, size.height)));
  cache.Add(masks.back());
  ASSERT_EQ(cache.size(), 6);
  EXPECT_EQ(cache.bytes(), 6u * 12u);
  for (int f = 0; f < cache.size(); ++f) {
    const cv::Mat out = cache.Silhouette(f);
    ASSERT_EQ(out.size(), size);
    ASSERT_EQ(out.type(), CV_8UC1);
    for (int y = 0; y < size.height; ++y) {
      for (int x = 0; x < size.width; ++x) {
        EXPECT_EQ(out.at<uchar>(y, x), masks[f].at<uchar>(y, x) ? 255 : 0) << f << " " << x;
      }
    }
  }
}

TEST(SilhouetteCache, RefusesAnotherSizeOrType) {
  SilhouetteCache cache;
  EXPECT_THROW(cache.Add(cv::Mat()), Error);
  EXPECT_THROW(cache.Add(cv::Mat(4, 4, CV_32F, cv::Scalar(0))), Error);
  cache.Add(cv::Mat(4, 6, CV_8UC1, cv::Scalar(255)));
  EXPECT_THROW(cache.Add(cv::Mat(6, 4, CV_8UC1, cv::Scalar(255))), Error);
  EXPECT_EQ(cache.size(), 1);
  EXPECT_EQ(cv::countNonZero(cache.Silhouette(0)), 24);
}

TEST(SilhouetteCache, KeepsEachFramesFrameBox) {
  SilhouetteCache cache;
  cache.Add(cv::Mat(4, 6, CV_8UC1, cv::Scalar(255)));
  cache.Add(cv::Mat(4, 6, CV_8UC1, cv::Scalar(255)), cv::Rect2d(0.25, 0.5, 5.5, 3.25));
  EXPECT_FALSE(cache.FrameBox(0).has_value());
  ASSERT_TRUE(cache.FrameBox(1).has_value());
  EXPECT_EQ(*cache.FrameBox(1), cv::Rect2d(0.25, 0.5, 5.5, 3.25));
}

}  // namespace
}  // namespace llctrack
