// Truncated Euclidean distance transforms for chamfer matching.
//
// All distances are in pixels between pixel centres; a "feature" pixel is any
// non-zero pixel of a CV_8U mask. Distances are truncated: every value larger
// than `truncation_px` is reported as exactly `truncation_px`, which is all
// the chamfer cost needs (it truncates anyway) and lets the transforms skip work.
//
// Two exact methods, one contract:
//  * TruncatedDistanceTransform: the whole image, by the separable squared
//    EDT of Felzenszwalb & Huttenlocher ("Distance transforms of sampled
//    functions", 2012): a vertical pass of 1-D distances to the nearest
//    feature in each column, then per row the lower envelope of parabolas.
//    Used once per frame for the observed edges and silhouette.
//  * ColumnDistanceField: only the vertical pass, over a small tile, plus exact
//    point queries that finish the second pass at the queried points alone.
//    Used per hypothesis for the observed-to-model chamfer term, where only the
//    few hundred observed edge pixels need a distance
//    (docs/decisions/likelihood_column_distance_field.md).
// BruteForceDistanceTransform is the O(pixels x features) reference for tests.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace llctrack {

// distance: CV_32F of features' size, min(Euclidean distance to the nearest
// feature pixel, truncation_px); truncation_px everywhere when there is no
// feature. Requires features CV_8UC1 and truncation_px > 0.
void TruncatedDistanceTransform(const cv::Mat& features, float truncation_px, cv::Mat* distance);

// Same contract, by checking every feature pixel for every pixel (slow; tests).
void BruteForceDistanceTransform(const cv::Mat& features, float truncation_px, cv::Mat* distance);

// The vertical pass of the separable EDT over a tile placed at `origin` in
// image coordinates, answering exact truncated distance queries for any image
// pixel (also outside the tile: the features are only those of the tile).
// Reusable: Build() keeps its buffers, so a per-thread instance allocates once.
class ColumnDistanceField {
 public:
  // features: CV_8UC1 tile; origin: image position of the tile's (0,0);
  // truncation_px >= 1 (integer, since pixel distances are compared as squared ints).
  void Build(const cv::Mat& features, cv::Point origin, int truncation_px);

  // min(distance from image pixel (x, y) to the nearest feature, truncation).
  float Distance(int x, int y) const;

  // Mean of Distance() over the points; `truncation` when points is empty.
  double MeanDistance(const std::vector<cv::Point>& points) const;

  bool empty() const { return num_features_ == 0; }

 private:
  int SquaredDistanceInsideRows(int x, int y) const;
  int SquaredDistanceOutsideRows(int x, int y) const;

  cv::Point origin_;
  int width_ = 0;
  int height_ = 0;
  int truncation_ = 1;
  int cap_ = 2;  // truncation + 1: any capped value already exceeds the truncation
  int num_features_ = 0;
  std::vector<int> vertical_;    // height x width, row-major: |dy| to the nearest feature, capped
  std::vector<int> first_row_;   // per column: first feature row, or -1
  std::vector<int> last_row_;    // per column: last feature row, or -1
  std::vector<int> dx_squared_;  // (2 * truncation + 1) entries: (dx)^2 for dx = -T..T
};

}  // namespace llctrack
