#include "llctrack/track/silhouette_cache.h"

#include <string>

#include "llctrack/util/error.h"

namespace llctrack {

void SilhouetteCache::Add(const cv::Mat& silhouette, std::optional<cv::Rect2d> frame_box_px) {
  if (silhouette.empty() || silhouette.type() != CV_8UC1) {
    throw Error("silhouette cache: a silhouette must be a non-empty 8-bit single-channel image");
  }
  if (frames_.empty()) {
    size_ = silhouette.size();
  } else if (silhouette.size() != size_) {
    throw Error("silhouette cache: silhouette is " + std::to_string(silhouette.cols) + "x" +
                std::to_string(silhouette.rows) + ", the first was " + std::to_string(size_.width) +
                "x" + std::to_string(size_.height));
  }
  const std::size_t pixels = static_cast<std::size_t>(size_.area());
  std::vector<std::uint8_t> bits((pixels + 7) / 8, 0);
  std::size_t i = 0;
  for (int y = 0; y < size_.height; ++y) {
    const uchar* row = silhouette.ptr<uchar>(y);
    for (int x = 0; x < size_.width; ++x, ++i) {
      if (row[x]) bits[i >> 3] |= static_cast<std::uint8_t>(1u << (i & 7));
    }
  }
  frames_.push_back(std::move(bits));
  frame_boxes_.push_back(frame_box_px);
}

const std::optional<cv::Rect2d>& SilhouetteCache::FrameBox(int index) const {
  LLCTRACK_CHECK(index >= 0 && index < size()) << "frame " << index << " of " << size();
  return frame_boxes_[index];
}

cv::Mat SilhouetteCache::Silhouette(int index) const {
  LLCTRACK_CHECK(index >= 0 && index < size()) << "frame " << index << " of " << size();
  const std::vector<std::uint8_t>& bits = frames_[index];
  cv::Mat silhouette(size_, CV_8UC1);
  std::size_t i = 0;
  for (int y = 0; y < size_.height; ++y) {
    uchar* row = silhouette.ptr<uchar>(y);
    for (int x = 0; x < size_.width; ++x, ++i) {
      row[x] = (bits[i >> 3] >> (i & 7)) & 1u ? 255 : 0;
    }
  }
  return silhouette;
}

std::size_t SilhouetteCache::bytes() const {
  std::size_t total = 0;
  for (const std::vector<std::uint8_t>& bits : frames_) total += bits.size();
  return total;
}

}  // namespace llctrack
