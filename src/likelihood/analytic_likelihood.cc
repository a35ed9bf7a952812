#include "llctrack/likelihood/analytic_likelihood.h"

#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "likelihood/parallel_for.h"
#include "llctrack/likelihood/cylinder_outline.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

// A sample deeper than this inside another part's outline is hidden (header, step 3).
constexpr double kHiddenDepthPx = 0.5;

// Where the raster edge pixels lie (header, step 2): a pixel centre at depth
// s inside a straight boundary of unit inward normal n has a 4-neighbour
// outside it iff s < max(|n.x|, |n.y|), so the edge pixels fill a band of that
// depth; the samples are scored at the band's centre line.
double EdgeBandCentreDepth(const Eigen::Vector2d& inward_normal) {
  return 0.5 * inward_normal.cwiseAbs().maxCoeff();
}

struct Segment {
  Eigen::Vector2d a;
  Eigen::Vector2d b;
};

// Scratch for one hypothesis; reused per thread to avoid allocations.
struct AnalyticWorkspace {
  std::vector<CylinderOutline> outlines;
  std::vector<Eigen::Vector2d> pinhole;  // per sample, undistorted (for occlusion)
  std::vector<Eigen::Vector2d> pixel;    // per sample, distorted, on the outline
  std::vector<Eigen::Vector2d> scored;   // per sample, `pixel` moved onto the edge band
  std::vector<int> owner;                // per sample, index into outlines
  std::vector<int> chain_begin;          // per outline: first sample (+ one past the end)
  std::vector<char> visible;
  std::vector<int> candidates;
  std::vector<Segment> segments;
  std::vector<int> cell_start;
  std::vector<Segment> sorted_segments;
  std::vector<int> cell_of_segment;
};

void ProjectOutlines(const Observation& observation, const BodyGeometry& geometry,
                     const LikelihoodOptions& options, AnalyticWorkspace* ws) {
  ws->outlines.clear();
  for (const TaperedCylinder& part : geometry.parts) {
    CylinderOutline outline =
        ProjectCylinderOutline(part, observation.camera, options.cap_circle_samples);
    if (outline.in_front) ws->outlines.push_back(std::move(outline));
  }
}

// Step 2: samples along each outline's edges, in 3-D then projected.
void SampleOutlines(const Camera& camera, double spacing_px, AnalyticWorkspace* ws) {
  ws->pinhole.clear();
  ws->pixel.clear();
  ws->scored.clear();
  ws->owner.clear();
  ws->chain_begin.clear();
  const bool distorted = camera.HasDistortion();
  for (size_t o = 0; o < ws->outlines.size(); ++o) {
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
      }
      if (n == 1) break;
    }
  }
  ws->chain_begin.push_back(static_cast<int>(ws->pinhole.size()));
}

bool InsideImage(const Eigen::Vector2d& p, int width, int height) {
  return p.x() >= -0.5 && p.x() < width - 0.5 && p.y() >= -0.5 && p.y() < height - 0.5;
}

// Whether the point lies at least kHiddenDepthPx inside the union of the
// parts (header, step 3): deep inside one other part, or every probe point
// around it inside some part (its own included: a point on its own outline
// has its inner side covered by itself). The probes catch points covered by
// two other parts together, near neither part's own boundary.
bool HiddenInUnion(const Eigen::Vector2d& p, int owner,
                   const std::vector<CylinderOutline>& outlines, std::vector<int>* candidates) {
  candidates->clear();
  for (size_t o = 0; o < outlines.size(); ++o) {
    if (static_cast<int>(o) == owner) continue;
    const CylinderOutline& other = outlines[o];
    if ((p.array() < other.min_px.array() - kHiddenDepthPx).any() ||
        (p.array() > other.max_px.array() + kHiddenDepthPx).any()) {
      continue;  // too far to cover any probe
    }
    if (SignedDistanceInside(other.polygon_px, p) > kHiddenDepthPx) return true;
    candidates->push_back(static_cast<int>(o));
  }
  if (candidates->empty()) return false;
  candidates->push_back(owner);
  constexpr int kProbes = 8;
  for (int k = 0; k < kProbes; ++k) {
    const double angle = 2.0 * M_PI * k / kProbes;
    const Eigen::Vector2d probe =
        p + kHiddenDepthPx * Eigen::Vector2d(std::cos(angle), std::sin(angle));
    bool covered = false;
    for (int o : *candidates) {
      if (SignedDistanceInside(outlines[o].polygon_px, probe) >= 0.0) {
        covered = true;
        break;
      }
    }
    if (!covered) return false;
  }
  return true;
}

// Step 3: union boundary and image clipping.
void MarkVisible(int width, int height, AnalyticWorkspace* ws) {
  const size_t count = ws->pinhole.size();
  ws->visible.assign(count, 0);
  for (size_t s = 0; s < count; ++s) {
    if (!InsideImage(ws->pixel[s], width, height)) continue;
    ws->visible[s] =
        HiddenInUnion(ws->pinhole[s], ws->owner[s], ws->outlines, &ws->candidates) ? 0 : 1;
  }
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
  ws->segments.clear();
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
        ws->segments.push_back({ws->scored[s], ws->scored[next]});
      } else if (n == 1 || !ws->visible[previous]) {
        ws->segments.push_back({ws->scored[s], ws->scored[s]});
      }
    }
  }
}

double SegmentDistance2(const Eigen::Vector2d& p, const Segment& segment) {
  const Eigen::Vector2d ab = segment.b - segment.a;
  const double length2 = ab.squaredNorm();
  const double t = length2 > 0.0 ? std::clamp((p - segment.a).dot(ab) / length2, 0.0, 1.0) : 0.0;
  return (segment.a + t * ab - p).squaredNorm();
}

// Mean truncated distance from the observed edge pixels to the segments,
// through a grid whose cells are wider than T plus half the longest segment,
// so the 3x3 cells around a pixel hold every segment within T of it.
double MeanObservationToModel(const Observation& observation, AnalyticWorkspace* ws) {
  const double truncation = observation.truncation_px;
  if (observation.edge_points.empty() || ws->segments.empty()) return truncation;
  double longest_half = 0.0;
  for (const Segment& segment : ws->segments) {
    longest_half = std::max(longest_half, 0.5 * (segment.b - segment.a).norm());
  }
  const double cell = truncation + longest_half + 1e-6;
  const int grid_w = static_cast<int>(std::ceil(observation.width() / cell)) + 1;
  const int grid_h = static_cast<int>(std::ceil(observation.height() / cell)) + 1;
  auto cell_index = [&](const Eigen::Vector2d& p) {
    const int cx = std::clamp(static_cast<int>(std::floor((p.x() + 0.5) / cell)), 0, grid_w - 1);
    const int cy = std::clamp(static_cast<int>(std::floor((p.y() + 0.5) / cell)), 0, grid_h - 1);
    return cy * grid_w + cx;
  };
  // Counting sort of the segments by the cell of their midpoint.
  ws->cell_start.assign(grid_w * grid_h + 1, 0);
  ws->cell_of_segment.resize(ws->segments.size());
  for (size_t i = 0; i < ws->segments.size(); ++i) {
    const int c = cell_index(0.5 * (ws->segments[i].a + ws->segments[i].b));
    ws->cell_of_segment[i] = c;
    ++ws->cell_start[c + 1];
  }
  for (size_t c = 1; c < ws->cell_start.size(); ++c) ws->cell_start[c] += ws->cell_start[c - 1];
  ws->sorted_segments.resize(ws->segments.size());
  std::vector<int> fill(ws->cell_start.begin(), ws->cell_start.end() - 1);
  for (size_t i = 0; i < ws->segments.size(); ++i) {
    ws->sorted_segments[fill[ws->cell_of_segment[i]]++] = ws->segments[i];
  }

  const double truncation2 = truncation * truncation;
  double sum = 0.0;
  for (const cv::Point& q : observation.edge_points) {
    const Eigen::Vector2d p(q.x, q.y);
    const int c = cell_index(p);
    const int cx = c % grid_w;
    const int cy = c / grid_w;
    double best2 = truncation2;
    for (int y = std::max(0, cy - 1); y <= std::min(grid_h - 1, cy + 1); ++y) {
      for (int x = std::max(0, cx - 1); x <= std::min(grid_w - 1, cx + 1); ++x) {
        const int cell_id = y * grid_w + x;
        for (int i = ws->cell_start[cell_id]; i < ws->cell_start[cell_id + 1]; ++i) {
          best2 = std::min(best2, SegmentDistance2(p, ws->sorted_segments[i]));
        }
      }
    }
    sum += std::sqrt(best2);
  }
  return sum / observation.edge_points.size();
}

// Step 5: the outlines (distorted samples) filled over their bounding box.
double AnalyticSilhouetteCost(const Observation& observation, const AnalyticWorkspace& ws) {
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
    cv::Mat mask(roi.size(), CV_8UC1, cv::Scalar(0));
    std::vector<cv::Point> polygon;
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
    cv::Mat both;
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
  terms.obs_to_model = MeanObservationToModel(observation, ws);
  if (options.silhouette_weight > 0.0) terms.silhouette = AnalyticSilhouetteCost(observation, *ws);
  terms.total = TotalCost(terms, options);
  return terms;
}

}  // namespace

AnalyticLikelihood::AnalyticLikelihood(const LikelihoodOptions& options) : options_(options) {
  std::string error;
  if (!options.Check(&error)) throw Error("likelihood options: " + error);
  parallel_ = std::make_unique<internal::BatchParallelFor>(options.num_threads);
}

AnalyticLikelihood::~AnalyticLikelihood() = default;

void AnalyticLikelihood::Score(const Observation& observation,
                               const std::vector<BodyGeometry>& batch,
                               std::vector<CostTerms>* costs) {
  costs->assign(batch.size(), CostTerms());
  tbb::enumerable_thread_specific<AnalyticWorkspace> workspaces;
  parallel_->Run(batch.size(), /*grain=*/4, [&](size_t begin, size_t end) {
    AnalyticWorkspace& ws = workspaces.local();
    for (size_t i = begin; i != end; ++i) {
      (*costs)[i] = ScoreWithWorkspace(observation, batch[i], options_, &ws);
    }
  });
}

CostTerms ScoreAnalytic(const Observation& observation, const BodyGeometry& geometry,
                        const LikelihoodOptions& options) {
  AnalyticWorkspace ws;
  return ScoreWithWorkspace(observation, geometry, options, &ws);
}

std::vector<Eigen::Vector2d> VisibleOutlineSamples(const Observation& observation,
                                                   const BodyGeometry& geometry,
                                                   const LikelihoodOptions& options) {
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
