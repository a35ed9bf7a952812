#include "llctrack/synth/camera_placement.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

#include "llctrack/util/check_failure.h"
#include "llctrack/util/error.h"

namespace llctrack {

namespace {

constexpr double kMinTravelMm = 100.0;
constexpr double kNearestDepthMm = 100.0;  // a point closer than this counts as not in view

double DepthInCamera(const Camera& camera, const Eigen::Vector3d& point) {
  return (camera.R * point + camera.t).z();
}

// Rotation about +Y by `degrees` (right-handed), applied to a ground direction.
Eigen::Vector3d RotateAboutY(const Eigen::Vector3d& direction, double degrees) {
  return Eigen::AngleAxisd(degrees * M_PI / 180.0, Eigen::Vector3d::UnitY()) * direction;
}

Camera CameraAt(const Eigen::Vector3d& target, const Eigen::Vector3d& ground_direction,
                double distance, const CameraRigOptions& options) {
  Eigen::Vector3d center = target + distance * ground_direction;
  center.y() = options.lens_height_mm;
  return LookAtCamera(center, target, options.width, options.height, options.horizontal_fov_deg);
}

// The smallest distance (>= options.min_distance_mm) at which every point fits.
// Apparent size goes as 1 / depth, so scaling the distance by the fit ratio
// is a contraction for a body that is small next to the distance; a few
// iterations converge, and the final loop enlarges until the fit is verified.
double FitDistance(const Eigen::Vector3d& target, const Eigen::Vector3d& ground_direction,
                   const std::vector<Eigen::Vector3d>& points, const CameraRigOptions& options) {
  double distance = options.min_distance_mm;
  for (int iteration = 0; iteration < 40; ++iteration) {
    const double ratio = ViewFitRatio(CameraAt(target, ground_direction, distance, options), points,
                                      options.margin_fraction);
    if (!std::isfinite(ratio)) {
      distance *= 2.0;
      continue;
    }
    const double next = std::max(options.min_distance_mm, distance * ratio);
    const bool converged = std::abs(next - distance) < 1e-3 * distance;
    distance = next;
    if (converged) break;
  }
  for (int iteration = 0; iteration < 200; ++iteration) {
    if (ViewFitRatio(CameraAt(target, ground_direction, distance, options), points,
                     options.margin_fraction) <= 1.0)
      return distance;
    distance *= 1.02;
  }
  LLCTRACK_CHECK(false) << "no camera distance fits the body in view";
  return distance;
}

}  // namespace

bool CameraRigOptions::Check(std::string* error) const {
  const CheckFailure fail(error);
  if (num_cameras < 1) return fail("the number of cameras must be at least 1");
  if (width < 16 || height < 16) return fail("the image size must be at least 16x16 pixels");
  if (!(horizontal_fov_deg > 1.0 && horizontal_fov_deg < 170.0))
    return fail("the horizontal field of view must be in (1, 170) degrees");
  if (!(margin_fraction >= 0.0 && margin_fraction < 0.9))
    return fail("the image margin fraction must be in [0, 0.9)");
  if (!(min_distance_mm > 0.0) || !std::isfinite(lens_height_mm))
    return fail("the camera distance and height must be finite and positive");
  return true;
}

Eigen::Vector3d EstimateWalkDirection(const std::vector<Eigen::Vector3d>& pelvis_mm) {
  const Eigen::Vector3d forward = Eigen::Vector3d::UnitZ();
  if (pelvis_mm.size() < 2) return forward;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const Eigen::Vector3d& p : pelvis_mm) mean += Eigen::Vector2d(p.x(), p.z());
  mean /= static_cast<double>(pelvis_mm.size());
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (const Eigen::Vector3d& p : pelvis_mm) {
    const Eigen::Vector2d d = Eigen::Vector2d(p.x(), p.z()) - mean;
    scatter += d * d.transpose();
  }
  const Eigen::Vector3d travel = pelvis_mm.back() - pelvis_mm.front();
  if (Eigen::Vector2d(travel.x(), travel.z()).norm() < kMinTravelMm) return forward;
  // The principal axis is robust to the sideways sway of the pelvis.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver(scatter);
  Eigen::Vector2d axis = solver.eigenvectors().col(1);
  if (axis.dot(Eigen::Vector2d(travel.x(), travel.z())) < 0.0) axis = -axis;
  return Eigen::Vector3d(axis.x(), 0.0, axis.y()).normalized();
}

double ViewFitRatio(const Camera& camera, const std::vector<Eigen::Vector3d>& points_mm,
                    double margin_fraction) {
  const double cx = camera.K(0, 2), cy = camera.K(1, 2);
  const double keep = 1.0 - margin_fraction;
  // Allowed reach from the principal point towards each border.
  const double left = cx * keep, right = (camera.width - 1 - cx) * keep;
  const double top = cy * keep, bottom = (camera.height - 1 - cy) * keep;
  double worst = 0.0;
  for (const Eigen::Vector3d& p : points_mm) {
    if (DepthInCamera(camera, p) < kNearestDepthMm) return std::numeric_limits<double>::infinity();
    const Eigen::Vector2d px = camera.ProjectPinhole(p);
    const double du = px.x() - cx, dv = px.y() - cy;
    worst = std::max(worst, du >= 0 ? du / right : -du / left);
    worst = std::max(worst, dv >= 0 ? dv / bottom : -dv / top);
  }
  return worst;
}

bool AllPointsInView(const Camera& camera, const std::vector<Eigen::Vector3d>& points_mm,
                     double margin_px) {
  for (const Eigen::Vector3d& p : points_mm) {
    if (DepthInCamera(camera, p) < kNearestDepthMm) return false;
    const Eigen::Vector2d px = camera.Project(p);
    if (!(px.x() >= margin_px && px.y() >= margin_px && px.x() <= camera.width - 1 - margin_px &&
          px.y() <= camera.height - 1 - margin_px))
      return false;
  }
  return true;
}

std::vector<Camera> PlaceCamerasAroundWalk(const std::vector<Eigen::Vector3d>& body_points_mm,
                                           const std::vector<Eigen::Vector3d>& pelvis_mm,
                                           const CameraRigOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw Error("camera rig: " + why);
  if (body_points_mm.empty()) throw Error("camera rig: the clip has no body points to frame");
  Eigen::Vector3d low = body_points_mm.front(), high = body_points_mm.front();
  for (const Eigen::Vector3d& p : body_points_mm) {
    low = low.cwiseMin(p);
    high = high.cwiseMax(p);
  }
  const Eigen::Vector3d target = 0.5 * (low + high);
  const Eigen::Vector3d walk = EstimateWalkDirection(pelvis_mm);
  std::vector<Camera> cameras;
  for (int k = 0; k < options.num_cameras; ++k) {
    const Eigen::Vector3d direction =
        RotateAboutY(walk, options.first_azimuth_deg + 360.0 * k / options.num_cameras);
    const double distance = FitDistance(target, direction, body_points_mm, options);
    Camera camera = CameraAt(target, direction, distance, options);
    camera.name = "cam" + std::to_string(k);
    cameras.push_back(camera);
  }
  return cameras;
}

}  // namespace llctrack
