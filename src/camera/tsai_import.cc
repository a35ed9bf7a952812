// Tsai calibration files (include/llctrack/camera/tsai_import.h).
#include "llctrack/camera/tsai_import.h"

#include <Eigen/Dense>
#include <cmath>
#include <sstream>

#include "llctrack/util/check_failure.h"
#include "llctrack/util/error.h"
#include "llctrack/util/xml.h"

namespace llctrack {
namespace {

// The first element named `name` whose parent is the root, or an error.
const XmlElement& ChildOfRoot(const std::vector<XmlElement>& elements, const std::string& name,
                              const std::string& path) {
  for (const XmlElement& element : elements) {
    if (element.parent == 0 && element.name == name) return element;
  }
  ThrowFileError(path, "missing element <" + name + "> inside <" + elements.front().name + ">");
}

int ImageSize(const XmlElement& element, const std::string& attribute, const std::string& path) {
  const double value = XmlNumber(element, attribute, path);
  if (!(value >= 1.0 && value <= 1e6 && value == std::floor(value))) {
    ThrowParseError(
        path, element.line,
        "<" + element.name + "> attribute '" + attribute + "' must be a positive integer (pixels)");
  }
  return static_cast<int>(value);
}

double Positive(const XmlElement& element, const std::string& attribute, const std::string& path) {
  const double value = XmlNumber(element, attribute, path);
  if (!(value > 0.0)) {
    ThrowParseError(path, element.line,
                    "<" + element.name + "> attribute '" + attribute + "' must be positive");
  }
  return value;
}

// A rotation angle in radians, within [-100, 100] (a few turns either way;
// beyond, the sine and cosine of the file's number mean nothing).
double Angle(const XmlElement& element, const std::string& attribute, const std::string& path) {
  const double value = XmlNumber(element, attribute, path);
  if (!(std::abs(value) <= 100.0)) {
    ThrowParseError(path, element.line,
                    "<" + element.name + "> attribute '" + attribute +
                        "' must be an angle in [-100, 100] radians");
  }
  return value;
}

// An optional attribute that repeats a derived value must agree with it.
void CheckDerived(const XmlElement& element, const std::string& attribute, double derived,
                  const std::string& path) {
  if (element.Attribute(attribute) == nullptr) return;
  const double value = XmlNumber(element, attribute, path);
  if (!(std::abs(value - derived) <= 1e-6 * std::abs(derived))) {
    std::ostringstream problem;
    problem.precision(10);
    problem << "<" << element.name << "> attribute '" << attribute << "' = " << value
            << " disagrees with " << derived << " from dx, dy, ncx, nfx";
    ThrowParseError(path, element.line, problem.str());
  }
}

// Radial factor of OpenCV's model, 1 + k1 rho + k2 rho^2 + k3 rho^3, rho = r^2.
double OpenCvRadial(const Eigen::Vector3d& k, double rho) {
  return 1.0 + rho * (k[0] + rho * (k[1] + rho * k[2]));
}

}  // namespace

Eigen::Matrix3d TsaiCamera::Rotation() const {
  return (Eigen::AngleAxisd(rotation_rad.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rotation_rad.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rotation_rad.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector2d TsaiCamera::Project(const Eigen::Vector3d& tsai_world_mm) const {
  const Eigen::Vector3d cam = Rotation() * tsai_world_mm + translation_mm;
  const Eigen::Vector2d undistorted = focal_mm * cam.head<2>() / cam.z();
  // Distorted radius r_d solves r_d (1 + kappa1 r_d^2) = r_u; Newton from r_u
  // converges for any distortion that is invertible at this radius.
  const double r_u = undistorted.norm();
  double r_d = r_u;
  for (int i = 0; i < 50; ++i) {
    const double step =
        (r_d * (1.0 + kappa1_per_mm2 * r_d * r_d) - r_u) / (1.0 + 3.0 * kappa1_per_mm2 * r_d * r_d);
    r_d -= step;
    if (std::abs(step) < 1e-15) break;
  }
  const Eigen::Vector2d distorted =
      r_u > 0.0 ? Eigen::Vector2d(undistorted * (r_d / r_u)) : Eigen::Vector2d(undistorted);
  return {sx * distorted.x() / DpxMm() + cx_px, distorted.y() / DpyMm() + cy_px};
}

Eigen::Vector2d TsaiCamera::UndistortedSensorMm(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d distorted((pixel.x() - cx_px) * DpxMm() / sx,
                                  (pixel.y() - cy_px) * DpyMm());
  return distorted * (1.0 + kappa1_per_mm2 * distorted.squaredNorm());
}

TsaiCamera ReadTsaiXml(const std::string& path) {
  const std::vector<XmlElement> elements = ReadXmlElements(path);
  if (elements.front().name != "Camera") {
    ThrowParseError(
        path, elements.front().line,
        "not a Tsai calibration (root element <" + elements.front().name + ">, expected <Camera>)");
  }
  TsaiCamera tsai;
  if (const std::string* name = elements.front().Attribute("name")) tsai.name = *name;
  const XmlElement& geometry = ChildOfRoot(elements, "Geometry", path);
  tsai.width = ImageSize(geometry, "width", path);
  tsai.height = ImageSize(geometry, "height", path);
  tsai.ncx = Positive(geometry, "ncx", path);
  tsai.nfx = Positive(geometry, "nfx", path);
  tsai.dx_mm = Positive(geometry, "dx", path);
  tsai.dy_mm = Positive(geometry, "dy", path);
  CheckDerived(geometry, "dpx", tsai.DpxMm(), path);
  CheckDerived(geometry, "dpy", tsai.DpyMm(), path);

  const XmlElement& intrinsic = ChildOfRoot(elements, "Intrinsic", path);
  tsai.focal_mm = Positive(intrinsic, "focal", path);
  tsai.kappa1_per_mm2 = XmlNumber(intrinsic, "kappa1", path);
  tsai.cx_px = XmlNumber(intrinsic, "cx", path);
  tsai.cy_px = XmlNumber(intrinsic, "cy", path);
  tsai.sx = Positive(intrinsic, "sx", path);

  const XmlElement& extrinsic = ChildOfRoot(elements, "Extrinsic", path);
  tsai.translation_mm = {XmlNumber(extrinsic, "tx", path), XmlNumber(extrinsic, "ty", path),
                         XmlNumber(extrinsic, "tz", path)};
  tsai.rotation_rad = {Angle(extrinsic, "rx", path), Angle(extrinsic, "ry", path),
                       Angle(extrinsic, "rz", path)};
  return tsai;
}

Eigen::Matrix3d WorldFromTsaiWorld() {
  Eigen::Matrix3d world_from_tsai;
  world_from_tsai << 1.0, 0.0, 0.0,  //
      0.0, 0.0, 1.0,                 //
      0.0, -1.0, 0.0;
  return world_from_tsai;
}

bool TsaiImportOptions::Check(std::string* error) const {
  const CheckFailure fail(error);
  if (!(fit_grid_step_px >= 0.5 && fit_grid_step_px <= 1000.0)) {
    return fail("fit_grid_step_px must be in [0.5, 1000] pixels (got ", fit_grid_step_px, ")");
  }
  return true;
}

Camera CameraFromTsai(const TsaiCamera& tsai, const std::string& source,
                      const TsaiImportOptions& options, TsaiImportSummary* summary) {
  std::string error;
  if (!options.Check(&error)) throw Error("TsaiImportOptions: " + error);
  const Eigen::Matrix3d cam_from_tsai_world = tsai.Rotation();
  const Eigen::Vector3d center_in_tsai_world =
      -cam_from_tsai_world.transpose() * tsai.translation_mm;
  if (!(center_in_tsai_world.z() > 0.0)) {
    std::ostringstream problem;
    problem << "the camera centre is at Z = " << center_in_tsai_world.z()
            << " mm, not above the ground Z = 0 (expected a Z-up world)";
    ThrowFileError(source, problem.str());
  }

  Camera camera;
  camera.name = tsai.name;
  camera.width = tsai.width;
  camera.height = tsai.height;
  const double fx = tsai.focal_mm * tsai.sx / tsai.DpxMm();
  const double fy = tsai.focal_mm / tsai.DpyMm();
  camera.K << fx, 0.0, tsai.cx_px, 0.0, fy, tsai.cy_px, 0.0, 0.0, 1.0;
  camera.R = cam_from_tsai_world * WorldFromTsaiWorld().transpose();
  camera.t = tsai.translation_mm;
  camera.ground_plane = Eigen::Vector4d(0.0, 1.0, 0.0, 0.0);

  // Linear least squares for k = (k1, k2, k3): for a grid pixel with
  // normalised distorted point p_d = (u - cx, v - cy) / (fx, fy) and Tsai's
  // undistorted point p_u = (Xu, Yu) / f, OpenCV's model gives the pixel
  // K (p_u (1 + k1 rho + k2 rho^2 + k3 rho^3)), rho = |p_u|^2; the residual
  // in pixels is linear in k.
  std::vector<Eigen::Vector2d> distorted, undistorted;
  for (double v = 0.0; v <= tsai.height - 1.0 + 1e-9; v += options.fit_grid_step_px) {
    for (double u = 0.0; u <= tsai.width - 1.0 + 1e-9; u += options.fit_grid_step_px) {
      distorted.emplace_back((u - tsai.cx_px) / fx, (v - tsai.cy_px) / fy);
      undistorted.push_back(tsai.UndistortedSensorMm({u, v}) / tsai.focal_mm);
    }
  }
  const Eigen::Index n = static_cast<Eigen::Index>(distorted.size());
  Eigen::MatrixXd design(2 * n, 3);
  Eigen::VectorXd rhs(2 * n);
  double rho_max = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector2d& p_u = undistorted[i];
    const double rho = p_u.squaredNorm();
    rho_max = std::max(rho_max, rho);
    for (int axis = 0; axis < 2; ++axis) {
      const double scale = axis == 0 ? fx : fy;
      design.row(2 * i + axis) << scale * p_u[axis] * rho, scale * p_u[axis] * rho * rho,
          scale * p_u[axis] * rho * rho * rho;
      rhs[2 * i + axis] = scale * (distorted[i][axis] - p_u[axis]);
    }
  }
  const Eigen::Vector3d k = design.colPivHouseholderQr().solve(rhs);
  camera.distortion << k[0], k[1], 0.0, 0.0, k[2];

  // r -> r (1 + k1 r^2 + k2 r^4 + k3 r^6) must increase over the image's radii,
  // or Camera::Undistort has no unique answer.
  for (int i = 0; i <= 1000; ++i) {
    const double rho = rho_max * i / 1000.0;
    const double slope = 1.0 + rho * (3.0 * k[0] + rho * (5.0 * k[1] + rho * 7.0 * k[2]));
    if (!(slope > 0.0)) {
      ThrowFileError(source, "the distortion folds over inside the image (kappa1 = " +
                                 std::to_string(tsai.kappa1_per_mm2) + " per mm^2)");
    }
  }

  if (summary != nullptr) {
    double sum_squares = 0.0, largest = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Vector2d offset =
          (undistorted[i] * OpenCvRadial(k, undistorted[i].squaredNorm()) - distorted[i])
              .cwiseProduct(Eigen::Vector2d(fx, fy));
      sum_squares += offset.squaredNorm();
      largest = std::max(largest, offset.norm());
    }
    summary->fit_samples = static_cast<int>(n);
    summary->fit_rms_px = std::sqrt(sum_squares / static_cast<double>(n));
    summary->fit_max_px = largest;
  }
  camera.Validate(source);
  return camera;
}

}  // namespace llctrack
