#include "llctrack/likelihood/chamfer.h"

#include <algorithm>

#include "llctrack/util/error.h"

namespace llctrack {

void ExtractTileEdges(const cv::Mat& tile_mask, cv::Point origin, cv::Size image_size,
                      cv::Mat* tile_edges, std::vector<cv::Point>* edge_points) {
  LLCTRACK_CHECK(tile_mask.type() == CV_8UC1);
  const int rows = tile_mask.rows;
  const int cols = tile_mask.cols;
  tile_edges->create(rows, cols, CV_8UC1);
  edge_points->clear();
  if (rows == 0 || cols == 0) return;
  // The tile's left/right/top/bottom neighbours: outside the image they
  // repeat the pixel, inside the image (but outside the tile) they are empty.
  const bool left_is_image_border = origin.x <= 0;
  const bool right_is_image_border = origin.x + cols >= image_size.width;
  const bool top_is_image_border = origin.y <= 0;
  const bool bottom_is_image_border = origin.y + rows >= image_size.height;
  const std::vector<uchar> empty_row(cols, 0);
  for (int y = 0; y < rows; ++y) {
    const uchar* row = tile_mask.ptr<uchar>(y);
    const uchar* up =
        y > 0 ? tile_mask.ptr<uchar>(y - 1) : (top_is_image_border ? row : empty_row.data());
    const uchar* down = y + 1 < rows ? tile_mask.ptr<uchar>(y + 1)
                                     : (bottom_is_image_border ? row : empty_row.data());
    uchar* out = tile_edges->ptr<uchar>(y);
    for (int x = 0; x < cols; ++x) {
      if (!row[x]) {
        out[x] = 0;
        continue;
      }
      const bool left = x > 0 ? row[x - 1] != 0 : left_is_image_border;
      const bool right = x + 1 < cols ? row[x + 1] != 0 : right_is_image_border;
      const bool interior = left && right && up[x] && down[x];
      out[x] = interior ? 0 : 255;
      if (!interior) edge_points->emplace_back(origin.x + x, origin.y + y);
    }
  }
}

double ModelToObservation(const Observation& observation, const std::vector<cv::Point>& points) {
  const cv::Rect image(0, 0, observation.width(), observation.height());
  double sum = 0.0;
  int count = 0;
  for (const cv::Point& p : points) {
    if (!image.contains(p)) continue;
    sum += observation.edge_distance.at<float>(p.y, p.x);
    ++count;
  }
  return count > 0 ? sum / count : observation.truncation_px;
}

double ObservationToModel(const Observation& observation, const ColumnDistanceField& model_edges) {
  if (observation.edge_points.empty()) return observation.truncation_px;
  return model_edges.MeanDistance(observation.edge_points);
}

double SilhouetteOverlapCost(const Observation& observation, const cv::Mat& tile_mask,
                             cv::Point origin) {
  const cv::Rect tile_in_image = cv::Rect(origin, tile_mask.size()) &
                                 cv::Rect(0, 0, observation.width(), observation.height());
  int model_area = 0;
  int intersection = 0;
  for (int y = tile_in_image.y; y < tile_in_image.y + tile_in_image.height; ++y) {
    const uchar* model = tile_mask.ptr<uchar>(y - origin.y) - origin.x;
    const uchar* observed = observation.silhouette.ptr<uchar>(y);
    for (int x = tile_in_image.x; x < tile_in_image.x + tile_in_image.width; ++x) {
      if (!model[x]) continue;
      ++model_area;
      intersection += observed[x] != 0;
    }
  }
  const int union_area = model_area + observation.silhouette_area_px - intersection;
  return union_area > 0 ? 1.0 - static_cast<double>(intersection) / union_area : 0.0;
}

CostTerms ScoreMaskTile(const Observation& observation, const cv::Mat& tile_mask, cv::Point origin,
                        const LikelihoodOptions& options, TileChamferWorkspace* workspace) {
  const cv::Size image_size(observation.width(), observation.height());
  LLCTRACK_CHECK((cv::Rect(origin, tile_mask.size()) & cv::Rect(cv::Point(), image_size)) ==
                 cv::Rect(origin, tile_mask.size()))
      << "the tile must lie inside the likelihood image";
  ExtractTileEdges(tile_mask, origin, image_size, &workspace->edges, &workspace->edge_points);
  workspace->model_edge_distance.Build(workspace->edges, origin, observation.truncation_px);
  CostTerms terms;
  terms.model_edge_points = static_cast<int>(workspace->edge_points.size());
  terms.model_to_obs = ModelToObservation(observation, workspace->edge_points);
  terms.obs_to_model = ObservationToModel(observation, workspace->model_edge_distance);
  if (options.silhouette_weight > 0.0) {
    terms.silhouette = SilhouetteOverlapCost(observation, tile_mask, origin);
  }
  terms.total = TotalCost(terms, options);
  return terms;
}

}  // namespace llctrack
