// A calibrated pinhole camera with OpenCV's radial/tangential distortion.
//
// Frames and units: world points in millimetres; cam_from_world maps a world
// point X to camera coordinates  X_cam = R * X + t  (OpenCV convention: x
// right, y down, z forward); pixels with (0,0) at the centre of the top-left
// pixel (OpenCV's convention).
//
// Distortion: OpenCV's 5-coefficient model (k1, k2, p1, p2, k3), so Project()
// agrees with cv::projectPoints for the same K, distortion, rvec = Rodrigues(R), t.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

namespace llctrack {

// Bounds of a plausible calibration (Camera::Validate).
inline constexpr int kMaxImageSide = 16384;
inline constexpr double kMinFocalPerSide = 0.02;
inline constexpr double kMaxFocalPerSide = 600.0;
inline constexpr double kMaxPixelAspect = 4.0;
inline constexpr double kMaxTranslationMm = 1e6;
// The radial distortion may scale a point's distance from the principal point
// by 1/kMaxDistortionScale to kMaxDistortionScale inside the image, and the
// tangential terms shift it by at most kMaxTangentialShift of that distance.
inline constexpr double kMaxDistortionScale = 4.0;
inline constexpr double kMaxTangentialShift = 0.5;

struct Camera {
  std::string name;
  int width = 640;
  int height = 480;
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  Eigen::Matrix<double, 5, 1> distortion = Eigen::Matrix<double, 5, 1>::Zero();  // k1 k2 p1 p2 k3
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // cam_from_world rotation
  Eigen::Vector3d t = Eigen::Vector3d::Zero();      // cam_from_world translation, mm
  // The ground where the calibration says, when it does: world points X with
  // n . X + d = 0 for (nx, ny, nz, d), n a unit normal pointing up (away from
  // the ground), d in mm. Absent for calibrations that do not say.
  std::optional<Eigen::Vector4d> ground_plane;

  Eigen::Isometry3d CamFromWorld() const;
  Eigen::Vector3d CenterInWorld() const;  // optical centre, mm

  // Distorted pixel of a world point (the point must be in front: z_cam > 0).
  Eigen::Vector2d Project(const Eigen::Vector3d& world_mm) const;
  // Undistorted (ideal pinhole) pixel of a world point.
  Eigen::Vector2d ProjectPinhole(const Eigen::Vector3d& world_mm) const;
  // Undistorted pixel for a distorted one (iterative inverse of the distortion).
  Eigen::Vector2d Undistort(const Eigen::Vector2d& distorted_px) const;
  bool HasDistortion() const;

  // Throws llctrack::Error naming `source` when K is singular or has
  // non-positive focal lengths, R is not a rotation (orthonormal, det +1),
  // the image size is not positive, any value is not finite, or the ground
  // plane's normal is not a unit vector (tolerance 1e-6); and when the
  // calibration is implausible: a side over kMaxImageSide, the principal
  // point outside the image, a focal length outside [kMinFocalPerSide,
  // kMaxFocalPerSide] x the longer image side, fx and fy apart by more than kMaxPixelAspect, or the
  // camera farther than kMaxTranslationMm from the world origin (|t|), or a
  // distortion that folds the image over (the distorted radius not
  // increasing with the undistorted one) or scales or shifts it beyond
  // kMaxDistortionScale / kMaxTangentialShift before the farthest corner.
  void Validate(const std::string& source) const;
};

// The ground's height (world y, mm) for tracking, whose world has +Y up:
// absent when the camera has no ground plane; throws llctrack::Error naming
// `source` when the plane is not horizontal (normal not +Y within 1e-6).
std::optional<double> HorizontalGroundY(const Camera& camera, const std::string& source);

// The world point (mm) on the plane n . X + d = 0 (`plane` = (n, d), world
// mm) seen at a distorted pixel: absent when the pixel's ray does not meet the
// plane in front of the camera (parallel to it, or meeting it behind).
std::optional<Eigen::Vector3d> PlanePointAtPixel(const Camera& camera, const Eigen::Vector4d& plane,
                                                 const Eigen::Vector2d& distorted_px);

// PlanePointAtPixel on the camera's ground plane: also absent when the
// camera has none.
std::optional<Eigen::Vector3d> GroundPointAtPixel(const Camera& camera,
                                                  const Eigen::Vector2d& distorted_px);

// The same camera at another image size (K scaled; distortion unchanged),
// e.g. 640x480 calibrations used for 160x120 likelihood images.
Camera ScaleCamera(const Camera& camera, int width, int height);

// A camera at `center_mm` looking at `target_mm`, world Y up, with the given
// horizontal field of view; no distortion.
Camera LookAtCamera(const Eigen::Vector3d& center_mm, const Eigen::Vector3d& target_mm, int width,
                    int height, double horizontal_fov_deg);

// OpenCV FileStorage YAML: keys image_width, image_height, camera_matrix (3x3),
// distortion_coefficients (1x5), rotation (3x3, cam_from_world), translation
// (3x1, mm), and optional name and ground_plane (1x4) (docs/formats/camera.md). Written by OpenCV;
// read with yaml-cpp, so a malformed file cannot hang OpenCV's parser.
// Reading validates (see Camera::Validate) and throws llctrack::Error
// "path: problem" on any missing key or bad value, "path:line:column:
// problem" on YAML syntax, control characters or invalid UTF-8.
Camera ReadCameraYaml(const std::string& path);
void WriteCameraYaml(const std::string& path, const Camera& camera);  // atomic

}  // namespace llctrack
