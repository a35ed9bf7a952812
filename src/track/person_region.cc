#include "llctrack/track/person_region.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "llctrack/likelihood/cylinder_outline.h"
#include "llctrack/util/check_failure.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

// Points on each cap circle of a filled outline (cylinder_outline.h).
constexpr int kCapCircleSamples = 24;

}  // namespace

bool PersonRegionOptions::Check(std::string* error) const {
  const CheckFailure fail(error, "track: ");
  if (!(start_margin >= 0 && std::isfinite(start_margin))) {
    return fail("person region start_margin must be >= 0 (got ", start_margin, ")");
  }
  if (!(margin >= 0 && std::isfinite(margin))) {
    return fail("person region margin must be >= 0 (got ", margin, ")");
  }
  if (!(min_present_fraction >= 0 && min_present_fraction < 1)) {
    return fail("person region min_present_fraction must be in [0, 1) (got ", min_present_fraction,
                ")");
  }
  return true;
}

cv::Rect2d BoxInCamera(const cv::Rect2d& box_px, const Camera& from, const Camera& to) {
  // Same pose: an ideal pixel of `from` maps to `to` by to.K from.K^-1.
  const Eigen::Matrix3d to_from = to.K * from.K.inverse();
  auto map = [&](double x, double y) {
    const Eigen::Vector2d ideal = from.Undistort(Eigen::Vector2d(x, y));
    const Eigen::Vector3d q = to_from * Eigen::Vector3d(ideal.x(), ideal.y(), 1.0);
    return Eigen::Vector2d(q.x() / q.z(), q.y() / q.z());
  };
  const double cx = box_px.x + 0.5 * box_px.width, cy = box_px.y + 0.5 * box_px.height;
  const Eigen::Vector2d left = map(box_px.x, cy), right = map(box_px.x + box_px.width, cy);
  const Eigen::Vector2d top = map(cx, box_px.y), bottom = map(cx, box_px.y + box_px.height);
  return cv::Rect2d(left.x(), top.y(), right.x() - left.x(), bottom.y() - top.y());
}

cv::Rect GrowRegion(const cv::Rect2d& box, double margin, cv::Size image) {
  const double grow = margin * box.height;
  const int x0 = static_cast<int>(std::floor(box.x - grow));
  const int y0 = static_cast<int>(std::floor(box.y - grow));
  const int x1 = static_cast<int>(std::ceil(box.x + box.width + grow));
  const int y1 = static_cast<int>(std::ceil(box.y + box.height + grow));
  return cv::Rect(cv::Point(x0, y0), cv::Point(x1, y1)) & cv::Rect(cv::Point(0, 0), image);
}

PersonView RestrictToRegion(const cv::Mat& silhouette, const cv::Rect& region,
                            double min_present_fraction) {
  PersonView view;
  view.silhouette = cv::Mat::zeros(silhouette.size(), CV_8UC1);
  const cv::Rect inside = region & cv::Rect(cv::Point(0, 0), silhouette.size());
  if (inside.area() == 0) return view;
  const int foreground = cv::countNonZero(silhouette(inside));
  view.present = foreground > 0 && foreground >= min_present_fraction * inside.area();
  if (view.present) silhouette(inside).copyTo(view.silhouette(inside));
  return view;
}

cv::Mat BodySilhouette(const BodyGeometry& body, const Camera& camera, int width, int height) {
  const Camera scaled = ScaleCamera(camera, width, height);
  cv::Mat mask = cv::Mat::zeros(height, width, CV_8UC1);
  for (const TaperedCylinder& part : body.parts) {
    const CylinderOutline outline = ProjectCylinderOutline(part, scaled, kCapCircleSamples);
    const std::vector<Eigen::Vector2d>& polygon = outline.polygon_px;
    if (!outline.in_front || polygon.size() < 3) continue;
    const int x0 = std::max(0, static_cast<int>(std::ceil(outline.min_px.x())));
    const int y0 = std::max(0, static_cast<int>(std::ceil(outline.min_px.y())));
    const int x1 = std::min(width - 1, static_cast<int>(std::floor(outline.max_px.x())));
    const int y1 = std::min(height - 1, static_cast<int>(std::floor(outline.max_px.y())));
    for (int y = y0; y <= y1; ++y) {
      uchar* row = mask.ptr<uchar>(y);
      for (int x = x0; x <= x1; ++x) {
        // Inside a polygon of positive signed area (x right, y down): left
        // of no edge, i.e. every edge's cross product with the point >= 0.
        bool inside = true;
        for (size_t i = 0; i < polygon.size() && inside; ++i) {
          const Eigen::Vector2d& a = polygon[i];
          const Eigen::Vector2d& b = polygon[(i + 1) % polygon.size()];
          inside = (b.x() - a.x()) * (y - a.y()) - (b.y() - a.y()) * (x - a.x()) >= 0;
        }
        if (inside) row[x] = 255;
      }
    }
  }
  return mask;
}

std::optional<double> SilhouetteIou(const cv::Mat& a, const cv::Mat& b) {
  LLCTRACK_CHECK(a.type() == CV_8UC1 && b.type() == CV_8UC1 && a.size() == b.size());
  cv::Mat both, either;
  cv::bitwise_and(a != 0, b != 0, both);
  cv::bitwise_or(a != 0, b != 0, either);
  const int union_px = cv::countNonZero(either);
  if (union_px == 0) return std::nullopt;
  return static_cast<double>(cv::countNonZero(both)) / union_px;
}

}  // namespace llctrack
