#include "llctrack/camera/body_in_view.h"

#include <algorithm>
#include <limits>

#include "llctrack/util/error.h"

namespace llctrack {

void CheckBodyInView(const Camera& camera, const std::vector<Eigen::Vector3d>& body_world_mm,
                     const std::string& what, const std::string& camera_source) {
  if (body_world_mm.empty()) return;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double top = std::numeric_limits<double>::infinity(), bottom = -top;
  for (const Eigen::Vector3d& point : body_world_mm) {
    const Eigen::Vector3d in_camera = camera.R * point + camera.t;
    if (!(in_camera.z() > 0)) {
      throw Error(what + ": the body is behind the camera of " + camera_source +
                  " (a point at depth " + std::to_string(in_camera.z()) + " mm)");
    }
    const Eigen::Vector2d pixel = camera.ProjectPinhole(point);
    top = std::min(top, pixel.y());
    bottom = std::max(bottom, pixel.y());
    mean += point;
  }
  mean /= static_cast<double>(body_world_mm.size());
  const Eigen::Vector2d centre = camera.ProjectPinhole(mean);
  if (!(centre.x() >= 0 && centre.x() <= camera.width && centre.y() >= 0 &&
        centre.y() <= camera.height)) {
    throw Error(what + ": the body projects to (" + std::to_string(centre.x()) + ", " +
                std::to_string(centre.y()) + ") px, outside the " + std::to_string(camera.width) +
                "x" + std::to_string(camera.height) + " image of " + camera_source);
  }
  if (!(bottom - top >= kMinBodyHeightPx)) {
    throw Error(what + ": the body is " + std::to_string(bottom - top) +
                " px tall in the image of " + camera_source +
                ", too far from the camera to be tracked");
  }
}

}  // namespace llctrack
