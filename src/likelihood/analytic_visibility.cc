#include "likelihood/analytic_visibility.h"

#include <algorithm>
#include <cmath>
#ifdef __SSE2__
#include <emmintrin.h>
#endif

namespace llctrack::analytic_internal {
namespace {

// The probe offsets of HiddenInUnion: kHiddenDepthPx (cos, sin) of k 2 pi / 8.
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

}  // namespace

int FirstProbe(const Eigen::Vector2d& inward) {
  // The octant of -inward: tan(pi / 8) splits the axis and diagonal directions.
  constexpr double kTanPiOver8 = 0.41421356237309503;
  const double x = -inward.x(), y = -inward.y();
  if (x == 0.0 && y == 0.0) return 0;
  const double ax = std::abs(x), ay = std::abs(y);
  if (ay <= kTanPiOver8 * ax) return x > 0.0 ? 0 : 4;
  if (ax <= kTanPiOver8 * ay) return y > 0.0 ? 2 : 6;
  if (x > 0.0) return y > 0.0 ? 1 : 7;
  return y > 0.0 ? 3 : 5;
}

namespace {

// The probes in the order HiddenInUnion tries them, from the first: the
// nearest directions first. Every probe is tried until one is uncovered, so
// the order changes the time taken, not the outcome.
constexpr int kProbeOrder[kProbes] = {0, 1, 7, 2, 6, 3, 5, 4};

// The edge table of every outline with 3 or more vertices (smaller ones have
// no inside: they keep an empty range and CoveredBy asks the exact rule).
void BuildOutlineEdges(VisibilityScratch* ws) {
  OutlineEdges& edges = ws->edges;
  edges.Clear();
  for (size_t o = 0; o < ws->num_outlines; ++o) {
    edges.begin.push_back(static_cast<int>(edges.ax.size()));
    const std::vector<Eigen::Vector2d>& polygon = ws->outlines[o].polygon_px;
    const size_t n = polygon.size();
    double extent = 0.0;
    for (const Eigen::Vector2d& v : polygon) extent = std::max(extent, v.cwiseAbs().maxCoeff());
    edges.margin.push_back(1e-9 * (1.0 + extent));
    const CylinderOutline& outline = ws->outlines[o];
    for (double bound :
         {outline.min_px.x() - kHiddenDepthPx, outline.min_px.y() - kHiddenDepthPx,
          outline.max_px.x() + kHiddenDepthPx, outline.max_px.y() + kHiddenDepthPx}) {
      edges.probe_box.push_back(bound);
    }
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

bool InsideImage(const Eigen::Vector2d& p, int width, int height) {
  return p.x() >= -0.5 && p.x() < width - 0.5 && p.y() >= -0.5 && p.y() < height - 0.5;
}

// SignedDistanceInside(outline o, p) > kHiddenDepthPx, decided exactly: for
// a polygon that is its minimum line distance when no line distance is
// negative, and <= 0 otherwise, so it holds iff every line distance exceeds
// the depth; the first one that does not ends the test.
// Line distance of (px, py) to edge i: Cross(e_i, p - a_i) / |e_i| as
// SignedDistanceInside forms it, one edge or (SSE2) two at a time.
double LineDistance(const OutlineEdges& e, int i, double px, double py) {
  const double dx = px - e.ax[i], dy = py - e.ay[i];
  return (e.ex[i] * dy - e.ey[i] * dx) / e.norm[i];
}
#ifdef __SSE2__
__m128d LineDistances2(const OutlineEdges& e, int i, __m128d px, __m128d py) {
  const __m128d dx = _mm_sub_pd(px, _mm_loadu_pd(&e.ax[i]));
  const __m128d dy = _mm_sub_pd(py, _mm_loadu_pd(&e.ay[i]));
  return _mm_div_pd(
      _mm_sub_pd(_mm_mul_pd(_mm_loadu_pd(&e.ex[i]), dy), _mm_mul_pd(_mm_loadu_pd(&e.ey[i]), dx)),
      _mm_loadu_pd(&e.norm[i]));
}
#endif

// Scans edges [from, to) for the first whose line distance ld makes
// stop(ld) true (and returns it, else -1), or-ing below_zero(ld) into
// *negative. Pairs are tested together, so "first" is first in pairs.
template <bool kTrackNegative>
int ScanEdges(const OutlineEdges& e, int from, int to, double px, double py, double stop_below,
              bool stop_unless_above, bool* negative) {
  int i = from;
#ifdef __SSE2__
  const __m128d x = _mm_set1_pd(px), y = _mm_set1_pd(py), limit = _mm_set1_pd(stop_below);
  for (; i + 2 <= to; i += 2) {
    const __m128d ld = LineDistances2(e, i, x, y);
    const int stop =
        _mm_movemask_pd(stop_unless_above ? _mm_cmpngt_pd(ld, limit) : _mm_cmplt_pd(ld, limit));
    if (stop != 0) return (stop & 1) ? i : i + 1;
    if (kTrackNegative && _mm_movemask_pd(_mm_cmplt_pd(ld, _mm_setzero_pd())) != 0) {
      *negative = true;
    }
  }
#endif
  for (; i < to; ++i) {
    const double ld = LineDistance(e, i, px, py);
    if (stop_unless_above ? !(ld > stop_below) : ld < stop_below) return i;
    if (kTrackNegative && ld < 0.0) *negative = true;
  }
  return -1;
}

// SignedDistanceInside(outline o, p) > kHiddenDepthPx, decided exactly: for
// a polygon that is its minimum line distance when no line distance is
// negative, and <= 0 otherwise, so it holds iff every line distance exceeds
// the depth; the first one that does not ends the test (the scan starts at
// the edge that ended the last one).
bool DeeperThanHiddenDepth(OutlineEdges* edges, int o, const Eigen::Vector2d& p) {
  const int begin = edges->begin[o], end = edges->begin[o + 1];
  if (begin == end) return false;  // a point or segment: no inside
  const int start = edges->hint[o];
  int failed = ScanEdges<false>(*edges, start, end, p.x(), p.y(), kHiddenDepthPx, true, nullptr);
  if (failed < 0) {
    failed = ScanEdges<false>(*edges, begin, start, p.x(), p.y(), kHiddenDepthPx, true, nullptr);
  }
  if (failed < 0) return true;
  edges->hint[o] = failed;
  return false;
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
  int rejected = ScanEdges<true>(edges, start, end, p.x(), p.y(), -margin, false, &outside);
  if (rejected < 0) {
    rejected = ScanEdges<true>(edges, begin, start, p.x(), p.y(), -margin, false, &outside);
  }
  if (rejected >= 0) {
    edges_out->hint[o] = rejected;
    return false;
  }
  return !outside || SignedDistanceInside(outline.polygon_px, p) >= 0.0;
}

// Whether the point lies at least kHiddenDepthPx inside the union of the
// parts (header, step 3): deep inside one other part, or every probe point
// around it inside some part (its own included: a point on its own outline
// has its inner side covered by itself). The probes catch points covered by
// two other parts together, near neither part's own boundary.
bool HiddenInUnion(const Eigen::Vector2d& p, int owner, int first_probe, VisibilityScratch* ws) {
  std::vector<int>* candidates = &ws->candidates;
  candidates->clear();
  for (size_t o = 0; o < ws->num_outlines; ++o) {
    if (static_cast<int>(o) == owner) continue;
    const double* box = &ws->edges.probe_box[4 * o];
    if (p.x() < box[0] || p.y() < box[1] || p.x() > box[2] || p.y() > box[3]) {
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

}  // namespace

void MarkVisible(const std::vector<CylinderOutline>& outlines, size_t num_outlines,
                 const std::vector<Eigen::Vector2d>& pinhole,
                 const std::vector<Eigen::Vector2d>& pixel, const std::vector<int>& owner,
                 const std::vector<int>& first_probe, int width, int height,
                 VisibilityScratch* scratch, std::vector<char>* visible) {
  scratch->outlines = outlines.data();
  scratch->num_outlines = num_outlines;
  BuildOutlineEdges(scratch);
  const size_t count = pinhole.size();
  visible->assign(count, 0);
  for (size_t s = 0; s < count; ++s) {
    if (!InsideImage(pixel[s], width, height)) continue;
    (*visible)[s] = HiddenInUnion(pinhole[s], owner[s], first_probe[s], scratch) ? 0 : 1;
  }
}

}  // namespace llctrack::analytic_internal
