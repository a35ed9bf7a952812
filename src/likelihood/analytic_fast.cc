#include "likelihood/analytic_fast.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "llctrack/likelihood/cylinder_outline.h"

namespace llctrack::analytic_fast {
namespace {

// Steps per side are capped so that a part grazing the camera plane cannot
// ask for an unbounded count (only the in-image range is generated anyway).
constexpr double kMaxSteps = 1e8;

void ClearWorkspace(FastWorkspace* ws) {
  ws->num_parts = 0;
  for (std::vector<double>* v :
       {&ws->corner_x, &ws->corner_y, &ws->line_nx, &ws->line_ny, &ws->line_c, &ws->fill_c,
        &ws->box_min_x, &ws->box_min_y, &ws->box_max_x, &ws->box_max_y, &ws->x, &ws->y, &ws->sx,
        &ws->sy, &ws->seg_ax, &ws->seg_ay, &ws->seg_dx, &ws->seg_dy, &ws->seg_inv_len2}) {
    v->clear();
  }
  ws->side.clear();
  ws->chain_index.clear();
  ws->chained.clear();
  ws->visible.clear();
  ws->part_begin.clear();
}

// Step 1: the trapezoid of each part in front of the camera, with its hide
// quad's lines and box.
void ProjectTrapezoids(const Camera& camera, const BodyGeometry& geometry, FastWorkspace* ws) {
  const double fx = camera.K(0, 0), skew = camera.K(0, 1), cx = camera.K(0, 2);
  const double fy = camera.K(1, 1), cy = camera.K(1, 2);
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
    const double cxs[4] = {p0x - r0 * nx, p1x - r1 * nx, p1x + r1 * nx, p0x + r0 * nx};
    const double cys[4] = {p0y - r0 * ny, p1y - r1 * ny, p1y + r1 * ny, p0y + r0 * ny};
    // Inward unit normals: perp(d) / |d| for the long sides (A->B, C->D);
    // -u at the p1 end (B->C) and +u at the p0 end (D->A), set directly so a
    // zero radius still has its line.
    double mx[4], my[4];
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
      ws->corner_x.push_back(cxs[k]);
      ws->corner_y.push_back(cys[k]);
      ws->line_nx.push_back(mx[k]);
      ws->line_ny.push_back(my[k]);
      const double c = -(mx[k] * cxs[k] + my[k] * cys[k]);
      ws->fill_c.push_back(c);
      ws->line_c.push_back(c + push[k]);
    }
    const double hx[4] = {cxs[0] - r0 * ux, cxs[1] + r1 * ux, cxs[2] + r1 * ux, cxs[3] - r0 * ux};
    const double hy[4] = {cys[0] - r0 * uy, cys[1] + r1 * uy, cys[2] + r1 * uy, cys[3] - r0 * uy};
    ws->box_min_x.push_back(*std::min_element(hx, hx + 4));
    ws->box_max_x.push_back(*std::max_element(hx, hx + 4));
    ws->box_min_y.push_back(*std::min_element(hy, hy + 4));
    ws->box_max_y.push_back(*std::max_element(hy, hy + 4));
    ++ws->num_parts;
  }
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
// inside the image: samples outside it are never visible. `chained` keeps
// the order of the whole closed chain, so skipped samples break it.
void SampleSides(int width, int height, double step_px, FastWorkspace* ws) {
  for (int p = 0; p < ws->num_parts; ++p) {
    ws->part_begin.push_back(static_cast<int>(ws->x.size()));
    int64_t steps[4];
    int64_t total = 0;
    for (int k = 0; k < 4; ++k) {
      const double dx = ws->corner_x[4 * p + (k + 1) % 4] - ws->corner_x[4 * p + k];
      const double dy = ws->corner_y[4 * p + (k + 1) % 4] - ws->corner_y[4 * p + k];
      const double length = std::sqrt(dx * dx + dy * dy);
      steps[k] = length < 1e-12 ? 0
                                : static_cast<int64_t>(std::min(
                                      kMaxSteps, std::max(1.0, std::ceil(length / step_px))));
      total += steps[k];
    }
    const size_t first = ws->x.size();
    int64_t chain_offset = 0;
    for (int k = 0; k < 4; ++k) {
      if (steps[k] == 0) continue;
      const double x0 = ws->corner_x[4 * p + k], y0 = ws->corner_y[4 * p + k];
      const double dx = ws->corner_x[4 * p + (k + 1) % 4] - x0;
      const double dy = ws->corner_y[4 * p + (k + 1) % 4] - y0;
      double lo = 0.0, hi = 1.0;
      ClipRange(x0, dx, width - 1.0, &lo, &hi);
      ClipRange(y0, dy, height - 1.0, &lo, &hi);
      if (lo <= hi) {
        const double n = static_cast<double>(steps[k]);
        // lo, hi in [0, 1]: truncation is floor; one step beyond either end
        // (and two past hi's truncation) keeps every in-image sample.
        const int64_t s_lo = std::max<int64_t>(0, static_cast<int64_t>(lo * n) - 1);
        const int64_t s_hi = std::min<int64_t>(steps[k] - 1, static_cast<int64_t>(hi * n) + 2);
        const double mx = ws->line_nx[4 * p + k], my = ws->line_ny[4 * p + k];
        const double band = 0.5 * std::max(std::abs(mx), std::abs(my));
        const size_t at = ws->x.size();
        const size_t added = static_cast<size_t>(s_hi - s_lo + 1);
        for (std::vector<double>* v : {&ws->x, &ws->y, &ws->sx, &ws->sy}) v->resize(at + added);
        ws->side.resize(at + added, 4 * p + k);
        ws->chain_index.resize(at + added);
        double* x = ws->x.data() + at;
        double* y = ws->y.data() + at;
        double* sx = ws->sx.data() + at;
        double* sy = ws->sy.data() + at;
        int* index = ws->chain_index.data() + at;
        const int first_step = static_cast<int>(s_lo);
        for (int i = 0; i < static_cast<int>(added); ++i) {
          const int step = first_step + i;
          const double t = static_cast<double>(step) / n;
          x[i] = x0 + t * dx;
          y[i] = y0 + t * dy;
          sx[i] = x[i] + band * mx;
          sy[i] = y[i] + band * my;
          index[i] = static_cast<int>(chain_offset) + step;
        }
      }
      chain_offset += steps[k];
    }
    // Each generated sample is followed on the closed chain by the next
    // generated one (the first, after the last) only if no sample between
    // them was skipped.
    const size_t last = ws->x.size();
    for (size_t i = first; i < last; ++i) {
      const size_t next = i + 1 < last ? i + 1 : first;
      const int64_t expected = (ws->chain_index[i] + 1) % total;
      ws->chained.push_back(next != i && ws->chain_index[next] == expected);
    }
  }
  ws->part_begin.push_back(static_cast<int>(ws->x.size()));
}

// Step 3. Each sample's depth inside the other parts' hide quads (the most
// over the parts of the smallest of the 4 signed distances) is kept in
// doubles, so that the loops over samples vectorise.
void MarkVisible(int width, int height, FastWorkspace* ws) {
  const size_t count = ws->x.size();
  ws->hidden_depth.assign(count, -std::numeric_limits<double>::infinity());
  const double* x = ws->x.data();
  const double* y = ws->y.data();
  double* depth = ws->hidden_depth.data();
  for (int i = 0; i < ws->num_parts; ++i) {
    const int begin = ws->part_begin[i], end = ws->part_begin[i + 1];
    const double* cx = &ws->corner_x[4 * i];
    const double* cy = &ws->corner_y[4 * i];
    const double min_x = std::min({cx[0], cx[1], cx[2], cx[3]});
    const double max_x = std::max({cx[0], cx[1], cx[2], cx[3]});
    const double min_y = std::min({cy[0], cy[1], cy[2], cy[3]});
    const double max_y = std::max({cy[0], cy[1], cy[2], cy[3]});
    for (int j = 0; j < ws->num_parts; ++j) {
      if (j == i || ws->box_max_x[j] < min_x || ws->box_min_x[j] > max_x ||
          ws->box_max_y[j] < min_y || ws->box_min_y[j] > max_y) {
        continue;
      }
      const double* nx = &ws->line_nx[4 * j];
      const double* ny = &ws->line_ny[4 * j];
      const double* c = &ws->line_c[4 * j];
      for (int s = begin; s < end; ++s) {
        double d = nx[0] * x[s] + ny[0] * y[s] + c[0];
        for (int k = 1; k < 4; ++k) {
          const double dk = nx[k] * x[s] + ny[k] * y[s] + c[k];
          d = dk < d ? dk : d;
        }
        depth[s] = d > depth[s] ? d : depth[s];
      }
    }
  }
  ws->visible.resize(count);
  unsigned char* visible = ws->visible.data();
  for (size_t s = 0; s < count; ++s) {
    visible[s] = (x[s] >= 0.0) & (x[s] <= width - 1.0) & (y[s] >= 0.0) & (y[s] <= height - 1.0) &
                 (depth[s] < kHideMarginPx);
  }
}

double MeanModelToObservation(const Observation& observation, const FastWorkspace& ws,
                              int* scored) {
  const cv::Mat& distance = observation.edge_distance;
  const int width = observation.width(), height = observation.height();
  double sum = 0.0;
  int count = 0;
  for (size_t s = 0; s < ws.x.size(); ++s) {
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
  ws->seg_ax.push_back(ws->sx[from]);
  ws->seg_ay.push_back(ws->sy[from]);
  ws->seg_dx.push_back(dx);
  ws->seg_dy.push_back(dy);
  ws->seg_inv_len2.push_back(len2 > 0.0 ? 1.0 / len2 : 0.0);
}

// The visible polyline of step 4 as few segments: a run of visible samples
// on one side is collinear, so one segment spans it; consecutive visible
// samples on different sides are joined by their own segment.
void CollectSegments(FastWorkspace* ws) {
  for (int p = 0; p < ws->num_parts; ++p) {
    const int begin = ws->part_begin[p], end = ws->part_begin[p + 1];
    int run_start = -1;
    for (int i = begin; i < end; ++i) {
      if (!ws->visible[i]) {
        run_start = -1;
        continue;
      }
      if (run_start < 0) run_start = i;
      const int next = i + 1 < end ? i + 1 : begin;
      const bool linked = next != i && ws->chained[i] && ws->visible[next];
      if (linked && next == i + 1 && ws->side[next] == ws->side[i]) continue;
      AddSegment(ws, run_start, i);
      if (linked) AddSegment(ws, i, next);
      run_start = -1;
    }
  }
}

double MeanObservationToModel(const Observation& observation, const EdgeSubsample& edges,
                              FastWorkspace* ws) {
  const double truncation = observation.truncation_px;
  const size_t count = edges.x.size();
  if (count == 0 || ws->seg_ax.empty()) return truncation;
  ws->nearest_d2.assign(count, std::numeric_limits<double>::infinity());
  double* nearest = ws->nearest_d2.data();
  const double* qx = edges.x.data();
  const double* qy = edges.y.data();
  // Clamped to [0, cells - 1] first, so truncation is floor (no libm call).
  const auto cell = [&](double v, int cells) {
    return static_cast<int>(std::clamp(v / edges.cell_px, 0.0, cells - 1.0));
  };
  for (size_t g = 0; g < ws->seg_ax.size(); ++g) {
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
      const int begin = edges.cell_begin[cy * edges.cols + cx0];
      const int end = edges.cell_begin[cy * edges.cols + cx1 + 1];
      for (int q = begin; q < end; ++q) {
        const double ex = qx[q] - ax, ey = qy[q] - ay;
        // Branch-free clamps and min, so that the loop vectorises.
        double t = (ex * dx + ey * dy) * inv;
        t = t > 0.0 ? t : 0.0;
        t = t < 1.0 ? t : 1.0;
        const double fx = ex - t * dx, fy = ey - t * dy;
        const double d2 = fx * fx + fy * fy;
        nearest[q] = d2 < nearest[q] ? d2 : nearest[q];
      }
    }
  }
  double sum = 0.0;
  for (size_t q = 0; q < count; ++q) sum += std::min(std::sqrt(nearest[q]), truncation);
  return sum / static_cast<double>(count);
}

// Step 5.
double SilhouetteCost(const Observation& observation, int grid_px, const FastWorkspace& ws) {
  if (ws.num_parts == 0) return observation.silhouette_area_px > 0 ? 1.0 : 0.0;
  const double min_x = *std::min_element(ws.corner_x.begin(), ws.corner_x.end());
  const double max_x = *std::max_element(ws.corner_x.begin(), ws.corner_x.end());
  const double min_y = *std::min_element(ws.corner_y.begin(), ws.corner_y.end());
  const double max_y = *std::max_element(ws.corner_y.begin(), ws.corner_y.end());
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
  for (size_t s = 0; s < ws.x.size(); ++s) {
    if (ws.visible[s]) visible.emplace_back(ws.x[s], ws.y[s]);
  }
  return visible;
}

}  // namespace llctrack::analytic_fast
