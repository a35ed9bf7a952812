#include "llctrack/camera/camera.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "llctrack/util/error.h"

namespace llctrack {
namespace {

// Normalised (z = 1) image coordinates -> distorted normalised coordinates,
// OpenCV's model: radial (k1 k2 k3) and tangential (p1 p2).
Eigen::Vector2d Distort(const Eigen::Matrix<double, 5, 1>& d, const Eigen::Vector2d& p) {
  const double k1 = d[0], k2 = d[1], p1 = d[2], p2 = d[3], k3 = d[4];
  const double x = p.x(), y = p.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  return {x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
          y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y};
}

// d Distort / d p (2x2), for the Newton inverse in Undistort().
Eigen::Matrix2d DistortJacobian(const Eigen::Matrix<double, 5, 1>& d, const Eigen::Vector2d& p) {
  const double k1 = d[0], k2 = d[1], p1 = d[2], p2 = d[3], k3 = d[4];
  const double x = p.x(), y = p.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const double dradial_dr2 = k1 + r2 * (2.0 * k2 + 3.0 * r2 * k3);
  Eigen::Matrix2d j;
  j(0, 0) = radial + 2.0 * x * x * dradial_dr2 + 2.0 * p1 * y + 6.0 * p2 * x;
  j(0, 1) = 2.0 * x * y * dradial_dr2 + 2.0 * p1 * x + 2.0 * p2 * y;
  j(1, 0) = 2.0 * x * y * dradial_dr2 + 2.0 * p1 * x + 2.0 * p2 * y;
  j(1, 1) = radial + 2.0 * y * y * dradial_dr2 + 6.0 * p1 * y + 2.0 * p2 * x;
  return j;
}

Eigen::Vector2d PixelFromNormalized(const Eigen::Matrix3d& K, const Eigen::Vector2d& p) {
  return {K(0, 0) * p.x() + K(0, 2), K(1, 1) * p.y() + K(1, 2)};
}

Eigen::Vector2d NormalizedFromPixel(const Eigen::Matrix3d& K, const Eigen::Vector2d& px) {
  return {(px.x() - K(0, 2)) / K(0, 0), (px.y() - K(1, 2)) / K(1, 1)};
}

template <typename Derived>
bool AllFinite(const Eigen::MatrixBase<Derived>& m) {
  return m.allFinite();
}

// Why OpenCV's distortion `d` cannot be a lens's over the image of `camera`
// (empty when it can): walking the undistorted radius r outwards until the
// distorted radius reaches the farthest corner, the radial factor stays in
// [1/kMaxDistortionScale, kMaxDistortionScale], the distorted radius grows
// with r, and the tangential shift, at most 3 (|p1| + |p2|) r^2, stays within
// kMaxTangentialShift r.
std::string DistortionProblem(const Camera& camera) {
  const Eigen::Matrix<double, 5, 1>& d = camera.distortion;
  if ((d.array() == 0.0).all()) return "";
  const double k1 = d[0], k2 = d[1], p1 = d[2], p2 = d[3], k3 = d[4];
  const double fx = camera.K(0, 0), fy = camera.K(1, 1);
  const double dx = std::max(camera.K(0, 2), camera.width - camera.K(0, 2)) / fx;
  const double dy = std::max(camera.K(1, 2), camera.height - camera.K(1, 2)) / fy;
  const double corner = std::hypot(dx, dy);
  if (!(corner > 0.0)) return "";
  const int steps = 2000;
  const double step = kMaxDistortionScale * corner / steps;
  double previous = 0.0;
  for (int i = 1; i <= steps; ++i) {
    const double r = i * step, r2 = r * r;
    const double factor = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
    std::ostringstream why;
    why << "distortion_coefficients ";
    if (!(factor >= 1.0 / kMaxDistortionScale && factor <= kMaxDistortionScale)) {
      why << "scale the radius by " << factor << " inside the image (at most "
          << kMaxDistortionScale << "x either way for a lens)";
      return why.str();
    }
    if (!(r * factor > previous)) {
      why << "fold the image over inside it (the distorted radius stops growing)";
      return why.str();
    }
    if (!(3.0 * (std::abs(p1) + std::abs(p2)) * r <= kMaxTangentialShift)) {
      why << "shift points tangentially by more than " << kMaxTangentialShift
          << " of their distance from the principal point inside the image";
      return why.str();
    }
    previous = r * factor;
    if (previous >= corner) break;
  }
  return "";
}

}  // namespace

Eigen::Isometry3d Camera::CamFromWorld() const {
  Eigen::Isometry3d cam_from_world = Eigen::Isometry3d::Identity();
  cam_from_world.linear() = R;
  cam_from_world.translation() = t;
  return cam_from_world;
}

Eigen::Vector3d Camera::CenterInWorld() const { return -R.transpose() * t; }

Eigen::Vector2d Camera::Project(const Eigen::Vector3d& world_mm) const {
  const Eigen::Vector3d cam = R * world_mm + t;
  const Eigen::Vector2d normalized(cam.x() / cam.z(), cam.y() / cam.z());
  return PixelFromNormalized(K, Distort(distortion, normalized));
}

Eigen::Vector2d Camera::ProjectPinhole(const Eigen::Vector3d& world_mm) const {
  const Eigen::Vector3d cam = R * world_mm + t;
  return PixelFromNormalized(K, Eigen::Vector2d(cam.x() / cam.z(), cam.y() / cam.z()));
}

Eigen::Vector2d Camera::Undistort(const Eigen::Vector2d& distorted_px) const {
  if (!HasDistortion()) return distorted_px;
  const Eigen::Vector2d target = NormalizedFromPixel(K, distorted_px);
  // Newton's method on Distort(p) = target, started at the distorted point.
  // It converges in a few steps for any calibration whose distortion is
  // monotonic over the image (the only ones that can be inverted at all);
  // OpenCV's fixed-point iteration is slower and fails for strong barrel
  // distortion near the corners.
  Eigen::Vector2d p = target;
  constexpr int kMaxIterations = 50;
  for (int i = 0; i < kMaxIterations; ++i) {
    const Eigen::Vector2d residual = Distort(distortion, p) - target;
    if (residual.squaredNorm() < 1e-26) break;
    const Eigen::Matrix2d jacobian = DistortJacobian(distortion, p);
    const double det = jacobian.determinant();
    if (!(std::abs(det) > 1e-12)) break;  // distortion folds over here: keep the best estimate
    p -= jacobian.inverse() * residual;
  }
  return PixelFromNormalized(K, p);
}

bool Camera::HasDistortion() const { return (distortion.array() != 0.0).any(); }

void Camera::Validate(const std::string& source) const {
  if (width <= 0 || height <= 0) {
    std::ostringstream problem;
    problem << "image size " << width << "x" << height << " is not positive";
    ThrowFileError(source, problem.str());
  }
  if (width > kMaxImageSide || height > kMaxImageSide) {
    ThrowFileError(source, "image size " + std::to_string(width) + "x" + std::to_string(height) +
                               " is larger than " + std::to_string(kMaxImageSide) +
                               " pixels a side");
  }
  if (!AllFinite(K)) ThrowFileError(source, "camera_matrix has a non-finite value");
  if (!AllFinite(distortion)) {
    ThrowFileError(source, "distortion_coefficients has a non-finite value");
  }
  if (!AllFinite(R)) ThrowFileError(source, "rotation has a non-finite value");
  if (!AllFinite(t)) ThrowFileError(source, "translation has a non-finite value");
  if (ground_plane) {
    if (!AllFinite(*ground_plane)) ThrowFileError(source, "ground_plane has a non-finite value");
    const double normal_length = ground_plane->head<3>().norm();
    if (!(std::abs(normal_length - 1.0) <= 1e-6)) {
      ThrowFileError(source, "ground_plane normal (nx, ny, nz) has length " +
                                 std::to_string(normal_length) + ", not 1");
    }
  }
  if (!(K(0, 0) > 0.0) || !(K(1, 1) > 0.0)) {
    ThrowFileError(source, "camera_matrix focal lengths must be positive");
  }
  if (K(1, 0) != 0.0 || K(2, 0) != 0.0 || K(2, 1) != 0.0 || K(2, 2) != 1.0) {
    ThrowFileError(source, "camera_matrix must have last row [0 0 1] and K(1,0) = 0");
  }
  if (K(0, 1) != 0.0) {
    // cv::projectPoints ignores skew; accepting it would make Project() and
    // OpenCV disagree.
    ThrowFileError(source, "camera_matrix has non-zero skew (OpenCV's model has none)");
  }
  if (!(std::abs(K.determinant()) > 1e-12)) ThrowFileError(source, "camera_matrix is singular");
  // Plausible for a real lens on this image: the principal point inside the
  // image, a field of view between about 0.1 and 175 degrees, square-ish pixels.
  if (!(K(0, 2) >= 0 && K(0, 2) <= width && K(1, 2) >= 0 && K(1, 2) <= height)) {
    ThrowFileError(source, "principal point (" + std::to_string(K(0, 2)) + ", " +
                               std::to_string(K(1, 2)) + ") lies outside the " +
                               std::to_string(width) + "x" + std::to_string(height) + " image");
  }
  const double side = std::max(width, height);
  for (const double focal : {K(0, 0), K(1, 1)}) {
    if (!(focal >= kMinFocalPerSide * side && focal <= kMaxFocalPerSide * side)) {
      ThrowFileError(source, "focal length " + std::to_string(focal) + " px is implausible for a " +
                                 std::to_string(width) + "x" + std::to_string(height) +
                                 " image (expected " + std::to_string(kMinFocalPerSide * side) +
                                 " to " + std::to_string(kMaxFocalPerSide * side) + ")");
    }
  }
  if (!(K(0, 0) / K(1, 1) <= kMaxPixelAspect && K(1, 1) / K(0, 0) <= kMaxPixelAspect)) {
    ThrowFileError(source, "focal lengths fx " + std::to_string(K(0, 0)) + " and fy " +
                               std::to_string(K(1, 1)) + " differ by more than a factor " +
                               std::to_string(static_cast<int>(kMaxPixelAspect)));
  }
  if (!(t.norm() <= kMaxTranslationMm)) {
    ThrowFileError(source, "translation of " + std::to_string(t.norm()) +
                               " mm is implausible (at most " +
                               std::to_string(static_cast<int>(kMaxTranslationMm)) + " mm)");
  }
  const std::string distortion_problem = DistortionProblem(*this);
  if (!distortion_problem.empty()) ThrowFileError(source, distortion_problem);
  constexpr double kRotationTolerance = 1e-6;
  const double orthonormality_error =
      (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(orthonormality_error <= kRotationTolerance)) {
    ThrowFileError(source, "rotation is not orthonormal (max |R^T R - I| = " +
                               std::to_string(orthonormality_error) + ")");
  }
  if (!(std::abs(R.determinant() - 1.0) <= kRotationTolerance)) {
    ThrowFileError(source, "rotation has determinant " + std::to_string(R.determinant()) +
                               ", not +1 (a reflection)");
  }
}

std::optional<double> HorizontalGroundY(const Camera& camera, const std::string& source) {
  if (!camera.ground_plane) return std::nullopt;
  const Eigen::Vector4d& plane = *camera.ground_plane;
  if (!((plane.head<3>() - Eigen::Vector3d::UnitY()).cwiseAbs().maxCoeff() <= 1e-6)) {
    std::ostringstream problem;
    problem << "ground_plane normal (" << plane[0] << ", " << plane[1] << ", " << plane[2]
            << ") is not world +Y; tracking needs a horizontal ground in its Y-up world";
    ThrowFileError(source, problem.str());
  }
  // n = +Y: y + d = 0.
  return -plane[3];
}

std::optional<Eigen::Vector3d> PlanePointAtPixel(const Camera& camera, const Eigen::Vector4d& plane,
                                                 const Eigen::Vector2d& distorted_px) {
  const Eigen::Vector2d normalized = NormalizedFromPixel(camera.K, camera.Undistort(distorted_px));
  const Eigen::Vector3d direction = camera.R.transpose() * normalized.homogeneous();
  const Eigen::Vector3d center = camera.CenterInWorld();
  const Eigen::Vector3d normal = plane.head<3>();
  const double denominator = normal.dot(direction);
  if (!(std::abs(denominator) > 1e-12)) return std::nullopt;
  const double depth = -(normal.dot(center) + plane[3]) / denominator;
  if (!(depth > 0.0)) return std::nullopt;
  return Eigen::Vector3d(center + depth * direction);
}

std::optional<Eigen::Vector3d> GroundPointAtPixel(const Camera& camera,
                                                  const Eigen::Vector2d& distorted_px) {
  if (!camera.ground_plane) return std::nullopt;
  return PlanePointAtPixel(camera, *camera.ground_plane, distorted_px);
}

Camera ScaleCamera(const Camera& camera, int width, int height) {
  if (width <= 0 || height <= 0) {
    throw Error("ScaleCamera: target size " + std::to_string(width) + "x" + std::to_string(height) +
                " is not positive");
  }
  const double sx = static_cast<double>(width) / camera.width;
  const double sy = static_cast<double>(height) / camera.height;
  Camera scaled = camera;
  scaled.width = width;
  scaled.height = height;
  // Pixel centres sit at integers, so the image rectangle is
  // [-0.5, width - 0.5]; mapping edges onto edges gives u' = (u + 0.5) s - 0.5.
  scaled.K(0, 0) = camera.K(0, 0) * sx;
  scaled.K(1, 1) = camera.K(1, 1) * sy;
  scaled.K(0, 2) = (camera.K(0, 2) + 0.5) * sx - 0.5;
  scaled.K(1, 2) = (camera.K(1, 2) + 0.5) * sy - 0.5;
  return scaled;
}

Camera LookAtCamera(const Eigen::Vector3d& center_mm, const Eigen::Vector3d& target_mm, int width,
                    int height, double horizontal_fov_deg) {
  if (width <= 0 || height <= 0) throw Error("LookAtCamera: image size is not positive");
  if (!(horizontal_fov_deg > 0.0 && horizontal_fov_deg < 180.0)) {
    throw Error("LookAtCamera: horizontal field of view must be in (0, 180) degrees");
  }
  const Eigen::Vector3d forward = target_mm - center_mm;
  if (!(forward.norm() > 0.0)) throw Error("LookAtCamera: centre and target coincide");
  const Eigen::Vector3d z_axis = forward.normalized();
  // Image y points down, i.e. along world -Y projected off the viewing axis.
  const Eigen::Vector3d world_down(0.0, -1.0, 0.0);
  const Eigen::Vector3d down_off_axis = world_down - world_down.dot(z_axis) * z_axis;
  if (!(down_off_axis.norm() > 1e-9)) {
    throw Error("LookAtCamera: viewing direction is parallel to world Y (roll is undefined)");
  }
  const Eigen::Vector3d y_axis = down_off_axis.normalized();
  const Eigen::Vector3d x_axis = y_axis.cross(z_axis);

  Camera camera;
  camera.width = width;
  camera.height = height;
  camera.R.row(0) = x_axis.transpose();
  camera.R.row(1) = y_axis.transpose();
  camera.R.row(2) = z_axis.transpose();
  camera.t = -camera.R * center_mm;
  constexpr double kPi = 3.14159265358979323846;
  const double focal = 0.5 * width / std::tan(0.5 * horizontal_fov_deg * kPi / 180.0);
  camera.K << focal, 0.0, 0.5 * (width - 1), 0.0, focal, 0.5 * (height - 1), 0.0, 0.0, 1.0;
  return camera;
}

}  // namespace llctrack
