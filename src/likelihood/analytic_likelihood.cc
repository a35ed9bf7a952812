#include "llctrack/likelihood/analytic_likelihood.h"

#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "likelihood/analytic_fast.h"
#include "likelihood/analytic_segments.h"
#include "likelihood/analytic_visibility.h"
#include "likelihood/parallel_for.h"
#include "llctrack/likelihood/cylinder_outline.h"
#include "llctrack/util/error.h"

namespace llctrack {

// The workspace types, outside the anonymous namespace because
// AnalyticLikelihood::Workspaces derives from one.
namespace analytic_internal {

// Scratch for one hypothesis; reused per thread, so that the hot loop does
// not allocate once the buffers have grown.
struct AnalyticWorkspace {
  CylinderOutlineScratch outline_scratch;
  std::vector<CylinderOutline> outlines;  // the first num_outlines are this hypothesis's
  size_t num_outlines = 0;
  std::vector<Eigen::Vector2d> pinhole;  // per sample, undistorted (for occlusion)
  std::vector<Eigen::Vector2d> pixel;    // per sample, distorted, on the outline
  std::vector<Eigen::Vector2d> scored;   // per sample, `pixel` moved onto the edge band
  std::vector<int> owner;                // per sample, index into outlines
  std::vector<int> first_probe;          // per sample, the probe nearest its outward normal
  std::vector<int> chain_begin;          // per outline: first sample (+ one past the end)
  std::vector<char> visible;
  VisibilityScratch visibility;
  SegmentScratch nearest;  // its `segments`: between consecutive visible samples
  cv::Mat silhouette_mask;
  cv::Mat silhouette_both;
  std::vector<cv::Point> polygon;
  analytic_fast::FastWorkspace fast;  // LikelihoodOptions::analytic_model kFast
};

}  // namespace analytic_internal

struct AnalyticLikelihood::Workspaces
    : tbb::enumerable_thread_specific<analytic_internal::AnalyticWorkspace> {};

namespace {

using analytic_internal::AnalyticWorkspace;
using analytic_internal::Segment;

// Where the raster edge pixels lie (header, step 2): a pixel centre at depth
// s inside a straight boundary of unit inward normal n has a 4-neighbour
// outside it iff s < max(|n.x|, |n.y|), so the edge pixels fill a band of that
// depth; the samples are scored at the band's centre line.
double EdgeBandCentreDepth(const Eigen::Vector2d& inward_normal) {
  return 0.5 * inward_normal.cwiseAbs().maxCoeff();
}

void ProjectOutlines(const Observation& observation, const BodyGeometry& geometry,
                     const LikelihoodOptions& options, AnalyticWorkspace* ws) {
  const Eigen::Vector3d center = observation.camera.CenterInWorld();
  if (ws->outlines.size() < geometry.parts.size()) ws->outlines.resize(geometry.parts.size());
  ws->num_outlines = 0;
  for (const TaperedCylinder& part : geometry.parts) {
    CylinderOutline& outline = ws->outlines[ws->num_outlines];
    ProjectCylinderOutlineInto(part, observation.camera, center, options.cap_circle_samples,
                               &ws->outline_scratch, &outline);
    if (outline.in_front) ++ws->num_outlines;
  }
}

// Step 2: samples along each outline's edges, in 3-D then projected.
void SampleOutlines(const Camera& camera, double spacing_px, AnalyticWorkspace* ws) {
  ws->pinhole.clear();
  ws->pixel.clear();
  ws->scored.clear();
  ws->owner.clear();
  ws->first_probe.clear();
  ws->chain_begin.clear();
  const bool distorted = camera.HasDistortion();
  for (size_t o = 0; o < ws->num_outlines; ++o) {
    ws->chain_begin.push_back(static_cast<int>(ws->pinhole.size()));
    const CylinderOutline& outline = ws->outlines[o];
    const size_t n = outline.polygon_px.size();
    for (size_t i = 0; i < n; ++i) {
      const size_t j = (i + 1) % n;
      const Eigen::Vector2d edge = outline.polygon_px[j] - outline.polygon_px[i];
      const double length = edge.norm();
      const int steps = std::max(1, static_cast<int>(std::ceil(length / spacing_px)));
      // Inside is to the left of an edge in (x right, y down) pixels
      // (cylinder_outline.h); segments and points have no inside.
      const Eigen::Vector2d inward = n >= 3 && length > 0.0
                                         ? Eigen::Vector2d(-edge.y() / length, edge.x() / length)
                                         : Eigen::Vector2d(0.0, 0.0);
      const Eigen::Vector2d band_offset = EdgeBandCentreDepth(inward) * inward;
      const int first_probe = analytic_internal::FirstProbe(inward);
      const int count = n == 1 ? 1 : steps;  // a closed chain: the end vertex starts the next edge
      for (int s = 0; s < count; ++s) {
        const double t = static_cast<double>(s) / steps;
        const Eigen::Vector3d world =
            (1.0 - t) * outline.vertices_world_mm[i] + t * outline.vertices_world_mm[j];
        const Eigen::Vector2d pinhole = camera.ProjectPinhole(world);
        ws->pinhole.push_back(pinhole);
        ws->pixel.push_back(distorted ? camera.Project(world) : pinhole);
        ws->scored.push_back(ws->pixel.back() + band_offset);
        ws->owner.push_back(static_cast<int>(o));
        ws->first_probe.push_back(first_probe);
      }
      if (n == 1) break;
    }
  }
  ws->chain_begin.push_back(static_cast<int>(ws->pinhole.size()));
}

// Step 3 (analytic_visibility.h).
void MarkVisible(int width, int height, AnalyticWorkspace* ws) {
  analytic_internal::MarkVisible(ws->outlines, ws->num_outlines, ws->pinhole, ws->pixel, ws->owner,
                                 ws->first_probe, width, height, &ws->visibility, &ws->visible);
}

float BilinearDistance(const cv::Mat& distance, const Eigen::Vector2d& p) {
  const double x = std::clamp(p.x(), 0.0, distance.cols - 1.0);
  const double y = std::clamp(p.y(), 0.0, distance.rows - 1.0);
  const int x0 = std::min(static_cast<int>(x), distance.cols - 2 < 0 ? 0 : distance.cols - 2);
  const int y0 = std::min(static_cast<int>(y), distance.rows - 2 < 0 ? 0 : distance.rows - 2);
  const int x1 = std::min(x0 + 1, distance.cols - 1);
  const int y1 = std::min(y0 + 1, distance.rows - 1);
  const double fx = x - x0;
  const double fy = y - y0;
  const double top = (1 - fx) * distance.at<float>(y0, x0) + fx * distance.at<float>(y0, x1);
  const double bottom = (1 - fx) * distance.at<float>(y1, x0) + fx * distance.at<float>(y1, x1);
  return static_cast<float>((1 - fy) * top + fy * bottom);
}

double MeanModelToObservation(const Observation& observation, const AnalyticWorkspace& ws,
                              int* scored) {
  double sum = 0.0;
  int count = 0;
  for (size_t s = 0; s < ws.pixel.size(); ++s) {
    if (!ws.visible[s]) continue;
    sum += BilinearDistance(observation.edge_distance, ws.scored[s]);
    ++count;
  }
  *scored = count;
  return count > 0 ? sum / count : observation.truncation_px;
}

// Segments between consecutive visible samples of each closed chain; an
// isolated visible sample becomes a zero-length segment.
void CollectSegments(AnalyticWorkspace* ws) {
  ws->nearest.segments.clear();
  for (size_t o = 0; o + 1 < ws->chain_begin.size(); ++o) {
    const int begin = ws->chain_begin[o];
    const int end = ws->chain_begin[o + 1];
    const int n = end - begin;
    for (int i = 0; i < n; ++i) {
      const int s = begin + i;
      if (!ws->visible[s]) continue;
      const int next = begin + (i + 1) % n;
      const int previous = begin + (i + n - 1) % n;
      if (n > 1 && ws->visible[next]) {
        ws->nearest.segments.push_back({ws->scored[s], ws->scored[next]});
      } else if (n == 1 || !ws->visible[previous]) {
        ws->nearest.segments.push_back({ws->scored[s], ws->scored[s]});
      }
    }
  }
}

// Step 5: the outlines (distorted samples) filled over their bounding box.
double AnalyticSilhouetteCost(const Observation& observation, AnalyticWorkspace* workspace) {
  const AnalyticWorkspace& ws = *workspace;
  constexpr int kShift = 4;  // sub-pixel vertices for cv::fillConvexPoly
  const cv::Rect image(0, 0, observation.width(), observation.height());
  cv::Rect2d bounds;
  bool any = false;
  for (const Eigen::Vector2d& p : ws.pixel) {
    const cv::Rect2d point(p.x(), p.y(), 0, 0);
    bounds = any ? (bounds | point) : point;
    any = true;
  }
  cv::Rect roi;
  if (any) {
    roi = cv::Rect(cv::Point(static_cast<int>(std::floor(bounds.x)) - 1,
                             static_cast<int>(std::floor(bounds.y)) - 1),
                   cv::Point(static_cast<int>(std::ceil(bounds.x + bounds.width)) + 2,
                             static_cast<int>(std::ceil(bounds.y + bounds.height)) + 2)) &
          image;
  }
  int model_area = 0;
  int intersection = 0;
  if (!roi.empty()) {
    cv::Mat& mask = workspace->silhouette_mask;
    mask.create(roi.size(), CV_8UC1);
    mask.setTo(cv::Scalar(0));
    std::vector<cv::Point>& polygon = workspace->polygon;
    for (size_t o = 0; o + 1 < ws.chain_begin.size(); ++o) {
      polygon.clear();
      for (int s = ws.chain_begin[o]; s < ws.chain_begin[o + 1]; ++s) {
        polygon.emplace_back(
            static_cast<int>(std::lround((ws.pixel[s].x() - roi.x) * (1 << kShift))),
            static_cast<int>(std::lround((ws.pixel[s].y() - roi.y) * (1 << kShift))));
      }
      if (polygon.size() >= 3)
        cv::fillConvexPoly(mask, polygon, cv::Scalar(255), cv::LINE_8, kShift);
    }
    model_area = cv::countNonZero(mask);
    cv::Mat& both = workspace->silhouette_both;
    cv::bitwise_and(mask, observation.silhouette(roi), both);
    intersection = cv::countNonZero(both);
  }
  const int union_area = model_area + observation.silhouette_area_px - intersection;
  return union_area > 0 ? 1.0 - static_cast<double>(intersection) / union_area : 0.0;
}

CostTerms ScoreWithWorkspace(const Observation& observation, const BodyGeometry& geometry,
                             const LikelihoodOptions& options, AnalyticWorkspace* ws) {
  ProjectOutlines(observation, geometry, options, ws);
  SampleOutlines(observation.camera, options.sample_spacing_px, ws);
  MarkVisible(observation.width(), observation.height(), ws);
  CostTerms terms;
  terms.model_to_obs = MeanModelToObservation(observation, *ws, &terms.model_edge_points);
  CollectSegments(ws);
  terms.obs_to_model = analytic_internal::MeanObservationToModel(observation, &ws->nearest);
  if (options.silhouette_weight > 0.0) terms.silhouette = AnalyticSilhouetteCost(observation, ws);
  terms.total = TotalCost(terms, options);
  return terms;
}

}  // namespace

AnalyticLikelihood::AnalyticLikelihood(const LikelihoodOptions& options) : options_(options) {
  std::string error;
  if (!options.Check(&error)) throw Error("likelihood options: " + error);
  parallel_ = std::make_unique<internal::BatchParallelFor>(options.num_threads);
  workspaces_ = std::make_unique<Workspaces>();
  edges_ = std::make_unique<analytic_fast::EdgeSubsample>();
}

AnalyticLikelihood::~AnalyticLikelihood() = default;

void AnalyticLikelihood::Score(const Observation& observation,
                               const std::vector<BodyGeometry>& batch,
                               std::vector<CostTerms>* costs) {
  costs->assign(batch.size(), CostTerms());
  const bool fast = options_.analytic_model == AnalyticModel::kFast;
  if (fast) analytic_fast::SubsampleEdges(observation, options_.fast_edge_stride, edges_.get());
  parallel_->Run(batch.size(), /*grain=*/4, [&](size_t begin, size_t end) {
    AnalyticWorkspace& ws = workspaces_->local();
    for (size_t i = begin; i != end; ++i) {
      (*costs)[i] = fast ? analytic_fast::Score(observation, *edges_, batch[i], options_, &ws.fast)
                         : ScoreWithWorkspace(observation, batch[i], options_, &ws);
    }
  });
}

CostTerms ScoreAnalytic(const Observation& observation, const BodyGeometry& geometry,
                        const LikelihoodOptions& options) {
  AnalyticWorkspace ws;
  if (options.analytic_model == AnalyticModel::kFast) {
    analytic_fast::EdgeSubsample edges;
    analytic_fast::SubsampleEdges(observation, options.fast_edge_stride, &edges);
    return analytic_fast::Score(observation, edges, geometry, options, &ws.fast);
  }
  return ScoreWithWorkspace(observation, geometry, options, &ws);
}

std::vector<Eigen::Vector2d> VisibleOutlineSamples(const Observation& observation,
                                                   const BodyGeometry& geometry,
                                                   const LikelihoodOptions& options) {
  if (options.analytic_model == AnalyticModel::kFast) {
    return analytic_fast::VisibleSamples(observation, geometry, options);
  }
  AnalyticWorkspace ws;
  ProjectOutlines(observation, geometry, options, &ws);
  SampleOutlines(observation.camera, options.sample_spacing_px, &ws);
  MarkVisible(observation.width(), observation.height(), &ws);
  std::vector<Eigen::Vector2d> visible;
  for (size_t s = 0; s < ws.pixel.size(); ++s) {
    if (ws.visible[s]) visible.push_back(ws.pixel[s]);
  }
  return visible;
}

}  // namespace llctrack
