// The analytic likelihood as first written (straightforward loops, one
// allocation-heavy pass per hypothesis), kept as the reference that the fast
// implementation in src/likelihood/analytic_likelihood.cc must equal bit for
// bit (analytic_likelihood_test.cc). Test-only.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "llctrack/likelihood/cylinder_outline.h"
#include "llctrack/likelihood/likelihood.h"
#include "llctrack/util/error.h"

namespace llctrack::reference {

inline double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

inline double DistanceToSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                                const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double length2 = ab.squaredNorm();
  const double t = length2 > 0.0 ? std::clamp((p - a).dot(ab) / length2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

// Two unit vectors completing the unit axis u to a right-handed basis.
inline void PerpendicularBasis(const Eigen::Vector3d& u, Eigen::Vector3d* e1, Eigen::Vector3d* e2) {
  const Eigen::Vector3d helper =
      std::abs(u.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  *e1 = u.cross(helper).normalized();
  *e2 = u.cross(*e1);
}

// The world points whose projections' hull is the outline: cap circle
// samples plus the contour generators' end points (see the header).
inline std::vector<Eigen::Vector3d> OutlineCandidates(const TaperedCylinder& cylinder,
                                                      const Eigen::Vector3d& camera_center,
                                                      int cap_circle_samples) {
  const Eigen::Vector3d& start = cylinder.start_mm;
  const Eigen::Vector3d& end = cylinder.end_mm;
  const double r0 = std::max(0.0, cylinder.start_radius_mm);
  const double r1 = std::max(0.0, cylinder.end_radius_mm);
  const double length = (end - start).norm();
  const Eigen::Vector3d u =
      length > 1e-9 ? Eigen::Vector3d((end - start) / length) : Eigen::Vector3d::UnitY();
  Eigen::Vector3d e1, e2;
  PerpendicularBasis(u, &e1, &e2);

  std::vector<Eigen::Vector3d> points;
  points.reserve(2 * cap_circle_samples + 4);
  for (int i = 0; i < cap_circle_samples; ++i) {
    const double theta = 2.0 * M_PI * i / cap_circle_samples;
    const Eigen::Vector3d radial = std::cos(theta) * e1 + std::sin(theta) * e2;
    points.push_back(start + r0 * radial);
    points.push_back(end + r1 * radial);
  }
  // Contour generators: w . N = k (a.u) - r0 with N a unit vector normal to u.
  const double slope = length > 1e-9 ? (r1 - r0) / length : 0.0;
  const Eigen::Vector3d a = start - camera_center;
  const double along = a.dot(u);
  const Eigen::Vector3d w = a - along * u;
  const double w_norm = w.norm();
  const double c = slope * along - r0;
  if (w_norm > 1e-9 && std::abs(c) <= w_norm) {
    const Eigen::Vector3d w_hat = w / w_norm;
    const Eigen::Vector3d side = u.cross(w_hat);
    const double cos_phi = c / w_norm;
    const double sin_phi = std::sqrt(std::max(0.0, 1.0 - cos_phi * cos_phi));
    for (double sign : {-1.0, 1.0}) {
      const Eigen::Vector3d normal = cos_phi * w_hat + sign * sin_phi * side;
      points.push_back(start + r0 * normal);
      points.push_back(end + r1 * normal);
    }
  }
  return points;
}

inline std::vector<int> ConvexHullIndices(const std::vector<Eigen::Vector2d>& points) {
  std::vector<int> order(points.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    if (points[a].x() != points[b].x()) return points[a].x() < points[b].x();
    if (points[a].y() != points[b].y()) return points[a].y() < points[b].y();
    return a < b;
  });
  // Drop exact duplicates (keep the first).
  order.erase(
      std::unique(order.begin(), order.end(), [&](int a, int b) { return points[a] == points[b]; }),
      order.end());
  if (order.size() <= 2) return order;
  std::vector<int> hull(2 * order.size());
  size_t k = 0;
  auto turn = [&](int o, int a, int b) {
    return Cross(points[a] - points[o], points[b] - points[o]);
  };
  for (int index : order) {  // lower chain
    while (k >= 2 && turn(hull[k - 2], hull[k - 1], index) <= 0.0) --k;
    hull[k++] = index;
  }
  const size_t lower_size = k + 1;
  for (auto it = order.rbegin() + 1; it != order.rend(); ++it) {  // upper chain
    while (k >= lower_size && turn(hull[k - 2], hull[k - 1], *it) <= 0.0) --k;
    hull[k++] = *it;
  }
  hull.resize(k - 1);  // the last point repeats the first
  return hull;
}

inline double SignedDistanceInside(const std::vector<Eigen::Vector2d>& polygon,
                                   const Eigen::Vector2d& p) {
  const size_t n = polygon.size();
  if (n == 0) return -std::numeric_limits<double>::infinity();
  if (n == 1) return -(p - polygon[0]).norm();
  if (n == 2) return -DistanceToSegment(p, polygon[0], polygon[1]);
  double inside = std::numeric_limits<double>::infinity();
  bool outside = false;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[(i + 1) % n];
    const Eigen::Vector2d edge = b - a;
    const double line_distance = Cross(edge, p - a) / edge.norm();
    if (line_distance < 0.0) outside = true;
    inside = std::min(inside, line_distance);
  }
  if (!outside) return inside;
  double nearest = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < n; ++i) {
    nearest = std::min(nearest, DistanceToSegment(p, polygon[i], polygon[(i + 1) % n]));
  }
  return -nearest;
}

inline CylinderOutline ProjectCylinderOutline(const TaperedCylinder& cylinder, const Camera& camera,
                                              int cap_circle_samples) {
  LLCTRACK_CHECK(cap_circle_samples >= 8) << cap_circle_samples;
  CylinderOutline outline;
  const std::vector<Eigen::Vector3d> candidates =
      OutlineCandidates(cylinder, camera.CenterInWorld(), cap_circle_samples);
  std::vector<Eigen::Vector2d> projected;
  projected.reserve(candidates.size());
  for (const Eigen::Vector3d& point : candidates) {
    const double depth = camera.R.row(2).dot(point) + camera.t.z();
    if (!(depth >= kMinDepthMm)) return outline;  // in_front stays false
    projected.push_back(camera.ProjectPinhole(point));
  }
  outline.in_front = true;
  for (int index : ConvexHullIndices(projected)) {
    outline.polygon_px.push_back(projected[index]);
    outline.vertices_world_mm.push_back(candidates[index]);
  }
  outline.min_px = outline.max_px = outline.polygon_px.front();
  for (const Eigen::Vector2d& p : outline.polygon_px) {
    outline.min_px = outline.min_px.cwiseMin(p);
    outline.max_px = outline.max_px.cwiseMax(p);
  }
  return outline;
}

// A sample deeper than this inside another part's outline is hidden (header, step 3).
inline constexpr double kHiddenDepthPx = 0.5;

// Where the raster edge pixels lie (header, step 2): a pixel centre at depth
// s inside a straight boundary of unit inward normal n has a 4-neighbour
// outside it iff s < max(|n.x|, |n.y|), so the edge pixels fill a band of that
// depth; the samples are scored at the band's centre line.
inline double EdgeBandCentreDepth(const Eigen::Vector2d& inward_normal) {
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

inline void ProjectOutlines(const Observation& observation, const BodyGeometry& geometry,
                            const LikelihoodOptions& options, AnalyticWorkspace* ws) {
  ws->outlines.clear();
  for (const TaperedCylinder& part : geometry.parts) {
    CylinderOutline outline =
        reference::ProjectCylinderOutline(part, observation.camera, options.cap_circle_samples);
    if (outline.in_front) ws->outlines.push_back(std::move(outline));
  }
}

// Step 2: samples along each outline's edges, in 3-D then projected.
inline void SampleOutlines(const Camera& camera, double spacing_px, AnalyticWorkspace* ws) {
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

inline bool InsideImage(const Eigen::Vector2d& p, int width, int height) {
  return p.x() >= -0.5 && p.x() < width - 0.5 && p.y() >= -0.5 && p.y() < height - 0.5;
}

// Whether the point lies at least kHiddenDepthPx inside the union of the
// parts (header, step 3): deep inside one other part, or every probe point
// around it inside some part (its own included: a point on its own outline
// has its inner side covered by itself). The probes catch points covered by
// two other parts together, near neither part's own boundary.
inline bool HiddenInUnion(const Eigen::Vector2d& p, int owner,
                          const std::vector<CylinderOutline>& outlines,
                          std::vector<int>* candidates) {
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
inline void MarkVisible(int width, int height, AnalyticWorkspace* ws) {
  const size_t count = ws->pinhole.size();
  ws->visible.assign(count, 0);
  for (size_t s = 0; s < count; ++s) {
    if (!InsideImage(ws->pixel[s], width, height)) continue;
    ws->visible[s] =
        HiddenInUnion(ws->pinhole[s], ws->owner[s], ws->outlines, &ws->candidates) ? 0 : 1;
  }
}

inline float BilinearDistance(const cv::Mat& distance, const Eigen::Vector2d& p) {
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

inline double MeanModelToObservation(const Observation& observation, const AnalyticWorkspace& ws,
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
inline void CollectSegments(AnalyticWorkspace* ws) {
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

inline double SegmentDistance2(const Eigen::Vector2d& p, const Segment& segment) {
  const Eigen::Vector2d ab = segment.b - segment.a;
  const double length2 = ab.squaredNorm();
  const double t = length2 > 0.0 ? std::clamp((p - segment.a).dot(ab) / length2, 0.0, 1.0) : 0.0;
  return (segment.a + t * ab - p).squaredNorm();
}

// Mean truncated distance from the observed edge pixels to the segments,
// through a grid whose cells are wider than T plus half the longest segment,
// so the 3x3 cells around a pixel hold every segment within T of it.
inline double MeanObservationToModel(const Observation& observation, AnalyticWorkspace* ws) {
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
inline double AnalyticSilhouetteCost(const Observation& observation, const AnalyticWorkspace& ws) {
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

inline CostTerms ScoreWithWorkspace(const Observation& observation, const BodyGeometry& geometry,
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

// One hypothesis, as the fast path's ScoreAnalytic.
inline CostTerms ScoreAnalytic(const Observation& observation, const BodyGeometry& geometry,
                               const LikelihoodOptions& options) {
  AnalyticWorkspace ws;
  return ScoreWithWorkspace(observation, geometry, options, &ws);
}

}  // namespace llctrack::reference
