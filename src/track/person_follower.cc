#include "llctrack/track/person_follower.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "llctrack/util/check_failure.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

// The world height (mm) of the vertical segment whose image height scales
// the box; any height serves, as only ratios of it are used.
constexpr double kReferenceHeightMm = 1700.0;
// A mean-shift step below this many pixels ends the iterations.
constexpr double kConvergedPx = 0.25;

cv::Point2d BottomCentre(const cv::Rect2d& box) {
  return {box.x + 0.5 * box.width, box.y + box.height};
}

cv::Rect2d Centred(const cv::Point2d& centre, const cv::Size2d& size) {
  return {centre.x - 0.5 * size.width, centre.y - 0.5 * size.height, size.width, size.height};
}

cv::Point2d Centre(const cv::Rect2d& box) {
  return {box.x + 0.5 * box.width, box.y + 0.5 * box.height};
}

// The colour bin (kColourLevels per BGR channel) of a pixel.
int ColourBin(const cv::Vec3b& bgr) {
  constexpr int kShift = 8 - 3;  // 256 / kColourLevels = 2^5
  static_assert(PersonFollower::kColourLevels == 1 << 3);
  return ((bgr[0] >> kShift) * PersonFollower::kColourLevels + (bgr[1] >> kShift)) *
             PersonFollower::kColourLevels +
         (bgr[2] >> kShift);
}

// The pixels (clipped to `window`) whose centres lie inside the ellipse
// inscribed in `box`, by row: calls visit(x, y).
template <typename Visit>
void ForEllipse(const cv::Rect2d& box, const cv::Rect& window, Visit visit) {
  const cv::Rect pixels =
      cv::Rect(cv::Point(static_cast<int>(std::ceil(box.x - 0.5)),
                         static_cast<int>(std::ceil(box.y - 0.5))),
               cv::Point(static_cast<int>(std::ceil(box.x + box.width - 0.5)),
                         static_cast<int>(std::ceil(box.y + box.height - 0.5)))) &
      window;
  const double cx = box.x + 0.5 * box.width, cy = box.y + 0.5 * box.height;
  const double rx = 0.5 * box.width, ry = 0.5 * box.height;
  for (int y = pixels.y; y < pixels.y + pixels.height; ++y) {
    const double dy = (y - cy) / ry;
    for (int x = pixels.x; x < pixels.x + pixels.width; ++x) {
      const double dx = (x - cx) / rx;
      if (dx * dx + dy * dy <= 1) visit(x, y);
    }
  }
}

// Weighted centroid and total weight of `weights` (CV_32F, frame size; 0 off
// the foreground) inside the ellipse inscribed in `box`, within `window`.
double Centroid(const cv::Mat& weights, const cv::Rect2d& box, const cv::Rect& window,
                cv::Point2d* centroid) {
  double sum = 0, sum_x = 0, sum_y = 0;
  ForEllipse(box, window, [&](int x, int y) {
    const float w = weights.at<float>(y, x);
    sum += w;
    sum_x += w * x;
    sum_y += w * y;
  });
  if (sum > 0) *centroid = {sum_x / sum, sum_y / sum};
  return sum;
}

}  // namespace

bool PersonFollowerOptions::Check(std::string* error) const {
  const CheckFailure fail(error, "track: ");
  if (!(search_margin >= 0 && std::isfinite(search_margin))) {
    return fail("person follower search_margin must be >= 0 (got ", search_margin, ")");
  }
  if (!(max_shift > 0 && std::isfinite(max_shift))) {
    return fail("person follower max_shift must be > 0 (got ", max_shift, ")");
  }
  if (iterations < 1) return fail("person follower iterations must be >= 1 (got ", iterations, ")");
  if (!(velocity_gain > 0 && velocity_gain <= 1)) {
    return fail("person follower velocity_gain must be in (0, 1] (got ", velocity_gain, ")");
  }
  if (!(min_fill > 0 && min_fill < 1)) {
    return fail("person follower min_fill must be in (0, 1) (got ", min_fill, ")");
  }
  if (!(others_memory >= 0 && others_memory < 1)) {
    return fail("person follower others_memory must be in [0, 1) (got ", others_memory, ")");
  }
  if (!(min_purity_ratio >= 0 && min_purity_ratio < 1)) {
    return fail("person follower min_purity_ratio must be in [0, 1) (got ", min_purity_ratio, ")");
  }
  if (max_coast_frames < 0) {
    return fail("person follower max_coast_frames must be >= 0 (got ", max_coast_frames, ")");
  }
  return true;
}

PersonFollower::PersonFollower(const PersonFollowerOptions& options, const cv::Rect2d& start_box,
                               const Camera& camera, std::optional<double> ground_y_mm,
                               const cv::Mat& first_frame_bgr, const cv::Mat& first_foreground)
    : options_(options), camera_(camera), ground_y_mm_(ground_y_mm), box_(start_box) {
  std::string error;
  if (!options.Check(&error)) throw Error(error);
  if (!(start_box.width > 0 && start_box.height > 0)) {
    throw Error("track: the person's start box must have a positive width and height");
  }
  start_size_ = start_box.size();
  if (!first_frame_bgr.empty() && !first_foreground.empty()) {
    LLCTRACK_CHECK(first_frame_bgr.type() == CV_8UC3 && first_foreground.type() == CV_8UC1 &&
                   first_frame_bgr.size() == first_foreground.size());
    const cv::Rect image(cv::Point(0, 0), first_foreground.size());
    double sum = 0, sum_x = 0, sum_y = 0;
    ForEllipse(start_box, image, [&](int x, int y) {
      if (first_foreground.at<uchar>(y, x) == 0) return;
      person_colours_[ColourBin(first_frame_bgr.at<cv::Vec3b>(y, x))] += 1;
      sum += 1;
      sum_x += x;
      sum_y += y;
    });
    if (sum > 0) {
      const cv::Point2d offset = cv::Point2d(sum_x / sum, sum_y / sum) - Centre(start_box);
      centroid_offset_ = {offset.x / start_box.width, offset.y / start_box.height};
      for (double& p : person_colours_) p /= sum;
      has_colours_ = true;
    }
  }
  start_reference_px_ = ReferenceHeightAt(BottomCentre(start_box));
}

std::optional<double> PersonFollower::ReferenceHeightAt(const cv::Point2d& foot) const {
  if (!ground_y_mm_) return std::nullopt;
  const std::optional<Eigen::Vector3d> ground = PlanePointAtPixel(
      camera_, Eigen::Vector4d(0, 1, 0, -*ground_y_mm_), Eigen::Vector2d(foot.x, foot.y));
  if (!ground) return std::nullopt;
  const Eigen::Vector3d top = *ground + Eigen::Vector3d(0, kReferenceHeightMm, 0);
  if ((camera_.CamFromWorld() * top).z() <= 0) return std::nullopt;
  const double height_px = (camera_.Project(*ground) - camera_.Project(top)).norm();
  if (!(height_px > 0) || !std::isfinite(height_px)) return std::nullopt;
  return height_px;
}

cv::Rect2d PersonFollower::BoxAt(const cv::Point2d& foot) const {
  double scale = 1.0;
  if (start_reference_px_) {
    if (const std::optional<double> here = ReferenceHeightAt(foot)) {
      scale = *here / *start_reference_px_;
    }
  }
  const cv::Size2d size(start_size_.width * scale, start_size_.height * scale);
  return {foot.x - 0.5 * size.width, foot.y - size.height, size.width, size.height};
}

cv::Rect2d PersonFollower::Kernel(const cv::Rect2d& box) const {
  return {box.x + centroid_offset_.x * box.width, box.y + centroid_offset_.y * box.height,
          box.width, box.height};
}

cv::Rect2d PersonFollower::Predicted() const { return BoxAt(BottomCentre(box_) + velocity_); }

cv::Rect PersonFollower::SearchWindow(cv::Size image) const {
  const cv::Rect2d predicted = Predicted();
  const double grow = options_.search_margin * predicted.height;
  return cv::Rect(cv::Point(static_cast<int>(std::floor(predicted.x - grow)),
                            static_cast<int>(std::floor(predicted.y - grow))),
                  cv::Point(static_cast<int>(std::ceil(predicted.x + predicted.width + grow)),
                            static_cast<int>(std::ceil(predicted.y + predicted.height + grow)))) &
         cv::Rect(cv::Point(0, 0), image);
}

cv::Mat PersonFollower::Weights(const cv::Mat& frame_bgr, const cv::Mat& foreground,
                                const cv::Rect& window, const cv::Rect2d& predicted) {
  cv::Mat weights = cv::Mat::zeros(foreground.size(), CV_32F);
  if (!options_.colour_model || !has_colours_) {
    weights(window).setTo(1.0f, foreground(window));
    return weights;
  }
  // The others' colours: the window's foreground outside the predicted ellipse.
  std::array<double, kColourBins> others{};
  cv::Mat inside = cv::Mat::zeros(foreground.size(), CV_8UC1);
  ForEllipse(Kernel(predicted), window, [&](int x, int y) { inside.at<uchar>(y, x) = 1; });
  double count = 0;
  for (int y = window.y; y < window.y + window.height; ++y) {
    for (int x = window.x; x < window.x + window.width; ++x) {
      if (foreground.at<uchar>(y, x) == 0 || inside.at<uchar>(y, x)) continue;
      others[ColourBin(frame_bgr.at<cv::Vec3b>(y, x))] += 1;
      count += 1;
    }
  }
  if (count > 0) {
    // The others' histogram remembers the people seen around the person
    // before (a person crossing in front hides inside the prediction).
    const double keep = others_seen_ ? options_.others_memory : 0.0;
    for (int bin = 0; bin < kColourBins; ++bin) {
      others_colours_[bin] = keep * others_colours_[bin] + (1 - keep) * others[bin] / count;
    }
    others_seen_ = true;
  }
  constexpr double kFloor = 1.0 / kColourBins;
  for (int y = window.y; y < window.y + window.height; ++y) {
    for (int x = window.x; x < window.x + window.width; ++x) {
      if (foreground.at<uchar>(y, x) == 0) continue;
      const int bin = ColourBin(frame_bgr.at<cv::Vec3b>(y, x));
      const double person = person_colours_[bin] + kFloor;
      weights.at<float>(y, x) =
          static_cast<float>(person / (person + others_colours_[bin] + kFloor));
    }
  }
  return weights;
}

bool PersonFollower::Update(const cv::Mat& frame_bgr, const cv::Mat& foreground) {
  LLCTRACK_CHECK(foreground.type() == CV_8UC1 && frame_bgr.type() == CV_8UC3 &&
                 frame_bgr.size() == foreground.size());
  const cv::Rect window = SearchWindow(foreground.size());
  const cv::Rect2d predicted = Predicted();
  const cv::Mat weights = Weights(frame_bgr, foreground, window, predicted);
  cv::Rect2d box = predicted;
  double count = 0;
  for (int i = 0; i < options_.iterations && window.area() > 0; ++i) {
    cv::Point2d centroid;
    count = Centroid(weights, Kernel(box), window, &centroid);
    if (count == 0) break;
    // The box's size follows its bottom centre; max_shift bounds its centre.
    cv::Point2d centre(centroid.x - centroid_offset_.x * box.width,
                       centroid.y - centroid_offset_.y * box.height);
    const cv::Point2d shift = centre - Centre(predicted);
    const double limit = options_.max_shift * predicted.height * (1 + coasted_);
    if (cv::norm(shift) > limit) centre = Centre(predicted) + shift * (limit / cv::norm(shift));
    const cv::Rect2d moved = Centred(centre, box.size());
    const cv::Rect2d next = BoxAt(BottomCentre(moved));
    const double step = cv::norm(Centre(next) - Centre(box));
    box = next;
    if (step < kConvergedPx) break;
  }
  cv::Point2d unused;
  count = window.area() > 0 ? Centroid(weights, Kernel(box), window, &unused) : 0;
  // The ellipse covers pi / 4 of the box.
  fill_ = box.area() > 0 ? std::min(1.0, count / (0.25 * M_PI * box.area())) : 0.0;
  double pixels = 0;
  ForEllipse(Kernel(box), window, [&](int x, int y) { pixels += foreground.at<uchar>(y, x) != 0; });
  purity_ = pixels > 0 ? std::min(1.0, count / pixels) : 0.0;
  bool found = fill_ >= options_.min_fill;
  if (found && usual_purity_ && purity_ < options_.min_purity_ratio * *usual_purity_) {
    found = false;
  }
  if (found) {
    usual_purity_ =
        usual_purity_ ? kPurityMemory * *usual_purity_ + (1 - kPurityMemory) * purity_ : purity_;
    const cv::Point2d step = BottomCentre(box) - BottomCentre(box_);
    velocity_ = options_.velocity_gain * step + (1 - options_.velocity_gain) * velocity_;
    box_ = box;
    coasted_ = 0;
  } else {
    box_ = predicted;
    if (++coasted_ > options_.max_coast_frames) velocity_ = cv::Point2d(0, 0);
  }
  return found;
}

}  // namespace llctrack
