#include "likelihood/analytic_segments.h"

#include <algorithm>
#include <cmath>
#ifdef __SSE2__
#include <emmintrin.h>
#endif

namespace llctrack::analytic_internal {
namespace {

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

SegmentGrid BucketSegments(SegmentScratch* ws) {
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
double NearestInCell(const SegmentGrid& grid, const SegmentScratch& ws, double px, double py, int x,
                     int y, double best2) {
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

}  // namespace

// Mean truncated distance from the observed edge pixels to the segments.
// Per pixel: the min of T^2 and the squared distance to every segment within
// T of it, the value a search of all segments gives. The cells are searched
// in rings around the pixel's own: a midpoint in ring r >= 1 is more than
// (r - 1) cells from the pixel, so its segment more than that minus the
// reach, and the search stops at the first ring that cannot beat the best.
double MeanObservationToModel(const Observation& observation, SegmentScratch* ws) {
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

}  // namespace llctrack::analytic_internal
