#include "likelihood/analytic_fast.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#ifdef __SSE2__
#include <emmintrin.h>
#endif

#include "llctrack/likelihood/cylinder_outline.h"

namespace llctrack::analytic_fast {
namespace {

// Steps per side are capped so that a part grazing the camera plane cannot
// ask for an unbounded count (only the in-image range is generated anyway).
constexpr double kMaxSteps = 1e8;

void ClearWorkspace(FastWorkspace* ws) {
  ws->num_parts = 0;
  ws->num_samples = 0;
  ws->num_segments = 0;
  ws->runs.clear();
}

// Grows (never shrinks) a set of buffers to at least `size` elements.
template <typename T>
void Reserve(size_t size, std::initializer_list<std::vector<T>*> buffers) {
  for (std::vector<T>* v : buffers) {
    if (v->size() < size) v->resize(size);
  }
}

// A box holding every point of the hide quad {nx[k] x + ny[k] y + c[k] >= 0,
// k = 0..3}: the box of the 4 intersections of consecutive lines when each
// lies on the inner side of the other two lines (a bounded convex quad),
// else the whole plane (a strongly tapered part's long sides can meet).
void HideBox(const double* nx, const double* ny, const double* c, double* min_x, double* max_x,
             double* min_y, double* max_y) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  *min_x = *min_y = kInf;
  *max_x = *max_y = -kInf;
  for (int k = 0; k < 4; ++k) {
    const int a = (k + 3) % 4, b = k;
    const double det = nx[a] * ny[b] - ny[a] * nx[b];
    const double x = (-c[a] * ny[b] + c[b] * ny[a]) / det;
    const double y = (-c[b] * nx[a] + c[a] * nx[b]) / det;
    bool inside = std::abs(det) > 1e-9 && std::isfinite(x) && std::isfinite(y);
    for (int o : {(k + 1) % 4, (k + 2) % 4})
      inside = inside && nx[o] * x + ny[o] * y + c[o] >= -1e-6;
    if (!inside) {
      *min_x = *min_y = -kInf;
      *max_x = *max_y = kInf;
      return;
    }
    *min_x = std::min(*min_x, x), *max_x = std::max(*max_x, x);
    *min_y = std::min(*min_y, y), *max_y = std::max(*max_y, y);
  }
}

// Step 1: the trapezoid of each part in front of the camera, with its hide
// quad's lines and box.
void ProjectTrapezoids(const Camera& camera, const BodyGeometry& geometry, FastWorkspace* ws) {
  const size_t max_parts = geometry.parts.size();
  Reserve<double>(4 * max_parts, {&ws->corner_x, &ws->corner_y, &ws->line_nx, &ws->line_ny,
                                  &ws->line_c, &ws->fill_c});
  Reserve<double>(max_parts, {&ws->box_min_x, &ws->box_max_x, &ws->box_min_y, &ws->box_max_y});
  const double fx = camera.K(0, 0), skew = camera.K(0, 1), cx = camera.K(0, 2);
  const double fy = camera.K(1, 1), cy = camera.K(1, 2);
  int p = 0;
  for (const TaperedCylinder& part : geometry.parts) {
    const Eigen::Vector3d c0 = camera.R * part.start_mm + camera.t;
    const Eigen::Vector3d c1 = camera.R * part.end_mm + camera.t;
    if (!(c0.z() >= kMinDepthMm) || !(c1.z() >= kMinDepthMm)) continue;
    const double p0x = (fx * c0.x() + skew * c0.y()) / c0.z() + cx;
    const double p0y = fy * c0.y() / c0.z() + cy;
    const double p1x = (fx * c1.x() + skew * c1.y()) / c1.z() + cx;
    const double p1y = fy * c1.y() / c1.z() + cy;
    const double ax = p1x - p0x, ay = p1y - p0y;
    const double length = std::sqrt(ax * ax + ay * ay);
    if (!(length >= kMinAxisPx)) continue;
    const double r0 = std::max(0.0, fx * part.start_radius_mm / c0.z());
    const double r1 = std::max(0.0, fx * part.end_radius_mm / c1.z());
    const double ux = ax / length, uy = ay / length;
    const double nx = -uy, ny = ux;
    double* cxs = &ws->corner_x[4 * p];
    double* cys = &ws->corner_y[4 * p];
    cxs[0] = p0x - r0 * nx, cxs[1] = p1x - r1 * nx, cxs[2] = p1x + r1 * nx, cxs[3] = p0x + r0 * nx;
    cys[0] = p0y - r0 * ny, cys[1] = p1y - r1 * ny, cys[2] = p1y + r1 * ny, cys[3] = p0y + r0 * ny;
    // Inward unit normals: perp(d) / |d| for the long sides (A->B, C->D);
    // -u at the p1 end (B->C) and +u at the p0 end (D->A), set directly so a
    // zero radius still has its line.
    double* mx = &ws->line_nx[4 * p];
    double* my = &ws->line_ny[4 * p];
    for (int k : {0, 2}) {
      const double dx = cxs[(k + 1) % 4] - cxs[k], dy = cys[(k + 1) % 4] - cys[k];
      const double norm = std::sqrt(dx * dx + dy * dy);
      mx[k] = -dy / norm;
      my[k] = dx / norm;
    }
    mx[1] = -ux, my[1] = -uy;
    mx[3] = ux, my[3] = uy;
    const double push[4] = {0.0, r1, 0.0, r0};
    for (int k = 0; k < 4; ++k) {
      const double c = -(mx[k] * cxs[k] + my[k] * cys[k]);
      ws->fill_c[4 * p + k] = c;
      ws->line_c[4 * p + k] = c + push[k];
    }
    HideBox(&ws->line_nx[4 * p], &ws->line_ny[4 * p], &ws->line_c[4 * p], &ws->box_min_x[p],
            &ws->box_max_x[p], &ws->box_min_y[p], &ws->box_max_y[p]);
    ++p;
  }
  ws->num_parts = p;
}

// The range [lo, hi] of t in [0, 1] where start + t * delta lies in [0, limit].
void ClipRange(double start, double delta, double limit, double* lo, double* hi) {
  if (delta == 0.0) {
    if (!(start >= 0.0 && start <= limit)) *hi = -1.0;
    return;
  }
  double t0 = (0.0 - start) / delta, t1 = (limit - start) / delta;
  if (t0 > t1) std::swap(t0, t1);
  *lo = std::max(*lo, t0);
  *hi = std::min(*hi, t1);
}

// Step 2: samples of every side, only over (a step beyond) the side's range
// inside the image: samples outside it are never visible. Each side's
// generated samples are one run of consecutive chain positions; a run links
// to the part's next generated sample only when no sample between them was
// skipped.
void PlanRuns(int width, int height, double step_px, FastWorkspace* ws) {
  std::vector<FastWorkspace::Run>& runs = ws->runs;
  int total_samples = 0;
  for (int p = 0; p < ws->num_parts; ++p) {
    const double* cx = &ws->corner_x[4 * p];
    const double* cy = &ws->corner_y[4 * p];
    int64_t steps[4];
    int64_t total = 0;
    for (int k = 0; k < 4; ++k) {
      const double dx = cx[(k + 1) % 4] - cx[k], dy = cy[(k + 1) % 4] - cy[k];
      const double length = std::sqrt(dx * dx + dy * dy);
      steps[k] = length < 1e-12 ? 0
                                : static_cast<int64_t>(std::min(
                                      kMaxSteps, std::max(1.0, std::ceil(length / step_px))));
      total += steps[k];
    }
    const size_t first_run = runs.size();
    int64_t chain_offset = 0, first_chain = 0, last_chain = 0;
    for (int k = 0; k < 4; ++k) {
      if (steps[k] == 0) continue;
      double lo = 0.0, hi = 1.0;
      ClipRange(cx[k], cx[(k + 1) % 4] - cx[k], width - 1.0, &lo, &hi);
      ClipRange(cy[k], cy[(k + 1) % 4] - cy[k], height - 1.0, &lo, &hi);
      if (lo <= hi) {
        const double n = static_cast<double>(steps[k]);
        // lo, hi in [0, 1]: truncation is floor; one step beyond either end
        // (and two past hi's truncation) keeps every in-image sample.
        const int64_t s_lo = std::max<int64_t>(0, static_cast<int64_t>(lo * n) - 1);
        const int64_t s_hi = std::min<int64_t>(steps[k] - 1, static_cast<int64_t>(hi * n) + 2);
        if (runs.size() == first_run) {
          first_chain = chain_offset + s_lo;
        } else {
          runs.back().links_next = (last_chain + 1) % total == chain_offset + s_lo;
        }
        last_chain = chain_offset + s_hi;
        FastWorkspace::Run run;
        run.part = p;
        run.side = 4 * p + k;
        run.begin = total_samples;
        run.end = total_samples + static_cast<int>(s_hi - s_lo + 1);
        run.first_step = static_cast<int>(s_lo);
        run.steps = static_cast<int>(steps[k]);
        run.next = 0;
        run.links_next = false;
        total_samples = run.end;
        runs.push_back(run);
      }
      chain_offset += steps[k];
    }
    if (runs.size() == first_run) continue;
    // The chain is closed: the last run links to the first, unless the
    // part's only generated sample would follow itself.
    FastWorkspace::Run& last = runs.back();
    last.links_next = (last_chain + 1) % total == first_chain &&
                      !(runs.size() == first_run + 1 && last.end - last.begin == 1);
    for (size_t r = first_run; r < runs.size(); ++r) {
      runs[r].next = r + 1 < runs.size() ? runs[r + 1].begin : runs[first_run].begin;
    }
  }
  ws->num_samples = total_samples;
}

void SampleSides(int width, int height, double step_px, FastWorkspace* ws) {
  PlanRuns(width, height, step_px, ws);
  const size_t count = static_cast<size_t>(ws->num_samples);
  Reserve<double>(count, {&ws->x, &ws->y, &ws->sx, &ws->sy});
  if (ws->visible.size() < count) ws->visible.resize(count);
  for (const FastWorkspace::Run& run : ws->runs) {
    const int k = run.side % 4, p = run.part;
    const double x0 = ws->corner_x[4 * p + k], y0 = ws->corner_y[4 * p + k];
    const double dx = ws->corner_x[4 * p + (k + 1) % 4] - x0;
    const double dy = ws->corner_y[4 * p + (k + 1) % 4] - y0;
    const double n = static_cast<double>(run.steps);
    const double mx = ws->line_nx[run.side], my = ws->line_ny[run.side];
    const double band = 0.5 * std::max(std::abs(mx), std::abs(my));
    double* x = ws->x.data() + run.begin;
    double* y = ws->y.data() + run.begin;
    double* sx = ws->sx.data() + run.begin;
    double* sy = ws->sy.data() + run.begin;
    const int added = run.end - run.begin;
    for (int i = 0; i < added; ++i) {
      const double t = static_cast<double>(run.first_step + i) / n;
      x[i] = x0 + t * dx;
      y[i] = y0 + t * dy;
      sx[i] = x[i] + band * mx;
      sy[i] = y[i] + band * my;
    }
  }
}

// The hide-quad depth of sample s in part j: the smallest of the 4 signed
// distances, taken in side order as (d_k < d ? d_k : d).
double QuadDepth(const FastWorkspace& ws, int j, double x, double y) {
  const double* nx = &ws.line_nx[4 * j];
  const double* ny = &ws.line_ny[4 * j];
  const double* c = &ws.line_c[4 * j];
  double d = nx[0] * x + ny[0] * y + c[0];
  for (int k = 1; k < 4; ++k) {
    const double dk = nx[k] * x + ny[k] * y + c[k];
    d = dk < d ? dk : d;
  }
  return d;
}

// Step 3. A sample is visible when it lies in the image and its depth
// inside the other parts' hide quads (the most over the parts, taken as
// (d > depth ? d : depth) from -inf, of QuadDepth) is below the margin. A run
// is tested only against the parts whose hide-quad box meets the run's own
// box: a sample outside that box has a negative signed distance to some
// side. Two samples at a time with SSE2 where available, the same
// arithmetic lane by lane (min and max return their second operand on NaN,
// as the comparisons do).
void MarkVisible(int width, int height, FastWorkspace* ws) {
  const double* x = ws->x.data();
  const double* y = ws->y.data();
  unsigned char* visible = ws->visible.data();
  // The parts whose hide-quad box meets each part's trapezoid box (which
  // holds its runs' boxes).
  std::vector<int>& near = ws->near_parts;
  std::vector<int>& near_begin = ws->near_begin;
  near.clear();
  near_begin.assign(1, 0);
  for (int i = 0; i < ws->num_parts; ++i) {
    const double* cx = &ws->corner_x[4 * i];
    const double* cy = &ws->corner_y[4 * i];
    const double min_x = std::min({cx[0], cx[1], cx[2], cx[3]});
    const double max_x = std::max({cx[0], cx[1], cx[2], cx[3]});
    const double min_y = std::min({cy[0], cy[1], cy[2], cy[3]});
    const double max_y = std::max({cy[0], cy[1], cy[2], cy[3]});
    for (int j = 0; j < ws->num_parts; ++j) {
      if (j != i && !(ws->box_max_x[j] < min_x || ws->box_min_x[j] > max_x ||
                      ws->box_max_y[j] < min_y || ws->box_min_y[j] > max_y)) {
        near.push_back(j);
      }
    }
    near_begin.push_back(static_cast<int>(near.size()));
  }
  const double right = width - 1.0, bottom = height - 1.0;
  std::vector<int>& tests = ws->run_tests;
  for (const FastWorkspace::Run& run : ws->runs) {
    const int begin = run.begin, end = run.end;
    // Rounded steps are monotone along a side, so the end samples bound it.
    const double min_x = std::min(x[begin], x[end - 1]), max_x = std::max(x[begin], x[end - 1]);
    const double min_y = std::min(y[begin], y[end - 1]), max_y = std::max(y[begin], y[end - 1]);
    tests.clear();
    for (int n = near_begin[run.part]; n < near_begin[run.part + 1]; ++n) {
      const int j = near[n];
      if (!(ws->box_max_x[j] < min_x || ws->box_min_x[j] > max_x || ws->box_max_y[j] < min_y ||
            ws->box_min_y[j] > max_y)) {
        tests.push_back(j);
      }
    }
    const int num_tests = static_cast<int>(tests.size());
    int s = begin;
#ifdef __SSE2__
    {
      const __m128d margin = _mm_set1_pd(kHideMarginPx), zero = _mm_setzero_pd();
      const __m128d vright = _mm_set1_pd(right), vbottom = _mm_set1_pd(bottom);
      for (; s + 2 <= end; s += 2) {
        const __m128d vx = _mm_loadu_pd(x + s), vy = _mm_loadu_pd(y + s);
        __m128d depth = _mm_set1_pd(-std::numeric_limits<double>::infinity());
        for (int t = 0; t < num_tests; ++t) {
          const int j = tests[t];
          const double* nx = &ws->line_nx[4 * j];
          const double* ny = &ws->line_ny[4 * j];
          const double* c = &ws->line_c[4 * j];
          __m128d d = _mm_add_pd(
              _mm_add_pd(_mm_mul_pd(_mm_set1_pd(nx[0]), vx), _mm_mul_pd(_mm_set1_pd(ny[0]), vy)),
              _mm_set1_pd(c[0]));
          for (int k = 1; k < 4; ++k) {
            const __m128d dk = _mm_add_pd(
                _mm_add_pd(_mm_mul_pd(_mm_set1_pd(nx[k]), vx), _mm_mul_pd(_mm_set1_pd(ny[k]), vy)),
                _mm_set1_pd(c[k]));
            d = _mm_min_pd(dk, d);
          }
          depth = _mm_max_pd(d, depth);
        }
        const __m128d in =
            _mm_and_pd(_mm_and_pd(_mm_cmpge_pd(vx, zero), _mm_cmple_pd(vx, vright)),
                       _mm_and_pd(_mm_cmpge_pd(vy, zero), _mm_cmple_pd(vy, vbottom)));
        const int mask = _mm_movemask_pd(_mm_and_pd(in, _mm_cmplt_pd(depth, margin)));
        visible[s] = mask & 1;
        visible[s + 1] = (mask >> 1) & 1;
      }
    }
#endif
    for (; s < end; ++s) {
      double depth = -std::numeric_limits<double>::infinity();
      for (int t = 0; t < num_tests; ++t) {
        const double d = QuadDepth(*ws, tests[t], x[s], y[s]);
        depth = d > depth ? d : depth;
      }
      visible[s] = (x[s] >= 0.0) & (x[s] <= right) & (y[s] >= 0.0) & (y[s] <= bottom) &
                   (depth < kHideMarginPx);
    }
  }
}

double MeanModelToObservation(const Observation& observation, const FastWorkspace& ws,
                              int* scored) {
  const cv::Mat& distance = observation.edge_distance;
  const int width = observation.width(), height = observation.height();
  double sum = 0.0;
  int count = 0;
  for (int s = 0; s < ws.num_samples; ++s) {
    if (!ws.visible[s]) continue;
    // Visible samples lie in the image, so the scored point is at least -0.5
    // and truncation rounds to the nearest pixel.
    const int px = std::min(static_cast<int>(std::max(ws.sx[s] + 0.5, 0.0)), width - 1);
    const int py = std::min(static_cast<int>(std::max(ws.sy[s] + 0.5, 0.0)), height - 1);
    sum += distance.at<float>(py, px);
    ++count;
  }
  *scored = count;
  return count > 0 ? sum / count : observation.truncation_px;
}

void AddSegment(FastWorkspace* ws, int from, int to) {
  const double dx = ws->sx[to] - ws->sx[from], dy = ws->sy[to] - ws->sy[from];
  const double len2 = dx * dx + dy * dy;
  const int g = ws->num_segments++;
  ws->seg_ax[g] = ws->sx[from];
  ws->seg_ay[g] = ws->sy[from];
  ws->seg_dx[g] = dx;
  ws->seg_dy[g] = dy;
  ws->seg_inv_len2[g] = len2 > 0.0 ? 1.0 / len2 : 0.0;
}

// The visible polyline of step 4 as few segments: a stretch of visible
// samples in one run is collinear, so one segment spans it; a run's last
// sample, when visible, is joined to the part's next generated sample by its
// own segment when that sample follows it on the chain and is visible.
void CollectSegments(FastWorkspace* ws) {
  // At most two segments per sample (its stretch's and its joint).
  ws->num_segments = 0;
  Reserve<double>(2 * static_cast<size_t>(ws->num_samples),
                  {&ws->seg_ax, &ws->seg_ay, &ws->seg_dx, &ws->seg_dy, &ws->seg_inv_len2});
  const unsigned char* visible = ws->visible.data();
  for (const FastWorkspace::Run& run : ws->runs) {
    for (int i = run.begin; i < run.end; ++i) {
      if (!visible[i]) continue;
      const int start = i;
      while (i + 1 < run.end && visible[i + 1]) ++i;
      AddSegment(ws, start, i);
      if (i + 1 == run.end && run.links_next && visible[run.next]) AddSegment(ws, i, run.next);
    }
  }
}

// min(nearest[q], squared distance from edge pixel q to the segment) over
// q in [begin, end): t = clamp((q - a).d / |d|^2, 0, 1) with 1 / |d|^2
// taken as 0 for a point, then |q - a - t d|^2. Two pixels at a time with
// SSE2 where available, the same arithmetic lane by lane (max and min
// return their second operand on NaN, as the comparisons below do).
void NearestToSegment(const double* qx, const double* qy, int begin, int end, double ax, double ay,
                      double dx, double dy, double inv, double* nearest) {
  int q = begin;
#ifdef __SSE2__
  const __m128d vax = _mm_set1_pd(ax), vay = _mm_set1_pd(ay);
  const __m128d vdx = _mm_set1_pd(dx), vdy = _mm_set1_pd(dy), vinv = _mm_set1_pd(inv);
  const __m128d zero = _mm_setzero_pd(), one = _mm_set1_pd(1.0);
  for (; q + 2 <= end; q += 2) {
    const __m128d ex = _mm_sub_pd(_mm_loadu_pd(qx + q), vax);
    const __m128d ey = _mm_sub_pd(_mm_loadu_pd(qy + q), vay);
    __m128d t = _mm_mul_pd(_mm_add_pd(_mm_mul_pd(ex, vdx), _mm_mul_pd(ey, vdy)), vinv);
    t = _mm_min_pd(_mm_max_pd(t, zero), one);
    const __m128d fx = _mm_sub_pd(ex, _mm_mul_pd(t, vdx));
    const __m128d fy = _mm_sub_pd(ey, _mm_mul_pd(t, vdy));
    const __m128d d2 = _mm_add_pd(_mm_mul_pd(fx, fx), _mm_mul_pd(fy, fy));
    _mm_storeu_pd(nearest + q, _mm_min_pd(d2, _mm_loadu_pd(nearest + q)));
  }
#endif
  for (; q < end; ++q) {
    const double ex = qx[q] - ax, ey = qy[q] - ay;
    double t = (ex * dx + ey * dy) * inv;
    t = t > 0.0 ? t : 0.0;
    t = t < 1.0 ? t : 1.0;
    const double fx = ex - t * dx, fy = ey - t * dy;
    const double d2 = fx * fx + fy * fy;
    nearest[q] = d2 < nearest[q] ? d2 : nearest[q];
  }
}

double MeanObservationToModel(const Observation& observation, const EdgeSubsample& edges,
                              FastWorkspace* ws) {
  const double truncation = observation.truncation_px;
  const size_t count = edges.x.size();
  if (count == 0 || ws->num_segments == 0) return truncation;
  ws->nearest_d2.assign(count, std::numeric_limits<double>::infinity());
  double* nearest = ws->nearest_d2.data();
  const double* qx = edges.x.data();
  const double* qy = edges.y.data();
  // Clamped to [0, cells - 1] first, so truncation is floor (no libm call).
  const auto cell = [&](double v, int cells) {
    return static_cast<int>(std::clamp(v / edges.cell_px, 0.0, cells - 1.0));
  };
  for (int g = 0; g < ws->num_segments; ++g) {
    const double ax = ws->seg_ax[g], ay = ws->seg_ay[g];
    const double dx = ws->seg_dx[g], dy = ws->seg_dy[g], inv = ws->seg_inv_len2[g];
    const double lo_x = std::min(ax, ax + dx) - truncation,
                 hi_x = std::max(ax, ax + dx) + truncation;
    const double lo_y = std::min(ay, ay + dy) - truncation,
                 hi_y = std::max(ay, ay + dy) + truncation;
    if (hi_x < 0.0 || hi_y < 0.0 || lo_x > observation.width() || lo_y > observation.height()) {
      continue;
    }
    const int cx0 = cell(lo_x, edges.cols), cx1 = cell(hi_x, edges.cols);
    const int cy0 = cell(lo_y, edges.rows), cy1 = cell(hi_y, edges.rows);
    for (int cy = cy0; cy <= cy1; ++cy) {
      int begin = edges.cell_begin[cy * edges.cols + cx0];
      int end = edges.cell_begin[cy * edges.cols + cx1 + 1];
      // An odd range takes in a neighbouring pixel, so that it goes two at
      // a time: any pixel's distance to a model segment is a bound its
      // minimum may take.
      if ((end - begin) % 2 != 0) {
        if (end < static_cast<int>(count)) {
          ++end;
        } else if (begin > 0) {
          --begin;
        }
      }
      NearestToSegment(qx, qy, begin, end, ax, ay, dx, dy, inv, nearest);
    }
  }
  double sum = 0.0;
  for (size_t q = 0; q < count; ++q) sum += std::min(std::sqrt(nearest[q]), truncation);
  return sum / static_cast<double>(count);
}

// Step 5.
double SilhouetteCost(const Observation& observation, int grid_px, const FastWorkspace& ws) {
  if (ws.num_parts == 0) return observation.silhouette_area_px > 0 ? 1.0 : 0.0;
  const auto corners_x = ws.corner_x.begin(), corners_y = ws.corner_y.begin();
  const int corners = 4 * ws.num_parts;
  const double min_x = *std::min_element(corners_x, corners_x + corners);
  const double max_x = *std::max_element(corners_x, corners_x + corners);
  const double min_y = *std::min_element(corners_y, corners_y + corners);
  const double max_y = *std::max_element(corners_y, corners_y + corners);
  const double g = grid_px;
  // Grid points on multiples of the spacing, over the union's box in the image.
  const auto first = [g](double min, int size) {
    return static_cast<int>(std::clamp(std::ceil(min / g) * g, 0.0, static_cast<double>(size)));
  };
  const auto last = [](double max, int size) {
    return static_cast<int>(std::clamp(std::floor(max), -1.0, size - 1.0));
  };
  const int x_begin = first(min_x, observation.width()), x_end = last(max_x, observation.width());
  const int y_begin = first(min_y, observation.height()), y_end = last(max_y, observation.height());
  int64_t model = 0, both = 0;
  for (int y = y_begin; y <= y_end; y += grid_px) {
    const unsigned char* row = observation.silhouette.ptr<unsigned char>(y);
    for (int x = x_begin; x <= x_end; x += grid_px) {
      bool inside = false;
      for (int p = 0; p < ws.num_parts && !inside; ++p) {
        const double* nx = &ws.line_nx[4 * p];
        const double* ny = &ws.line_ny[4 * p];
        const double* c = &ws.fill_c[4 * p];
        inside = nx[0] * x + ny[0] * y + c[0] >= 0.0 && nx[1] * x + ny[1] * y + c[1] >= 0.0 &&
                 nx[2] * x + ny[2] * y + c[2] >= 0.0 && nx[3] * x + ny[3] * y + c[3] >= 0.0;
      }
      model += inside;
      both += inside && row[x] != 0;
    }
  }
  const double cell = g * g;
  const double union_area =
      cell * static_cast<double>(model) + observation.silhouette_area_px - cell * both;
  return union_area > 0.0 ? 1.0 - cell * static_cast<double>(both) / union_area : 0.0;
}

void Prepare(const Observation& observation, const BodyGeometry& geometry,
             const LikelihoodOptions& options, FastWorkspace* ws) {
  ClearWorkspace(ws);
  ProjectTrapezoids(observation.camera, geometry, ws);
  SampleSides(observation.width(), observation.height(), options.fast_side_step_px, ws);
  MarkVisible(observation.width(), observation.height(), ws);
}

}  // namespace

void SubsampleEdges(const Observation& observation, int stride, EdgeSubsample* out) {
  out->cell_px = std::max(1, observation.truncation_px);
  out->cols = static_cast<int>(std::ceil(observation.width() / out->cell_px));
  out->rows = static_cast<int>(std::ceil(observation.height() / out->cell_px));
  const auto cell_of = [&](const cv::Point& p) {
    const int cx = std::min(out->cols - 1, static_cast<int>(p.x / out->cell_px));
    const int cy = std::min(out->rows - 1, static_cast<int>(p.y / out->cell_px));
    return cy * out->cols + cx;
  };
  out->cell_begin.assign(static_cast<size_t>(out->rows) * out->cols + 1, 0);
  for (size_t i = 0; i < observation.edge_points.size(); i += stride) {
    ++out->cell_begin[cell_of(observation.edge_points[i]) + 1];
  }
  for (size_t c = 1; c < out->cell_begin.size(); ++c) out->cell_begin[c] += out->cell_begin[c - 1];
  out->x.assign(out->cell_begin.back(), 0.0);
  out->y.assign(out->cell_begin.back(), 0.0);
  std::vector<int> next(out->cell_begin.begin(), out->cell_begin.end() - 1);
  for (size_t i = 0; i < observation.edge_points.size(); i += stride) {
    const int slot = next[cell_of(observation.edge_points[i])]++;
    out->x[slot] = observation.edge_points[i].x;
    out->y[slot] = observation.edge_points[i].y;
  }
}

CostTerms Score(const Observation& observation, const EdgeSubsample& edges,
                const BodyGeometry& geometry, const LikelihoodOptions& options, FastWorkspace* ws) {
  Prepare(observation, geometry, options, ws);
  CostTerms terms;
  terms.model_to_obs = MeanModelToObservation(observation, *ws, &terms.model_edge_points);
  CollectSegments(ws);
  terms.obs_to_model = MeanObservationToModel(observation, edges, ws);
  if (options.silhouette_weight > 0.0) {
    terms.silhouette = SilhouetteCost(observation, options.fast_silhouette_grid_px, *ws);
  }
  terms.total = TotalCost(terms, options);
  return terms;
}

std::vector<Eigen::Vector2d> VisibleSamples(const Observation& observation,
                                            const BodyGeometry& geometry,
                                            const LikelihoodOptions& options) {
  FastWorkspace ws;
  Prepare(observation, geometry, options, &ws);
  std::vector<Eigen::Vector2d> visible;
  for (int s = 0; s < ws.num_samples; ++s) {
    if (ws.visible[s]) visible.emplace_back(ws.x[s], ws.y[s]);
  }
  return visible;
}

}  // namespace llctrack::analytic_fast
