#include "llctrack/likelihood/observation.h"

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

#include "llctrack/likelihood/distance_transform.h"
#include "llctrack/util/check_failure.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

constexpr int kMaxLikelihoodSide = 4096;

// The silhouette as the undistorted pinhole camera would see it (the
// renderer draws no lens distortion), at the frame's size.
cv::Mat UndistortedSilhouette(const cv::Mat& binary, const Camera& camera) {
  if (!camera.HasDistortion()) return binary;
  cv::Mat K, distortion;
  cv::eigen2cv(camera.K, K);
  cv::eigen2cv(camera.distortion, distortion);
  cv::Mat map_x, map_y, resampled;
  cv::initUndistortRectifyMap(K, distortion.t(), cv::Mat(), K, binary.size(), CV_32FC1, map_x,
                              map_y);
  cv::remap(binary, resampled, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT, 0);
  return resampled >= 128;
}

// Area-averaged down to `size`: a likelihood pixel is the person when more
// than half of it is covered, and a pixel covered exactly half (an edge
// through its middle, common at 2 x 2) on alternate pixels of a
// checkerboard. Counting every half-covered pixel in grew the outline by an
// eighth of a pixel per edge, and the true pose's depth minimum came out
// 10-25 mm nearer than the truth (docs/decisions/likelihood_half_covered_pixels.md).
cv::Mat DownsampledSilhouette(const cv::Mat& frame_silhouette, const Camera& camera,
                              cv::Size size) {
  const cv::Mat binary = UndistortedSilhouette(frame_silhouette != 0, camera);  // 0/255
  if (binary.size() == size) return binary;
  cv::Mat covered;
  binary.convertTo(covered, CV_32F, 1.0 / 255.0);
  cv::Mat coverage;
  cv::resize(covered, coverage, size, 0, 0, cv::INTER_AREA);
  constexpr float kTie = 1e-4f;  // float rounding of the area average
  cv::Mat silhouette(size, CV_8UC1);
  for (int y = 0; y < size.height; ++y) {
    const float* c = coverage.ptr<float>(y);
    uchar* out = silhouette.ptr<uchar>(y);
    for (int x = 0; x < size.width; ++x) {
      const bool half = std::abs(c[x] - 0.5f) <= kTie;
      out[x] = (half ? (x + y) % 2 == 0 : c[x] > 0.5f) ? 255 : 0;
    }
  }
  return silhouette;
}

// Throws llctrack::Error unless `frame_silhouette` is a frame of
// `frame_camera` that `options` can observe (LikelihoodSilhouette).
void CheckFrameSilhouette(const cv::Mat& frame_silhouette, const Camera& frame_camera,
                          const ObservationOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw Error("observation: " + error);
  if (frame_silhouette.empty() || frame_silhouette.type() != CV_8UC1) {
    throw Error("observation: the silhouette must be a non-empty 8-bit single-channel image");
  }
  if (frame_silhouette.cols != frame_camera.width || frame_silhouette.rows != frame_camera.height) {
    throw Error("observation: silhouette is " + std::to_string(frame_silhouette.cols) + "x" +
                std::to_string(frame_silhouette.rows) + " but camera '" + frame_camera.name +
                "' is " + std::to_string(frame_camera.width) + "x" +
                std::to_string(frame_camera.height));
  }
  const double frame_aspect = double(frame_camera.width) / frame_camera.height;
  const double likelihood_aspect = double(options.width) / options.height;
  if (std::abs(frame_aspect / likelihood_aspect - 1.0) > 0.01) {
    throw Error("observation: likelihood resolution " + std::to_string(options.width) + "x" +
                std::to_string(options.height) + " does not have the frame's aspect ratio (" +
                std::to_string(frame_camera.width) + "x" + std::to_string(frame_camera.height) +
                ")");
  }
}

}  // namespace

bool ObservationOptions::Check(std::string* error) const {
  const CheckFailure fail(error);
  if (width < 8 || height < 8 || width > kMaxLikelihoodSide || height > kMaxLikelihoodSide)
    return fail("likelihood resolution ", width, "x", height, " outside 8x8 .. 4096x4096");
  if (truncation_px < 1 || truncation_px > std::max(width, height))
    return fail("truncation_px must be in [1, max(width, height)]");
  return true;
}

int Observation::SilhouetteAreaIn(cv::Rect rect) const {
  rect &= cv::Rect(0, 0, width(), height());
  if (rect.empty()) return 0;
  const cv::Mat& s = silhouette_integral;
  return s.at<int>(rect.y + rect.height, rect.x + rect.width) -
         s.at<int>(rect.y, rect.x + rect.width) - s.at<int>(rect.y + rect.height, rect.x) +
         s.at<int>(rect.y, rect.x);
}

cv::Mat SilhouetteEdges(const cv::Mat& mask) {
  LLCTRACK_CHECK(mask.type() == CV_8UC1);
  cv::Mat edges(mask.size(), CV_8UC1, cv::Scalar(0));
  const int rows = mask.rows;
  const int cols = mask.cols;
  for (int y = 0; y < rows; ++y) {
    const uchar* row = mask.ptr<uchar>(y);
    // Outside the image counts as "same as the pixel": reuse the row itself.
    const uchar* up = y > 0 ? mask.ptr<uchar>(y - 1) : row;
    const uchar* down = y + 1 < rows ? mask.ptr<uchar>(y + 1) : row;
    uchar* out = edges.ptr<uchar>(y);
    for (int x = 0; x < cols; ++x) {
      if (!row[x]) continue;
      const bool left = x > 0 ? row[x - 1] != 0 : true;
      const bool right = x + 1 < cols ? row[x + 1] != 0 : true;
      out[x] = (left && right && up[x] && down[x]) ? 0 : 255;
    }
  }
  return edges;
}

cv::Mat LikelihoodSilhouette(const cv::Mat& frame_silhouette, const Camera& frame_camera,
                             const ObservationOptions& options) {
  CheckFrameSilhouette(frame_silhouette, frame_camera, options);
  return DownsampledSilhouette(frame_silhouette, frame_camera,
                               cv::Size(options.width, options.height));
}

std::optional<cv::Rect2d> FrameSilhouetteBox(const cv::Mat& frame_silhouette,
                                             const Camera& frame_camera,
                                             const ObservationOptions& options) {
  CheckFrameSilhouette(frame_silhouette, frame_camera, options);
  const cv::Mat binary = UndistortedSilhouette(frame_silhouette != 0, frame_camera);
  const cv::Rect rect = cv::boundingRect(binary);
  if (rect.empty()) return std::nullopt;
  // Pixel edges map onto pixel edges: frame index space times the size ratio.
  const double sx = static_cast<double>(options.width) / frame_camera.width;
  const double sy = static_cast<double>(options.height) / frame_camera.height;
  return cv::Rect2d(rect.x * sx, rect.y * sy, rect.width * sx, rect.height * sy);
}

Observation ObservationFromSilhouette(const cv::Mat& silhouette, const Camera& frame_camera,
                                      const ObservationOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw Error("observation: " + error);
  if (silhouette.type() != CV_8UC1 || silhouette.cols != options.width ||
      silhouette.rows != options.height) {
    throw Error("observation: a likelihood silhouette must be 8-bit single-channel, " +
                std::to_string(options.width) + "x" + std::to_string(options.height));
  }
  Observation observation;
  observation.camera = ScaleCamera(frame_camera, options.width, options.height);
  observation.camera.distortion.setZero();  // the silhouette is undistorted
  observation.truncation_px = options.truncation_px;
  observation.silhouette = silhouette;
  observation.edges = SilhouetteEdges(observation.silhouette);
  if (cv::countNonZero(observation.edges) > 0) {
    cv::findNonZero(observation.edges, observation.edge_points);
  }
  const float truncation = static_cast<float>(options.truncation_px);
  TruncatedDistanceTransform(observation.edges, truncation, &observation.edge_distance);
  TruncatedDistanceTransform(observation.silhouette, truncation, &observation.silhouette_distance);
  cv::integral(observation.silhouette / 255, observation.silhouette_integral, CV_32S);
  observation.silhouette_area_px = cv::countNonZero(observation.silhouette);
  return observation;
}

Observation MakeObservation(const cv::Mat& frame_silhouette, const Camera& frame_camera,
                            const ObservationOptions& options) {
  return ObservationFromSilhouette(LikelihoodSilhouette(frame_silhouette, frame_camera, options),
                                   frame_camera, options);
}

cv::Size ParseResolution(const std::string& text, const std::string& source) {
  const size_t x = text.find('x');
  auto fail = [&]() -> cv::Size {
    throw Error(source + ": resolution '" + text + "' must look like 160x120");
  };
  if (x == std::string::npos || x == 0 || x + 1 >= text.size()) return fail();
  const std::string w = text.substr(0, x);
  const std::string h = text.substr(x + 1);
  auto all_digits = [](const std::string& s) {
    return !s.empty() && s.size() <= 5 && std::all_of(s.begin(), s.end(), ::isdigit);
  };
  if (!all_digits(w) || !all_digits(h)) return fail();
  const int width = std::atoi(w.c_str());
  const int height = std::atoi(h.c_str());
  if (width <= 0 || height <= 0) return fail();
  return cv::Size(width, height);
}

}  // namespace llctrack
