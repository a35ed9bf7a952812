// The image extent of a posed body and the viewing ray of a pixel, shared by
// the silhouette placements (src/track/auto_init.cc, src/track/ground_placement.cc).
// Internal to src/track.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <limits>

#include "llctrack/body/body_model.h"
#include "llctrack/camera/camera.h"

namespace llctrack::track_internal {

// A box in distorted pixels, (0, 0) the top-left pixel's centre.
struct PixelBox {
  double left = 0, top = 0, right = 0, bottom = 0;
  bool valid = false;  // false when a point falls behind the camera
  double Height() const { return bottom - top; }
  Eigen::Vector2d Center() const { return {0.5 * (left + right), 0.5 * (top + bottom)}; }
};

// Image extent of the cylinders: each cap centre pushed by its radius along
// the world axes, projected.
inline PixelBox ProjectedBox(const Camera& camera, const BodyGeometry& geometry) {
  PixelBox box;
  box.left = box.top = std::numeric_limits<double>::infinity();
  box.right = box.bottom = -std::numeric_limits<double>::infinity();
  const Eigen::Isometry3d cam_from_world = camera.CamFromWorld();
  for (const TaperedCylinder& part : geometry.parts) {
    for (int end = 0; end < 2; ++end) {
      const Eigen::Vector3d& center = end == 0 ? part.start_mm : part.end_mm;
      const double radius = end == 0 ? part.start_radius_mm : part.end_radius_mm;
      for (int axis = 0; axis < 3; ++axis) {
        for (double sign : {-1.0, 1.0}) {
          const Eigen::Vector3d point = center + sign * radius * Eigen::Vector3d::Unit(axis);
          if ((cam_from_world * point).z() <= 1.0) return box;
          const Eigen::Vector2d pixel = camera.Project(point);
          box.left = std::min(box.left, pixel.x());
          box.right = std::max(box.right, pixel.x());
          box.top = std::min(box.top, pixel.y());
          box.bottom = std::max(box.bottom, pixel.y());
        }
      }
    }
  }
  box.valid = true;
  return box;
}

// Unit world direction of the viewing ray through a distorted pixel.
inline Eigen::Vector3d ViewingRay(const Camera& camera, const Eigen::Vector2d& pixel) {
  const Eigen::Vector2d ideal = camera.HasDistortion() ? camera.Undistort(pixel) : pixel;
  const Eigen::Vector3d in_camera = camera.K.inverse() * Eigen::Vector3d(ideal.x(), ideal.y(), 1.0);
  return (camera.R.transpose() * in_camera).normalized();
}

}  // namespace llctrack::track_internal
