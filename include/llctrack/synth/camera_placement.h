// Where the synthetic cameras stand: around the walk path, far enough that
// the whole person stays in view for the whole clip.
//
// The walking direction is estimated from the pelvis trajectory on the ground
// plane (XZ, world Y up). Camera k stands at azimuth
//   first_azimuth_deg + k * 360 / num_cameras
// measured from the walking direction about +Y (45, 135, 225, 315 degrees for
// four cameras), with its lens at `lens_height_mm`, looking at the centre of
// the bounding box of every point the person occupies in the clip. Its
// distance is the smallest that keeps every such point at least
// `margin_fraction` of the half image size inside the image border (found by
// projecting the points, rescaling the distance and verifying).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "llctrack/camera/camera.h"

namespace llctrack {

struct CameraRigOptions {
  int num_cameras = 4;
  double first_azimuth_deg = 45.0;
  double lens_height_mm = 1350.0;  // chest height of an adult
  int width = 640;
  int height = 480;
  double horizontal_fov_deg = 55.0;
  // Fraction of the half width / half height kept free at each image border.
  double margin_fraction = 0.1;
  // Nearest allowed distance from the look-at point, mm (also the start of the search).
  double min_distance_mm = 1500.0;

  // False (with a reason) on a non-positive count or size, a field of view
  // outside (1, 170) degrees or a margin outside [0, 0.9).
  bool Check(std::string* error) const;
};

// Unit walking direction on the ground plane (y = 0): the principal axis of
// the pelvis positions' XZ coordinates, signed so it points from the first
// frame's position towards the last. When the pelvis travels less than
// 100 mm the direction is undefined and +Z (the mocap's forward) is returned.
Eigen::Vector3d EstimateWalkDirection(const std::vector<Eigen::Vector3d>& pelvis_mm);

// How far the farthest point reaches towards the image border: the largest
// over points of |u - cx| / ((border distance from cx) (1 - margin)), and the
// same for v, for the pinhole projection ((cx, cy) = principal point, border
// distance measured towards the side the point is on). <= 1 means every point
// is inside with the margin; +infinity when a point is less than 100 mm in
// front of the camera.
double ViewFitRatio(const Camera& camera, const std::vector<Eigen::Vector3d>& points_mm,
                    double margin_fraction);

// True when every point projects (with distortion) inside the image with at
// least `margin_px` pixels to spare at every border, and lies in front.
bool AllPointsInView(const Camera& camera, const std::vector<Eigen::Vector3d>& points_mm,
                     double margin_px);

// The rig described above. `body_points_mm` are all points of the person over
// the clip (mesh vertices, markers); `pelvis_mm` one pelvis position per frame.
// Cameras are named cam0, cam1, ... Throws llctrack::Error when the options
// fail Check or there are no points.
std::vector<Camera> PlaceCamerasAroundWalk(const std::vector<Eigen::Vector3d>& body_points_mm,
                                           const std::vector<Eigen::Vector3d>& pelvis_mm,
                                           const CameraRigOptions& options);

}  // namespace llctrack
