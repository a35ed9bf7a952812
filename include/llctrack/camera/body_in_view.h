// Whether a body placed in the world can be seen, and tracked, by a camera:
// the plausibility check of a tracker's initial pose.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "llctrack/camera/camera.h"

namespace llctrack {

// The smallest image height of a trackable body, pixels.
inline constexpr double kMinBodyHeightPx = 8.0;

// Throws llctrack::Error "<what>: ..." unless the body whose points are
// `body_world_mm` (e.g. its markers, mm, world frame) can be seen by
// `camera`: every point in front of it, the points' mean inside the image,
// and the body at least kMinBodyHeightPx tall in the image (pinhole
// projection). `camera_source` names the calibration in the message.
void CheckBodyInView(const Camera& camera, const std::vector<Eigen::Vector3d>& body_world_mm,
                     const std::string& what, const std::string& camera_source);

}  // namespace llctrack
