// Import of a Tsai camera calibration (R. Y. Tsai, "A versatile camera
// calibration technique...", IEEE J. Robotics and Automation 3(4), 1987, in
// the parameterisation of Reg Willson's implementation), as PETS 2009
// publishes it: an XML file
//   <Camera name="View_001">
//     <Geometry width= height= ncx= nfx= dx= dy= [dpx= dpy=]/>
//     <Intrinsic focal= kappa1= cx= cy= sx=/>
//     <Extrinsic tx= ty= tz= rx= ry= rz=/>
//   </Camera>
// (docs/formats/camera.md, "Tsai calibration files").
//
// Tsai's model, world point X (mm, the file's world: Z up, ground Z = 0) to
// frame-buffer pixel (u, v):
//   x_cam = R X + T,          R = Rz(rz) Ry(ry) Rx(rx)  (rotations about the axes, radians)
//   Xu = f x/z, Yu = f y/z    undistorted sensor coordinates, mm
//   Xu = Xd (1 + kappa1 r^2), Yu = Yd (1 + kappa1 r^2), r^2 = Xd^2 + Yd^2
//                             (distorted -> undistorted, the reverse of OpenCV)
//   u = sx Xd / dpx + Cx,     v = Yd / dpy + Cy,   dpx = dx ncx / nfx, dpy = dy
// Pixel (0,0) is taken as the centre of the top-left pixel, as in OpenCV.
#pragma once

#include <Eigen/Core>
#include <string>

#include "llctrack/camera/camera.h"

namespace llctrack {

struct TsaiCamera {
  std::string name;  // the <Camera name=...> attribute, may be empty
  int width = 0;     // image size, pixels
  int height = 0;
  double ncx = 0.0;             // sensor elements in x
  double nfx = 0.0;             // frame-buffer pixels in x
  double dx_mm = 0.0;           // sensor element size in x, mm
  double dy_mm = 0.0;           // sensor element size in y, mm
  double focal_mm = 0.0;        // f, effective focal length
  double kappa1_per_mm2 = 0.0;  // radial distortion, 1/mm^2
  double cx_px = 0.0;           // principal point, pixels
  double cy_px = 0.0;
  double sx = 1.0;  // horizontal scale factor (uncertainty of dpx)
  Eigen::Vector3d translation_mm = Eigen::Vector3d::Zero();  // T, cam_from_world
  Eigen::Vector3d rotation_rad = Eigen::Vector3d::Zero();    // rx, ry, rz

  double DpxMm() const { return dx_mm * ncx / nfx; }  // effective pixel width, mm
  double DpyMm() const { return dy_mm; }              // effective pixel height, mm
  // cam_from_world rotation R = Rz(rz) Ry(ry) Rx(rx) of Tsai's world.
  Eigen::Matrix3d Rotation() const;
  // Tsai's model above: the distorted pixel of a point of the file's world
  // (mm); the point must be in front of the camera.
  Eigen::Vector2d Project(const Eigen::Vector3d& tsai_world_mm) const;
  // Undistorted sensor coordinates (Xu, Yu), mm, of a distorted pixel: the
  // closed-form direction of Tsai's distortion.
  Eigen::Vector2d UndistortedSensorMm(const Eigen::Vector2d& pixel) const;
};

// Reads a Tsai XML file. Throws llctrack::Error "path: problem" or
// "path:line[:column]: problem" for a missing file, malformed XML, a missing
// element or attribute, a value that is not a finite number, an image size
// that is not a positive integer, non-positive f, dx, dy, ncx, nfx or sx, a
// rotation angle outside [-100, 100] radians, and
// dpx/dpy attributes (optional) that disagree with dx ncx / nfx and dy by more
// than 1e-6 relative.
TsaiCamera ReadTsaiXml(const std::string& path);

// Our world from the file's: x = X, y = Z, z = -Y (a rotation, det +1), so
// Tsai's Z-up world with ground Z = 0 becomes our Y-up world with ground y = 0.
Eigen::Matrix3d WorldFromTsaiWorld();

struct TsaiImportOptions {
  // Spacing of the pixel grid over the whole image on which the OpenCV
  // distortion (k1, k2, k3; p1 = p2 = 0) is fitted to Tsai's, pixels, > 0.
  double fit_grid_step_px = 4.0;
  bool Check(std::string* error) const;
};

struct TsaiImportSummary {
  int fit_samples = 0;      // grid pixels in the fit
  double fit_rms_px = 0.0;  // RMS over the grid of |OpenCV pixel - Tsai pixel|, pixels
  double fit_max_px = 0.0;  // the largest such distance, pixels
};

// The same camera in our conventions: K = [f sx / dpx, 0, Cx; 0, f / dpy, Cy;
// 0 0 1]; R = R_tsai WorldFromTsaiWorld()^T, t = T; OpenCV radial
// coefficients k1 k2 k3 fitted by linear least squares so that, on a grid of
// pixels over the image, distorting Tsai's undistorted point lands on the
// pixel (residuals in pixels, reported in `summary`); ground_plane y = 0
// (normal +Y). Throws llctrack::Error naming `source` when the camera centre
// is not above the ground Z = 0 (the file's world is then not Z up) or the
// fitted distortion is not invertible over the image.
Camera CameraFromTsai(const TsaiCamera& tsai, const std::string& source,
                      const TsaiImportOptions& options = {}, TsaiImportSummary* summary = nullptr);

}  // namespace llctrack
