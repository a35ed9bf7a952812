#include "llctrack/likelihood/distance_transform.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "llctrack/util/error.h"

namespace llctrack {
namespace {

// Vertical pass: per column, |dy| to the nearest feature in that column,
// capped at `cap` (a column without features is `cap` everywhere). Capping is
// exact for a truncated transform as long as cap > truncation: a capped column
// contributes at least cap^2 > truncation^2 to any pixel.
void VerticalPass(const cv::Mat& features, int cap, int* vertical) {
  const int rows = features.rows;
  const int cols = features.cols;
  // Downward sweep: distance to the nearest feature at or above.
  for (int y = 0; y < rows; ++y) {
    const uchar* f = features.ptr<uchar>(y);
    int* out = vertical + static_cast<size_t>(y) * cols;
    const int* above = y > 0 ? out - cols : nullptr;
    for (int x = 0; x < cols; ++x) {
      const int from_above = above ? std::min(above[x] + 1, cap) : cap;
      out[x] = f[x] ? 0 : from_above;
    }
  }
  // Upward sweep: the nearest feature below may be closer.
  for (int y = rows - 2; y >= 0; --y) {
    int* out = vertical + static_cast<size_t>(y) * cols;
    const int* below = out + cols;
    for (int x = 0; x < cols; ++x) out[x] = std::min(out[x], below[x] + 1);
  }
}

// Felzenszwalb-Huttenlocher lower envelope of the parabolas (x - q)^2 + f(q)
// over the sites q whose f is below `infinite`; writes min over q to d2[x],
// or `infinite` when no site is finite.
void HorizontalPass(const int* f, int n, int infinite, std::vector<int>* sites,
                    std::vector<double>* boundaries, int* d2) {
  sites->clear();
  boundaries->clear();
  for (int q = 0; q < n; ++q) {
    if (f[q] >= infinite) continue;
    const double fq = f[q] + static_cast<double>(q) * q;
    while (!sites->empty()) {
      const int v = sites->back();
      const double s = (fq - (f[v] + static_cast<double>(v) * v)) / (2.0 * (q - v));
      if (s > boundaries->back()) {
        boundaries->push_back(s);
        break;
      }
      sites->pop_back();
      boundaries->pop_back();
    }
    if (sites->empty()) boundaries->push_back(-std::numeric_limits<double>::infinity());
    sites->push_back(q);
  }
  if (sites->empty()) {
    std::fill(d2, d2 + n, infinite);
    return;
  }
  size_t k = 0;
  for (int x = 0; x < n; ++x) {
    while (k + 1 < sites->size() && (*boundaries)[k + 1] < x) ++k;
    const int q = (*sites)[k];
    d2[x] = std::min(infinite, (x - q) * (x - q) + f[q]);
  }
}

void CheckFeatures(const cv::Mat& features, float truncation_px) {
  LLCTRACK_CHECK(features.type() == CV_8UC1) << "features must be CV_8UC1";
  LLCTRACK_CHECK(truncation_px > 0.0f && std::isfinite(truncation_px)) << truncation_px;
}

}  // namespace

void TruncatedDistanceTransform(const cv::Mat& features, float truncation_px, cv::Mat* distance) {
  CheckFeatures(features, truncation_px);
  const int rows = features.rows;
  const int cols = features.cols;
  distance->create(rows, cols, CV_32F);
  if (features.empty()) return;
  const int cap = static_cast<int>(std::ceil(truncation_px)) + 1;
  const int infinite = cap * cap;
  std::vector<int> vertical(static_cast<size_t>(rows) * cols);
  VerticalPass(features, cap, vertical.data());

  std::vector<int> f(cols), d2(cols), sites;
  std::vector<double> boundaries;
  sites.reserve(cols);
  boundaries.reserve(cols + 1);
  for (int y = 0; y < rows; ++y) {
    const int* column_distance = vertical.data() + static_cast<size_t>(y) * cols;
    for (int x = 0; x < cols; ++x) {
      f[x] = column_distance[x] >= cap ? infinite : column_distance[x] * column_distance[x];
    }
    HorizontalPass(f.data(), cols, infinite, &sites, &boundaries, d2.data());
    float* out = distance->ptr<float>(y);
    for (int x = 0; x < cols; ++x) {
      out[x] = std::min(truncation_px, std::sqrt(static_cast<float>(d2[x])));
    }
  }
}

void BruteForceDistanceTransform(const cv::Mat& features, float truncation_px, cv::Mat* distance) {
  CheckFeatures(features, truncation_px);
  std::vector<cv::Point> points;
  if (!features.empty()) cv::findNonZero(features, points);
  distance->create(features.rows, features.cols, CV_32F);
  for (int y = 0; y < features.rows; ++y) {
    for (int x = 0; x < features.cols; ++x) {
      double best = std::numeric_limits<double>::infinity();
      for (const cv::Point& p : points) {
        best = std::min(best, std::hypot(double(p.x - x), double(p.y - y)));
      }
      distance->at<float>(y, x) = static_cast<float>(std::min<double>(truncation_px, best));
    }
  }
}

void ColumnDistanceField::Build(const cv::Mat& features, cv::Point origin, int truncation_px) {
  LLCTRACK_CHECK(features.type() == CV_8UC1) << "features must be CV_8UC1";
  LLCTRACK_CHECK(truncation_px >= 1) << truncation_px;
  origin_ = origin;
  width_ = features.cols;
  height_ = features.rows;
  truncation_ = truncation_px;
  cap_ = truncation_px + 1;
  vertical_.resize(static_cast<size_t>(width_) * height_);
  first_row_.assign(width_, -1);
  last_row_.assign(width_, -1);
  num_features_ = 0;
  for (int y = 0; y < height_; ++y) {
    const uchar* f = features.ptr<uchar>(y);
    for (int x = 0; x < width_; ++x) {
      if (!f[x]) continue;
      ++num_features_;
      if (first_row_[x] < 0) first_row_[x] = y;
      last_row_[x] = y;
    }
  }
  if (height_ > 0 && width_ > 0) VerticalPass(features, cap_, vertical_.data());
  dx_squared_.resize(2 * truncation_ + 1);
  for (int dx = -truncation_; dx <= truncation_; ++dx) dx_squared_[dx + truncation_] = dx * dx;
}

int ColumnDistanceField::SquaredDistanceInsideRows(int x, int y) const {
  const int local_x = x - origin_.x;
  const int begin = std::max(0, local_x - truncation_);
  const int end = std::min(width_ - 1, local_x + truncation_);
  const int* row = vertical_.data() + static_cast<size_t>(y - origin_.y) * width_;
  const int* dx2 = dx_squared_.data() + truncation_ - local_x;  // dx2[c] = (c - local_x)^2
  int best = cap_ * cap_;
  for (int c = begin; c <= end; ++c) best = std::min(best, row[c] * row[c] + dx2[c]);
  return best;
}

// Rows above or below the tile: the nearest feature of column c is its first
// (or last) feature row, since no feature lies outside the tile.
int ColumnDistanceField::SquaredDistanceOutsideRows(int x, int y) const {
  const int local_x = x - origin_.x;
  const int local_y = y - origin_.y;
  const std::vector<int>& edge_row = local_y < 0 ? first_row_ : last_row_;
  const int begin = std::max(0, local_x - truncation_);
  const int end = std::min(width_ - 1, local_x + truncation_);
  int best = cap_ * cap_;
  for (int c = begin; c <= end; ++c) {
    if (edge_row[c] < 0) continue;
    const int dy = std::abs(local_y - edge_row[c]);
    const int dx = c - local_x;
    best = std::min(best, dy * dy + dx * dx);
  }
  return best;
}

float ColumnDistanceField::Distance(int x, int y) const {
  const float truncation = static_cast<float>(truncation_);
  if (num_features_ == 0) return truncation;
  if (x < origin_.x - truncation_ || x >= origin_.x + width_ + truncation_ ||
      y < origin_.y - truncation_ || y >= origin_.y + height_ + truncation_) {
    return truncation;
  }
  const bool inside_rows = y >= origin_.y && y < origin_.y + height_;
  const int d2 = inside_rows ? SquaredDistanceInsideRows(x, y) : SquaredDistanceOutsideRows(x, y);
  return std::min(truncation, std::sqrt(static_cast<float>(d2)));
}

double ColumnDistanceField::MeanDistance(const std::vector<cv::Point>& points) const {
  if (points.empty()) return truncation_;
  double sum = 0.0;
  for (const cv::Point& p : points) sum += Distance(p.x, p.y);
  return sum / static_cast<double>(points.size());
}

}  // namespace llctrack
