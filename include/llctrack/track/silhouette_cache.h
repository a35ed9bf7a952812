// The likelihood-resolution silhouettes of a video's tracked frames, kept by
// TrackVideo's first pass so that the heading-guided passes after it observe
// the same frames without decoding the video or subtracting its background
// again: the observation of a kept silhouette (ObservationFromSilhouette) is
// the one the first pass scored, bit for bit. One bit per pixel: a frame
// takes width x height / 8 bytes, rounded up.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

namespace llctrack {

class SilhouetteCache {
 public:
  // Appends the next frame's silhouette: CV_8UC1, 0 = background, anything
  // else = person, the size of the first one added. Throws llctrack::Error
  // otherwise.
  // `frame_box_px`: the frame's Observation::frame_box_px, kept with it.
  void Add(const cv::Mat& silhouette, std::optional<cv::Rect2d> frame_box_px = std::nullopt);

  int size() const { return static_cast<int>(frames_.size()); }
  // Frame `index`'s silhouette (0 <= index < size()), CV_8UC1 0/255, a new
  // image.
  cv::Mat Silhouette(int index) const;
  // Frame `index`'s frame box as added (0 <= index < size()).
  const std::optional<cv::Rect2d>& FrameBox(int index) const;
  // Bytes held by the frames' bits.
  std::size_t bytes() const;

 private:
  cv::Size size_;
  std::vector<std::vector<std::uint8_t>> frames_;  // row-major bits, lowest bit first
  std::vector<std::optional<cv::Rect2d>> frame_boxes_;
};

}  // namespace llctrack
