#include "llctrack/likelihood/analytic_likelihood.h"

#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#ifdef __SSE2__
#include <emmintrin.h>
#endif

#include "likelihood/parallel_for.h"
#include "llctrack/likelihood/cylinder_outline.h"
#include "llctrack/util/error.h"

namespace llctrack {
// The workspace types, outside the anonymous namespace because
// AnalyticLikelihood::Workspaces derives from one.
namespace analytic_internal {

struct Segment {
  Eigen::Vector2d a;
  Eigen::Vector2d b;
};

// Segments between consecutive visible samples sorted by grid cell, as
// structure of arrays for SegmentDistance2: `a`, `ab` = b - a and |ab|^2;
// per cell the bounding box of its segments (min x, min y, max x, max y).
struct SortedSegments {
  std::vector<double> ax, ay, abx, aby, length2;
  std::vector<double> cell_box;
};

// Every outline's edges (structure of arrays) for the visibility test: the
// line distance of p to edge i is Cross(e_i, p - a_i) / |e_i|, formed as
// SignedDistanceInside forms it.
struct OutlineEdges {
  std::vector<double> ax, ay, ex, ey, norm;
  std::vector<int> begin;      // per outline: first edge (+ one past the end)
  std::vector<double> margin;  // per outline: rounding margin (pixels), see CoveredBy
  // Per outline: the edge that last decided a test, where the next test
  // starts (neighbouring samples tend to be decided by the same edge). Only
  // the order of the edges changes; the tests' outcomes cannot.
  std::vector<int> hint;
  void Clear() {
    ax.clear(), ay.clear(), ex.clear(), ey.clear(), norm.clear(), begin.clear(), margin.clear();
    hint.clear();
  }
};

// Scratch for one hypothesis; reused per thread, so that the hot loop does
// not allocate once the buffers have grown.
struct AnalyticWorkspace {
  CylinderOutlineScratch outline_scratch;
  std::vector<CylinderOutline> outlines;  // the first num_outlines are this hypothesis's
  size_t num_outlines = 0;
  OutlineEdges edges;
  std::vector<Eigen::Vector2d> pinhole;  // per sample, undistorted (for occlusion)
  std::vector<Eigen::Vector2d> pixel;    // per sample, distorted, on the outline
  std::vector<Eigen::Vector2d> scored;   // per sample, `pixel` moved onto the edge band
  std::vector<int> owner;                // per sample, index into outlines
  std::vector<int> first_probe;          // per sample, the probe nearest its outward normal
  std::vector<int> chain_begin;          // per outline: first sample (+ one past the end)
  std::vector<char> visible;
  std::vector<int> candidates;
  std::vector<Segment> segments;
  std::vector<int> cell_start;
  std::vector<int> cell_fill;
  SortedSegments sorted;
  std::vector<int> cell_of_segment;
  cv::Mat silhouette_mask;
  cv::Mat silhouette_both;
  std::vector<cv::Point> polygon;
};

}  // namespace analytic_internal

struct AnalyticLikelihood::Workspaces
    : tbb::enumerable_thread_specific<analytic_internal::AnalyticWorkspace> {};

namespace {

using analytic_internal::AnalyticWorkspace;
using analytic_internal::OutlineEdges;
using analytic_internal::Segment;
using analytic_internal::SortedSegments;

// A sample deeper than this inside another part's outline is hidden (header, step 3).
constexpr double kHiddenDepthPx = 0.5;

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

// The edge table of every outline with 3 or more vertices (smaller ones have
// no inside: they keep an empty range and CoveredBy asks the exact rule).
void BuildOutlineEdges(AnalyticWorkspace* ws) {
  OutlineEdges& edges = ws->edges;
  edges.Clear();
  for (size_t o = 0; o < ws->num_outlines; ++o) {
    edges.begin.push_back(static_cast<int>(edges.ax.size()));
    const std::vector<Eigen::Vector2d>& polygon = ws->outlines[o].polygon_px;
    const size_t n = polygon.size();
    double extent = 0.0;
    for (const Eigen::Vector2d& v : polygon) extent = std::max(extent, v.cwiseAbs().maxCoeff());
    edges.margin.push_back(1e-9 * (1.0 + extent));
    edges.hint.push_back(static_cast<int>(edges.ax.size()));
    if (n < 3) continue;
    for (size_t i = 0; i < n; ++i) {
      const Eigen::Vector2d& a = polygon[i];
      const Eigen::Vector2d edge = polygon[(i + 1) % n] - a;
      edges.ax.push_back(a.x());
      edges.ay.push_back(a.y());
      edges.ex.push_back(edge.x());
      edges.ey.push_back(edge.y());
      edges.norm.push_back(edge.norm());
    }
  }
  edges.begin.push_back(static_cast<int>(edges.ax.size()));
}

// The probe offsets of HiddenInUnion: kHiddenDepthPx (cos, sin) of k 2 pi / 8.
constexpr int kProbes = 8;
struct ProbeOffsets {
  Eigen::Vector2d offset[kProbes];
  ProbeOffsets() {
    for (int k = 0; k < kProbes; ++k) {
      const double angle = 2.0 * M_PI * k / kProbes;
      offset[k] = kHiddenDepthPx * Eigen::Vector2d(std::cos(angle), std::sin(angle));
    }
  }
};
const ProbeOffsets& Probes() {
  static const ProbeOffsets probes;
  return probes;
}

// The probe whose direction k 2 pi / 8 is nearest the outward normal (-inward):
// for a sample on the union's boundary that probe is the one left uncovered,
// so HiddenInUnion tries it first. 0 when there is no normal.
int FirstProbe(const Eigen::Vector2d& inward) {
  if (inward.isZero()) return 0;
  const double angle = std::atan2(-inward.y(), -inward.x());
  return static_cast<int>(std::lround(angle / (2.0 * M_PI / kProbes)) + kProbes) % kProbes;
}

// The probes in the order HiddenInUnion tries them, from the first: the
// nearest directions first. Every probe is tried until one is uncovered, so
// the order changes the time taken, not the outcome.
constexpr int kProbeOrder[kProbes] = {0, 1, 7, 2, 6, 3, 5, 4};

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
      const int first_probe = FirstProbe(inward);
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

bool InsideImage(const Eigen::Vector2d& p, int width, int height) {
  return p.x() >= -0.5 && p.x() < width - 0.5 && p.y() >= -0.5 && p.y() < height - 0.5;
}

// SignedDistanceInside(outline o, p) > kHiddenDepthPx, decided exactly: for
// a polygon that is its minimum line distance when no line distance is
// negative, and <= 0 otherwise, so it holds iff every line distance exceeds
// the depth; the first one that does not ends the test.
bool DeeperThanHiddenDepth(OutlineEdges* edges, int o, const Eigen::Vector2d& p) {
  const int begin = edges->begin[o], end = edges->begin[o + 1];
  if (begin == end) return false;  // a point or segment: no inside
  const int start = edges->hint[o];
  for (int k = 0, i = start; k < end - begin; ++k, i = i + 1 == end ? begin : i + 1) {
    const double dx = p.x() - edges->ax[i], dy = p.y() - edges->ay[i];
    if (!((edges->ex[i] * dy - edges->ey[i] * dx) / edges->norm[i] > kHiddenDepthPx)) {
      edges->hint[o] = i;
      return false;
    }
  }
  return true;
}

// SignedDistanceInside(outline o, p) >= 0, decided exactly. Inside (no
// negative line distance): true. Outside it is minus the distance to the
// boundary, >= 0 only when that distance rounds to 0, which cannot happen
// farther than the rounding margin from the polygon (1e-9 of the
// coordinates' magnitude, far above the ~1e-15 relative rounding of the line
// distances): such points are rejected at once, and the rare point within
// the margin outside gets the exact rule itself.
bool CoveredBy(OutlineEdges* edges_out, const CylinderOutline& outline, int o,
               const Eigen::Vector2d& p) {
  const OutlineEdges& edges = *edges_out;
  const int begin = edges.begin[o], end = edges.begin[o + 1];
  if (begin == end) return SignedDistanceInside(outline.polygon_px, p) >= 0.0;
  const double margin = edges.margin[o] + 1e-9 * p.cwiseAbs().maxCoeff();
  if ((p.array() < outline.min_px.array() - margin).any() ||
      (p.array() > outline.max_px.array() + margin).any()) {
    return false;
  }
  bool outside = false;
  const int start = edges.hint[o];
  for (int k = 0, i = start; k < end - begin; ++k, i = i + 1 == end ? begin : i + 1) {
    const double dx = p.x() - edges.ax[i], dy = p.y() - edges.ay[i];
    const double line_distance = (edges.ex[i] * dy - edges.ey[i] * dx) / edges.norm[i];
    if (line_distance < -margin) {
      edges_out->hint[o] = i;
      return false;
    }
    if (line_distance < 0.0) outside = true;
  }
  return !outside || SignedDistanceInside(outline.polygon_px, p) >= 0.0;
}

// Whether the point lies at least kHiddenDepthPx inside the union of the
// parts (header, step 3): deep inside one other part, or every probe point
// around it inside some part (its own included: a point on its own outline
// has its inner side covered by itself). The probes catch points covered by
// two other parts together, near neither part's own boundary.
bool HiddenInUnion(const Eigen::Vector2d& p, int owner, int first_probe, AnalyticWorkspace* ws) {
  std::vector<int>* candidates = &ws->candidates;
  candidates->clear();
  for (size_t o = 0; o < ws->num_outlines; ++o) {
    if (static_cast<int>(o) == owner) continue;
    const CylinderOutline& other = ws->outlines[o];
    if ((p.array() < other.min_px.array() - kHiddenDepthPx).any() ||
        (p.array() > other.max_px.array() + kHiddenDepthPx).any()) {
      continue;  // too far to cover any probe
    }
    if (DeeperThanHiddenDepth(&ws->edges, static_cast<int>(o), p)) return true;
    candidates->push_back(static_cast<int>(o));
  }
  if (candidates->empty()) return false;
  candidates->push_back(owner);
  const ProbeOffsets& probes = Probes();
  for (int k : kProbeOrder) {
    const Eigen::Vector2d probe = p + probes.offset[(first_probe + k) % kProbes];
    bool covered = false;
    for (int o : *candidates) {
      if (CoveredBy(&ws->edges, ws->outlines[o], o, probe)) {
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
  BuildOutlineEdges(ws);
  const size_t count = ws->pinhole.size();
  ws->visible.assign(count, 0);
  for (size_t s = 0; s < count; ++s) {
    if (!InsideImage(ws->pixel[s], width, height)) continue;
    ws->visible[s] = HiddenInUnion(ws->pinhole[s], ws->owner[s], ws->first_probe[s], ws) ? 0 : 1;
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

// Squared distance from (px, py) to segment i: the exact arithmetic of
//   t = |ab|^2 > 0 ? clamp((p - a).ab / |ab|^2, 0, 1) : 0,  |a + t ab - p|^2.
double SegmentDistance2(double px, double py, const SortedSegments& s, int i) {
  const double length2 = s.length2[i];
  const double t =
      length2 > 0.0
          ? std::clamp(((px - s.ax[i]) * s.abx[i] + (py - s.ay[i]) * s.aby[i]) / length2, 0.0, 1.0)
          : 0.0;
  const double rx = (s.ax[i] + t * s.abx[i]) - px;
  const double ry = (s.ay[i] + t * s.aby[i]) - py;
  return rx * rx + ry * ry;
}

// min(best2, SegmentDistance2 over segments [begin, end)), two at a time
// with SSE2 where available. The same arithmetic lane by lane: a zero-length
// segment's 0 / 0 is NaN, which max(NaN, 0) turns into t = 0 as above, and
// clamp's signed zero cannot change a square. The min of a set does not
// depend on the order it is taken in.
double NearestInRange(const SortedSegments& s, int begin, int end, double px, double py,
                      double best2) {
  int i = begin;
#ifdef __SSE2__
  if (end - begin >= 2) {
    const __m128d x = _mm_set1_pd(px), y = _mm_set1_pd(py);
    const __m128d zero = _mm_setzero_pd(), one = _mm_set1_pd(1.0);
    __m128d best = _mm_set1_pd(best2);
    for (; i + 2 <= end; i += 2) {
      const __m128d ax = _mm_loadu_pd(&s.ax[i]), ay = _mm_loadu_pd(&s.ay[i]);
      const __m128d abx = _mm_loadu_pd(&s.abx[i]), aby = _mm_loadu_pd(&s.aby[i]);
      const __m128d dot =
          _mm_add_pd(_mm_mul_pd(_mm_sub_pd(x, ax), abx), _mm_mul_pd(_mm_sub_pd(y, ay), aby));
      const __m128d t =
          _mm_min_pd(_mm_max_pd(_mm_div_pd(dot, _mm_loadu_pd(&s.length2[i])), zero), one);
      const __m128d rx = _mm_sub_pd(_mm_add_pd(ax, _mm_mul_pd(t, abx)), x);
      const __m128d ry = _mm_sub_pd(_mm_add_pd(ay, _mm_mul_pd(t, aby)), y);
      best = _mm_min_pd(_mm_add_pd(_mm_mul_pd(rx, rx), _mm_mul_pd(ry, ry)), best);
    }
    double lanes[2];
    _mm_storeu_pd(lanes, best);
    best2 = std::min(best2, std::min(lanes[0], lanes[1]));
  }
#endif
  for (; i < end; ++i) best2 = std::min(best2, SegmentDistance2(px, py, s, i));
  return best2;
}

// The segments bucketed by the cell of their midpoint on a fine grid
// (origin at the lowest midpoint, cells kCellPx wide).
struct SegmentGrid {
  static constexpr double kCellPx = 4.0;
  double origin_x = 0.0, origin_y = 0.0;
  int width = 0, height = 0;
  // Half the longest segment plus a rounding margin: a segment is no nearer
  // to a point than its midpoint's distance minus this.
  double reach = 0.0;

  int CellX(double x) const { return static_cast<int>(std::floor((x - origin_x) / kCellPx)); }
  int CellY(double y) const { return static_cast<int>(std::floor((y - origin_y) / kCellPx)); }
};

SegmentGrid BucketSegments(AnalyticWorkspace* ws) {
  SegmentGrid grid;
  double max_x = -INFINITY, max_y = -INFINITY, longest_half = 0.0;
  grid.origin_x = grid.origin_y = INFINITY;
  for (const Segment& segment : ws->segments) {
    const Eigen::Vector2d mid = 0.5 * (segment.a + segment.b);
    grid.origin_x = std::min(grid.origin_x, mid.x());
    grid.origin_y = std::min(grid.origin_y, mid.y());
    max_x = std::max(max_x, mid.x());
    max_y = std::max(max_y, mid.y());
    longest_half = std::max(longest_half, 0.5 * (segment.b - segment.a).norm());
  }
  grid.reach = longest_half + 1e-6;
  grid.width = grid.CellX(max_x) + 1;
  grid.height = grid.CellY(max_y) + 1;
  // Counting sort by cell.
  ws->cell_start.assign(grid.width * grid.height + 1, 0);
  ws->cell_of_segment.resize(ws->segments.size());
  for (size_t i = 0; i < ws->segments.size(); ++i) {
    const Eigen::Vector2d mid = 0.5 * (ws->segments[i].a + ws->segments[i].b);
    const int c = std::min(grid.CellY(mid.y()), grid.height - 1) * grid.width +
                  std::min(grid.CellX(mid.x()), grid.width - 1);
    ws->cell_of_segment[i] = c;
    ++ws->cell_start[c + 1];
  }
  for (size_t c = 1; c < ws->cell_start.size(); ++c) ws->cell_start[c] += ws->cell_start[c - 1];
  ws->cell_fill.assign(ws->cell_start.begin(), ws->cell_start.end() - 1);
  SortedSegments& sorted = ws->sorted;
  const size_t count = ws->segments.size();
  sorted.ax.resize(count), sorted.ay.resize(count), sorted.abx.resize(count);
  sorted.aby.resize(count), sorted.length2.resize(count);
  sorted.cell_box.resize(4 * static_cast<size_t>(grid.width * grid.height));
  for (size_t c = 0; c < sorted.cell_box.size(); c += 4) {
    sorted.cell_box[c] = sorted.cell_box[c + 1] = INFINITY;
    sorted.cell_box[c + 2] = sorted.cell_box[c + 3] = -INFINITY;
  }
  for (size_t i = 0; i < count; ++i) {
    const Segment& segment = ws->segments[i];
    const int cell = ws->cell_of_segment[i];
    const int k = ws->cell_fill[cell]++;
    const Eigen::Vector2d ab = segment.b - segment.a;
    sorted.ax[k] = segment.a.x(), sorted.ay[k] = segment.a.y();
    sorted.abx[k] = ab.x(), sorted.aby[k] = ab.y();
    sorted.length2[k] = ab.squaredNorm();
    double* box = &sorted.cell_box[4 * cell];
    box[0] = std::min({box[0], segment.a.x(), segment.b.x()});
    box[1] = std::min({box[1], segment.a.y(), segment.b.y()});
    box[2] = std::max({box[2], segment.a.x(), segment.b.x()});
    box[3] = std::max({box[3], segment.a.y(), segment.b.y()});
  }
  return grid;
}

// min(best2, squared distance to every segment in cell (x, y)); cells off
// the grid hold none.
// A cell whose segments' bounding box is farther than the best so far (with
// a margin far above the rounding of the squared distances) is skipped.
double NearestInCell(const SegmentGrid& grid, const AnalyticWorkspace& ws, double px, double py,
                     int x, int y, double best2) {
  if (x < 0 || y < 0 || x >= grid.width || y >= grid.height) return best2;
  const int cell = y * grid.width + x;
  const int begin = ws.cell_start[cell], end = ws.cell_start[cell + 1];
  if (begin == end) return best2;
  const double* box = &ws.sorted.cell_box[4 * cell];
  const double dx = std::max({box[0] - px, 0.0, px - box[2]});
  const double dy = std::max({box[1] - py, 0.0, py - box[3]});
  if (dx * dx + dy * dy > best2 * (1.0 + 1e-9) + 1e-9) return best2;
  return NearestInRange(ws.sorted, begin, end, px, py, best2);
}

// Mean truncated distance from the observed edge pixels to the segments.
// Per pixel: the min of T^2 and the squared distance to every segment within
// T of it, the value a search of all segments gives. The cells are searched
// in rings around the pixel's own: a midpoint in ring r >= 1 is more than
// (r - 1) cells from the pixel, so its segment more than that minus the
// reach, and the search stops at the first ring that cannot beat the best.
double MeanObservationToModel(const Observation& observation, AnalyticWorkspace* ws) {
  const double truncation = observation.truncation_px;
  if (observation.edge_points.empty() || ws->segments.empty()) return truncation;
  const SegmentGrid grid = BucketSegments(ws);
  const double truncation2 = truncation * truncation;
  double sum = 0.0;
  for (const cv::Point& q : observation.edge_points) {
    const double px = q.x, py = q.y;
    const int cx = grid.CellX(px), cy = grid.CellY(py);
    double best2 = NearestInCell(grid, *ws, px, py, cx, cy, truncation2);
    for (int r = 1;; ++r) {
      const double bound = (r - 1) * SegmentGrid::kCellPx - grid.reach;
      if (bound > 0.0 && bound * bound >= best2) break;
      if (cx - r < 0 && cx + r >= grid.width && cy - r < 0 && cy + r >= grid.height) {
        break;  // the rings so far covered the whole grid
      }
      for (int x = cx - r; x <= cx + r; ++x) {  // top and bottom rows
        best2 = NearestInCell(grid, *ws, px, py, x, cy - r, best2);
        best2 = NearestInCell(grid, *ws, px, py, x, cy + r, best2);
      }
      for (int y = cy - r + 1; y <= cy + r - 1; ++y) {  // left and right columns
        best2 = NearestInCell(grid, *ws, px, py, cx - r, y, best2);
        best2 = NearestInCell(grid, *ws, px, py, cx + r, y, best2);
      }
    }
    sum += std::sqrt(best2);
  }
  return sum / observation.edge_points.size();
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
  terms.obs_to_model = MeanObservationToModel(observation, ws);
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
}

AnalyticLikelihood::~AnalyticLikelihood() = default;

void AnalyticLikelihood::Score(const Observation& observation,
                               const std::vector<BodyGeometry>& batch,
                               std::vector<CostTerms>* costs) {
  costs->assign(batch.size(), CostTerms());
  parallel_->Run(batch.size(), /*grain=*/4, [&](size_t begin, size_t end) {
    AnalyticWorkspace& ws = workspaces_->local();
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
