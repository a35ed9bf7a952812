#include "llctrack/track/auto_camera.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "llctrack/util/check_failure.h"
#include "llctrack/util/error.h"
#include "llctrack/util/video_io.h"

namespace llctrack {
namespace {

constexpr double kPi = 3.14159265358979323846;
double Radians(double degrees) { return degrees * kPi / 180.0; }

double FocalPx(int width, double horizontal_fov_deg) {
  return 0.5 * width / std::tan(0.5 * Radians(horizontal_fov_deg));
}

// The rows of a pinhole with focal f and principal row cy, tilted down by
// `tilt` radians at `height_mm` above the ground.
struct RowModel {
  double focal_px, cy, tilt, height_mm;

  // The crown row of a person of person_height_mm whose lowest sole is
  // seen at `bottom_px`; absent when that row's ray misses the ground in
  // front of the camera or the crown is behind it.
  std::optional<double> CrownRow(double bottom_px, double person_height_mm) const {
    const double s = (bottom_px - cy) / focal_px;
    const double c = std::cos(tilt), sn = std::sin(tilt);
    const double down = sn + s * c;  // the ray's downward component per unit of its depth
    if (!(down > 1e-9)) return std::nullopt;
    const double t = height_mm / down;
    const double forward = t * (c - s * sn);
    if (!(forward > 0)) return std::nullopt;
    const double up = person_height_mm - height_mm;  // the crown relative to the centre
    const double z_cam = -up * sn + forward * c;
    if (!(z_cam > 1e-6)) return std::nullopt;
    const double y_cam = -up * c - forward * sn;
    return cy + focal_px * y_cam / z_cam;
  }
};

double Huber(double r, double k) {
  const double a = std::abs(r);
  return a <= k ? r * r : 2 * k * a - k * k;
}

// The data term at (tilt, height); a frame its model cannot place costs as
// a residual of 10 x huber_k.
double DataCost(const std::vector<SilhouetteExtent>& extents, const RowModel& model,
                const AutoCameraOptions& options) {
  const double miss = Huber(10 * options.huber_k, options.huber_k);
  double cost = 0;
  for (const SilhouetteExtent& extent : extents) {
    const std::optional<double> crown = model.CrownRow(extent.bottom_px, options.person_height_mm);
    cost += crown ? Huber((*crown - extent.top_px) / options.pixel_sd_px, options.huber_k) : miss;
  }
  return cost;
}

// The camera height minimising the data term at `tilt`: a log-spaced scan,
// then golden-section search around its best.
double BestHeight(const std::vector<SilhouetteExtent>& extents, RowModel model,
                  const AutoCameraOptions& options, double* cost) {
  auto at = [&](double log_height) {
    model.height_mm = std::exp(log_height);
    return DataCost(extents, model, options);
  };
  const double lo = std::log(options.min_height_mm), hi = std::log(options.max_height_mm);
  constexpr int kScan = 64;
  int best = 0;
  double best_cost = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= kScan; ++i) {
    const double c = at(lo + (hi - lo) * i / kScan);
    if (c < best_cost) best_cost = c, best = i;
  }
  double a = lo + (hi - lo) * std::max(0, best - 1) / kScan;
  double b = lo + (hi - lo) * std::min(kScan, best + 1) / kScan;
  const double ratio = 0.5 * (std::sqrt(5.0) - 1);
  double x1 = b - ratio * (b - a), x2 = a + ratio * (b - a);
  double f1 = at(x1), f2 = at(x2);
  for (int i = 0; i < 40; ++i) {
    if (f1 < f2) {
      b = x2, x2 = x1, f2 = f1, x1 = b - ratio * (b - a), f1 = at(x1);
    } else {
      a = x1, x1 = x2, f1 = f2, x2 = a + ratio * (b - a), f2 = at(x2);
    }
  }
  const double x = f1 < f2 ? x1 : x2;
  *cost = std::min({f1, f2, best_cost});
  return *cost == best_cost ? std::exp(lo + (hi - lo) * best / kScan) : std::exp(x);
}

}  // namespace

bool AutoCameraOptions::Check(std::string* error) const {
  const CheckFailure fail(error, "camera auto: ");
  if (!(horizontal_fov_deg >= 10 && horizontal_fov_deg <= 150)) {
    return fail("the field of view must be in [10, 150] degrees (got ", horizontal_fov_deg, ")");
  }
  if (!(person_height_mm >= 500 && person_height_mm <= 2500)) {
    return fail("the person height must be in [500, 2500] mm (got ", person_height_mm, ")");
  }
  if (!(min_tilt_deg >= -45 && max_tilt_deg <= 80 && min_tilt_deg < max_tilt_deg)) {
    return fail("the tilt range must lie within [-45, 80] degrees, min below max");
  }
  if (!(tilt_step_deg > 0 && tilt_step_deg <= max_tilt_deg - min_tilt_deg)) {
    return fail("tilt_step_deg must be in (0, max_tilt_deg - min_tilt_deg]");
  }
  if (!(min_height_mm > 0 && max_height_mm <= 1e5 && min_height_mm < max_height_mm)) {
    return fail("the height range must lie within (0, 1e5] mm, min below max");
  }
  if (!(pixel_sd_px > 0 && huber_k > 0 && tilt_prior_sd_deg > 0)) {
    return fail("pixel_sd_px, huber_k and tilt_prior_sd_deg must be > 0");
  }
  if (border_margin_px < 0) return fail("border_margin_px must be >= 0");
  if (!(min_area_fraction > 0 && min_area_fraction < 1)) {
    return fail("min_area_fraction must be in (0, 1)");
  }
  if (max_frames < 1 || min_frames < 1) return fail("max_frames and min_frames must be >= 1");
  return true;
}

std::optional<SilhouetteExtent> WholeSilhouetteExtent(const cv::Mat& mask,
                                                      const AutoCameraOptions& options) {
  if (mask.empty() || mask.type() != CV_8UC1) return std::nullopt;
  const int area = cv::countNonZero(mask);
  if (area == 0 || area < options.min_area_fraction * mask.total()) return std::nullopt;
  const cv::Rect box = cv::boundingRect(mask);
  const int m = options.border_margin_px;
  if (box.x < m || box.y < m || box.x + box.width > mask.cols - m ||
      box.y + box.height > mask.rows - m) {
    return std::nullopt;
  }
  const cv::Moments moments = cv::moments(mask, /*binaryImage=*/true);
  SilhouetteExtent extent;
  extent.top_px = box.y - 0.5;
  extent.bottom_px = box.y + box.height - 0.5;
  extent.center_x_px = moments.m10 / moments.m00;
  return extent;
}

Camera AutoCamera(int width, int height, double horizontal_fov_deg, double height_mm,
                  double tilt_deg) {
  const double tilt = Radians(tilt_deg);
  const Eigen::Vector3d center(0, height_mm, 0);
  const Eigen::Vector3d target =
      center + 1000.0 * Eigen::Vector3d(0, -std::sin(tilt), std::cos(tilt));
  Camera camera = LookAtCamera(center, target, width, height, horizontal_fov_deg);
  camera.name = "auto";
  camera.ground_plane = Eigen::Vector4d(0, 1, 0, 0);
  return camera;
}

nlohmann::json AutoCameraEstimate::ToJson() const {
  return {{"source", "auto"},
          {"height_mm", height_mm},
          {"tilt_deg", tilt_deg},
          {"horizontal_fov_deg", horizontal_fov_deg},
          {"person_height_mm", person_height_mm},
          {"frames_read", frames_read},
          {"frames_used", frames_used},
          {"rms_px", rms_px}};
}

AutoCameraEstimate EstimateAutoCamera(const std::vector<SilhouetteExtent>& extents, int width,
                                      int height, const AutoCameraOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw Error(error);
  if (width <= 0 || height <= 0) throw Error("camera auto: the image size is not positive");
  if (static_cast<int>(extents.size()) < options.min_frames) {
    throw Error("camera auto: no frame shows the whole person (" + std::to_string(extents.size()) +
                " whole silhouettes, " + std::to_string(options.min_frames) +
                " needed; a silhouette touching the image border is cut off)");
  }
  // As LookAtCamera places the principal point.
  RowModel model{FocalPx(width, options.horizontal_fov_deg), 0.5 * (height - 1), 0, 0};
  double best_cost = std::numeric_limits<double>::infinity();
  AutoCameraEstimate estimate;
  const int steps = static_cast<int>(
      std::floor((options.max_tilt_deg - options.min_tilt_deg) / options.tilt_step_deg + 1e-9));
  for (int i = 0; i <= steps; ++i) {
    const double tilt_deg = options.min_tilt_deg + i * options.tilt_step_deg;
    model.tilt = Radians(tilt_deg);
    double data = 0;
    const double height_mm = BestHeight(extents, model, options, &data);
    const double prior = tilt_deg / options.tilt_prior_sd_deg;
    if (data + prior * prior < best_cost) {
      best_cost = data + prior * prior;
      estimate.tilt_deg = tilt_deg;
      estimate.height_mm = height_mm;
    }
  }
  model.tilt = Radians(estimate.tilt_deg);
  model.height_mm = estimate.height_mm;
  double squares = 0;
  int placed = 0;
  for (const SilhouetteExtent& extent : extents) {
    if (const auto crown = model.CrownRow(extent.bottom_px, options.person_height_mm)) {
      squares += (*crown - extent.top_px) * (*crown - extent.top_px);
      ++placed;
    }
  }
  if (placed == 0) {
    throw Error(
        "camera auto: no camera height and tilt place the person's silhouettes on a "
        "flat ground");
  }
  estimate.rms_px = std::sqrt(squares / placed);
  estimate.horizontal_fov_deg = options.horizontal_fov_deg;
  estimate.person_height_mm = options.person_height_mm;
  estimate.frames_used = static_cast<int>(extents.size());
  estimate.frames_read = estimate.frames_used;
  estimate.camera =
      AutoCamera(width, height, options.horizontal_fov_deg, estimate.height_mm, estimate.tilt_deg);
  return estimate;
}

AutoCameraEstimate EstimateAutoCameraFromVideo(const std::string& video_path,
                                               SilhouetteExtractor* extractor, int frame_limit,
                                               const AutoCameraOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw Error(error);
  VideoReader video(video_path);
  int count = video.declared_frames();
  if (frame_limit > 0 && (count <= 0 || frame_limit < count)) count = frame_limit;
  const int stride =
      count > options.max_frames
          ? static_cast<int>(std::ceil(static_cast<double>(count) / options.max_frames))
          : 1;
  std::vector<SilhouetteExtent> extents;
  cv::Mat frame;
  cv::Size size;
  int read = 0;
  for (int f = 0; (frame_limit == 0 || f < frame_limit) && video.Read(&frame); ++f) {
    size = frame.size();
    if (f % stride != 0) continue;
    ++read;
    if (auto extent = WholeSilhouetteExtent(extractor->Extract(frame), options)) {
      extents.push_back(*extent);
    }
  }
  if (size.width == 0) ThrowFileError(video_path, "the video has no frames");
  AutoCameraEstimate estimate;
  try {
    estimate = EstimateAutoCamera(extents, size.width, size.height, options);
  } catch (const Error& e) {
    ThrowFileError(video_path, e.what());
  }
  estimate.frames_read = read;
  return estimate;
}

}  // namespace llctrack
