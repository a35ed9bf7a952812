// The chamfer kernels of the rasterized likelihood, one per stage, for one
// model silhouette given as a mask tile (a region of the likelihood image).
//
// A tile is a CV_8UC1 mask (non-zero = model) whose pixel (0,0) sits at
// `origin` in likelihood-image pixels; nothing of the model lies outside it.
// Stages (timed separately by bench/likelihood_bench.cc):
//   edges     ExtractTileEdges: the model's inner-boundary edge pixels;
//   distance  ColumnDistanceField::Build over the edge tile (the model-side DT);
//   chamfer   ModelToObservation + ObservationToModel (+ SilhouetteOverlap).
// See likelihood.h for the cost these make up.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "llctrack/likelihood/distance_transform.h"
#include "llctrack/likelihood/likelihood.h"
#include "llctrack/likelihood/observation.h"

namespace llctrack {

// Edge pixels of the tile's mask by the observation's rule (observation.h):
// a model pixel with a 4-neighbour that is not model. A neighbour outside the
// tile is "not model" unless it is also outside the image (image_size), where
// it counts as "same as the pixel". Writes the 0/255 edge tile and the edge
// pixels in image coordinates (row-major).
void ExtractTileEdges(const cv::Mat& tile_mask, cv::Point origin, cv::Size image_size,
                      cv::Mat* tile_edges, std::vector<cv::Point>* edge_points);

// Mean of the observation's truncated edge distance at the model edge pixels
// (points in image coordinates; those outside the image are skipped); T when
// none is inside.
double ModelToObservation(const Observation& observation, const std::vector<cv::Point>& points);

// Mean truncated distance from the observed edge pixels to the model edges
// held by `model_edges`; T when there is no observed edge.
double ObservationToModel(const Observation& observation, const ColumnDistanceField& model_edges);

// 1 - |M n O| / |M u O| between the tile's model silhouette (clipped to the
// image) and the observed one; 0 when both are empty.
double SilhouetteOverlapCost(const Observation& observation, const cv::Mat& tile_mask,
                             cv::Point origin);

// Scratch buffers reused across tiles (one per thread).
struct TileChamferWorkspace {
  cv::Mat edges;
  std::vector<cv::Point> edge_points;
  ColumnDistanceField model_edge_distance;
};

// All stages for one tile: the hypothesis's CostTerms (total by `options`).
CostTerms ScoreMaskTile(const Observation& observation, const cv::Mat& tile_mask, cv::Point origin,
                        const LikelihoodOptions& options, TileChamferWorkspace* workspace);

}  // namespace llctrack
