// The image outline of a tapered cylinder, by analytic projection.
//
// A tapered cylinder closed by flat caps is the convex hull of its two cap
// disks, and a pinhole projection maps a convex hull to the convex hull of the
// projections: the outline is the convex hull of the two projected cap
// ellipses. Its straight sides are the projections of the two occluding
// contour generators, where the viewing ray grazes the cone. For a cone with
// axis u (unit, start -> end), length L, radii r0 -> r1, slope k = (r1-r0)/L,
// and a = start - camera centre, the surface normal at angle theta is
// N - k u and the tangency condition (P - C).(N - k u) = 0 reduces to
//     w . N = k (a.u) - r0,   w = a - (a.u) u,
// independent of the position along the axis: two straight generators (none
// when |k (a.u) - r0| > |w|, i.e. the camera looks down the cone and only a
// cap is outlined). Their end points (exact), with cap_circle_samples points
// on each cap circle, are projected; the convex hull of those is the outline.
//
// Lens distortion: the hull is taken on pinhole (undistorted) pixels, where it
// is exact up to the cap polygonisation; callers that need distorted pixels
// sample the hull's edges in 3-D (between the stored world vertices) and
// project the samples with Camera::Project, so a contour generator stays on
// the true (curved) distorted contour.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "llctrack/body/cylinder.h"
#include "llctrack/camera/camera.h"

namespace llctrack {

struct CylinderOutline {
  // False when any point of the cylinder is closer to the camera plane than
  // kMinDepthMm (or behind it): the projection is then meaningless and the
  // part is left out of the analytic outline (the renderer clips it).
  bool in_front = false;
  // The convex outline, vertices in order with positive signed area in pixel
  // coordinates (x right, y down), undistorted pixels. 1 vertex for a point,
  // 2 for a segment (zero-radius cylinders).
  std::vector<Eigen::Vector2d> polygon_px;
  // The world point (mm) each polygon vertex is the projection of.
  std::vector<Eigen::Vector3d> vertices_world_mm;
  // Axis-aligned bounds of polygon_px.
  Eigen::Vector2d min_px = Eigen::Vector2d::Zero();
  Eigen::Vector2d max_px = Eigen::Vector2d::Zero();
};

inline constexpr double kMinDepthMm = 10.0;

// cap_circle_samples >= 8 points per cap circle (the polygon is inscribed in
// the true ellipse: its chords deviate by r (1 - cos(pi / n)), 0.009 r at
// n = 24).
CylinderOutline ProjectCylinderOutline(const TaperedCylinder& cylinder, const Camera& camera,
                                       int cap_circle_samples);

// Buffers ProjectCylinderOutlineInto reuses from call to call (one per
// thread): the candidate points, their projections, the hull's work arrays
// and the cap circle's cos/sin table.
struct CylinderOutlineScratch {
  std::vector<Eigen::Vector3d> candidates;
  std::vector<Eigen::Vector2d> projected;
  std::vector<int> order;
  std::vector<int> hull;
  int table_samples = 0;
  std::vector<double> cos_table;
  std::vector<double> sin_table;
};

// The same outline as ProjectCylinderOutline, bit for bit, written into
// `outline` (its vectors keep their capacity): no allocation once the
// scratch and the outline have grown to the largest part seen.
// `camera_center_mm` is camera.CenterInWorld().
void ProjectCylinderOutlineInto(const TaperedCylinder& cylinder, const Camera& camera,
                                const Eigen::Vector3d& camera_center_mm, int cap_circle_samples,
                                CylinderOutlineScratch* scratch, CylinderOutline* outline);

// Signed distance (pixels) from p to the boundary of a convex polygon as
// above, positive inside. Polygons of fewer than 3 vertices have no inside:
// the result is then minus the distance to the point or segment.
double SignedDistanceInside(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& p);

// Convex hull (Andrew's monotone chain), positive signed area in (x right,
// y down) pixel coordinates, collinear points dropped; returns indices into
// `points`.
std::vector<int> ConvexHullIndices(const std::vector<Eigen::Vector2d>& points);

// The same hull into `hull`, with `order` as work space (both reused).
void ConvexHullIndicesInto(const std::vector<Eigen::Vector2d>& points, std::vector<int>* order,
                           std::vector<int>* hull);

}  // namespace llctrack
