#include "llctrack/likelihood/cylinder_outline.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "llctrack/util/error.h"

namespace llctrack {
namespace {

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

double DistanceToSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                         const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double length2 = ab.squaredNorm();
  const double t = length2 > 0.0 ? std::clamp((p - a).dot(ab) / length2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

// Two unit vectors completing the unit axis u to a right-handed basis.
void PerpendicularBasis(const Eigen::Vector3d& u, Eigen::Vector3d* e1, Eigen::Vector3d* e2) {
  const Eigen::Vector3d helper =
      std::abs(u.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  *e1 = u.cross(helper).normalized();
  *e2 = u.cross(*e1);
}

// The cap circle's cos/sin at theta_i = 2 pi i / n, computed once per n.
void EnsureCapTable(int cap_circle_samples, CylinderOutlineScratch* scratch) {
  if (scratch->table_samples == cap_circle_samples) return;
  scratch->cos_table.resize(cap_circle_samples);
  scratch->sin_table.resize(cap_circle_samples);
  for (int i = 0; i < cap_circle_samples; ++i) {
    const double theta = 2.0 * M_PI * i / cap_circle_samples;
    scratch->cos_table[i] = std::cos(theta);
    scratch->sin_table[i] = std::sin(theta);
  }
  scratch->table_samples = cap_circle_samples;
}

// The world points whose projections' hull is the outline: cap circle
// samples plus the contour generators' end points (see the header).
void OutlineCandidates(const TaperedCylinder& cylinder, const Eigen::Vector3d& camera_center,
                       int cap_circle_samples, CylinderOutlineScratch* scratch) {
  const Eigen::Vector3d& start = cylinder.start_mm;
  const Eigen::Vector3d& end = cylinder.end_mm;
  const double r0 = std::max(0.0, cylinder.start_radius_mm);
  const double r1 = std::max(0.0, cylinder.end_radius_mm);
  const double length = (end - start).norm();
  const Eigen::Vector3d u =
      length > 1e-9 ? Eigen::Vector3d((end - start) / length) : Eigen::Vector3d::UnitY();
  Eigen::Vector3d e1, e2;
  PerpendicularBasis(u, &e1, &e2);

  EnsureCapTable(cap_circle_samples, scratch);
  std::vector<Eigen::Vector3d>& points = scratch->candidates;
  points.clear();
  for (int i = 0; i < cap_circle_samples; ++i) {
    const Eigen::Vector3d radial = scratch->cos_table[i] * e1 + scratch->sin_table[i] * e2;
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
}

}  // namespace

void ConvexHullIndicesInto(const std::vector<Eigen::Vector2d>& points, std::vector<int>* order_out,
                           std::vector<int>* hull_out) {
  std::vector<int>& order = *order_out;
  std::vector<int>& hull = *hull_out;
  order.resize(points.size());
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
  if (order.size() <= 2) {
    hull.assign(order.begin(), order.end());
    return;
  }
  hull.resize(2 * order.size());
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
}

std::vector<int> ConvexHullIndices(const std::vector<Eigen::Vector2d>& points) {
  std::vector<int> order, hull;
  ConvexHullIndicesInto(points, &order, &hull);
  return hull;
}

double SignedDistanceInside(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& p) {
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

void ProjectCylinderOutlineInto(const TaperedCylinder& cylinder, const Camera& camera,
                                const Eigen::Vector3d& camera_center_mm, int cap_circle_samples,
                                CylinderOutlineScratch* scratch, CylinderOutline* outline) {
  LLCTRACK_CHECK(cap_circle_samples >= 8) << cap_circle_samples;
  outline->in_front = false;
  outline->polygon_px.clear();
  outline->vertices_world_mm.clear();
  outline->min_px = outline->max_px = Eigen::Vector2d::Zero();
  OutlineCandidates(cylinder, camera_center_mm, cap_circle_samples, scratch);
  std::vector<Eigen::Vector2d>& projected = scratch->projected;
  projected.clear();
  for (const Eigen::Vector3d& point : scratch->candidates) {
    const double depth = camera.R.row(2).dot(point) + camera.t.z();
    if (!(depth >= kMinDepthMm)) return;  // in_front stays false
    projected.push_back(camera.ProjectPinhole(point));
  }
  outline->in_front = true;
  ConvexHullIndicesInto(projected, &scratch->order, &scratch->hull);
  for (int index : scratch->hull) {
    outline->polygon_px.push_back(projected[index]);
    outline->vertices_world_mm.push_back(scratch->candidates[index]);
  }
  outline->min_px = outline->max_px = outline->polygon_px.front();
  for (const Eigen::Vector2d& p : outline->polygon_px) {
    outline->min_px = outline->min_px.cwiseMin(p);
    outline->max_px = outline->max_px.cwiseMax(p);
  }
}

CylinderOutline ProjectCylinderOutline(const TaperedCylinder& cylinder, const Camera& camera,
                                       int cap_circle_samples) {
  CylinderOutlineScratch scratch;
  CylinderOutline outline;
  ProjectCylinderOutlineInto(cylinder, camera, camera.CenterInWorld(), cap_circle_samples, &scratch,
                             &outline);
  return outline;
}

}  // namespace llctrack
