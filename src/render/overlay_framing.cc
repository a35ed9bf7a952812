#include "llctrack/render/overlay_framing.h"

#include <algorithm>
#include <cmath>

#include "llctrack/util/check_failure.h"
#include "llctrack/util/error.h"

namespace llctrack {

bool OverlayCropOptions::Check(std::string* error) const {
  const CheckFailure fail(error, "overlay: ");
  if (!(small_fraction >= 0 && small_fraction <= 1))
    return fail("small_fraction must be in [0, 1]");
  if (!(margin >= 1)) return fail("margin must be >= 1");
  if (smoothing_radius_frames < 0) return fail("smoothing_radius_frames must be >= 0");
  return true;
}

std::vector<cv::Rect> OverlayCropWindows(const std::vector<cv::Rect2d>& boxes, cv::Size frame,
                                         const OverlayCropOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw Error(error);
  if (frame.width <= 0 || frame.height <= 0) throw Error("overlay: the frame size is not positive");
  if (boxes.empty()) return {};
  double tallest = 0, widest = 0;
  for (const cv::Rect2d& box : boxes) {
    tallest = std::max(tallest, box.height);
    widest = std::max(widest, box.width);
  }
  if (!(tallest < options.small_fraction * frame.height)) return {};
  const double aspect = static_cast<double>(frame.width) / frame.height;
  const double height = std::min<double>(
      frame.height, std::ceil(options.margin * std::max(tallest, widest / aspect)));
  const int window_h = std::max(1, static_cast<int>(height));
  const int window_w =
      std::min(frame.width, std::max(1, static_cast<int>(std::lround(window_h * aspect))));

  const int n = static_cast<int>(boxes.size());
  const int radius = options.smoothing_radius_frames;
  std::vector<cv::Rect> windows;
  windows.reserve(boxes.size());
  for (int i = 0; i < n; ++i) {
    cv::Point2d centre(0, 0);
    const int from = std::max(0, i - radius), to = std::min(n - 1, i + radius);
    for (int j = from; j <= to; ++j) {
      centre += cv::Point2d(boxes[j].x + 0.5 * boxes[j].width, boxes[j].y + 0.5 * boxes[j].height);
    }
    centre *= 1.0 / (to - from + 1);
    // The window's corner: as little moved from the smoothed one as its box
    // needs, then into the frame.
    const cv::Rect2d& box = boxes[i];
    double x = centre.x - 0.5 * window_w, y = centre.y - 0.5 * window_h;
    x = std::clamp(x, box.x + box.width - window_w, std::max(box.x, box.x + box.width - window_w));
    y = std::clamp(y, box.y + box.height - window_h,
                   std::max(box.y, box.y + box.height - window_h));
    const int left = std::clamp(static_cast<int>(std::floor(x)), 0, frame.width - window_w);
    const int top = std::clamp(static_cast<int>(std::floor(y)), 0, frame.height - window_h);
    windows.emplace_back(left, top, window_w, window_h);
  }
  return windows;
}

cv::Rect2d PersonBoxInImage(const Camera& camera, const MarkerPositions& markers) {
  double x0 = 1e18, y0 = 1e18, x1 = -1e18, y1 = -1e18;
  for (const Eigen::Vector3d& marker : markers) {
    if ((camera.R * marker + camera.t).z() <= 0) continue;
    const Eigen::Vector2d pixel = camera.Project(marker);
    x0 = std::min(x0, pixel.x()), x1 = std::max(x1, pixel.x());
    y0 = std::min(y0, pixel.y()), y1 = std::max(y1, pixel.y());
  }
  if (x1 < x0) return {};
  const double pad = 0.2 * (y1 - y0);
  return {x0 - pad, y0 - pad, x1 - x0 + 2 * pad, y1 - y0 + 2 * pad};
}

std::vector<int> ContactSheetFrames(const std::vector<int>& tracked, int count) {
  if (count <= 0 || tracked.empty()) return {};
  const int n = static_cast<int>(tracked.size());
  if (count >= n) return tracked;
  std::vector<int> frames;
  for (int i = 0; i < count; ++i) {
    frames.push_back(tracked[count == 1 ? 0 : static_cast<size_t>(n - 1) * i / (count - 1)]);
  }
  return frames;
}

}  // namespace llctrack
