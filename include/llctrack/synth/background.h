// The static scene behind the synthetic person: a tiled ground plane, the
// walls of an open courtyard around the cameras, and sky above the walls.
//
// Everything is procedural and defined in world coordinates (seeded value
// noise), so every camera sees the same, consistent scene in true perspective
// and the scene is identical in every frame. Rendering is a per-pixel ray cast
// on the CPU (no GL needed), supersampled for anti-aliasing.
//
// Units and frames: world millimetres, Y up. Images: CV_32FC3, BGR (OpenCV's
// channel order), values in [0, 1].
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "llctrack/camera/camera.h"

namespace llctrack {

struct Backdrop {
  double ground_y_mm = 0.0;                             // the ground plane y = ground_y_mm
  Eigen::Vector3d center_mm = Eigen::Vector3d::Zero();  // courtyard centre (y ignored)
  Eigen::Vector3d forward = Eigen::Vector3d::UnitZ();   // courtyard long axis, horizontal unit
  double half_length_mm = 8000.0;                       // along `forward`
  double half_width_mm = 8000.0;                        // across
  double wall_height_mm = 2800.0;                       // above the ground
  double tile_size_mm = 600.0;
  // Base colours, BGR in [0, 1]; pale and greyish so the person stands out.
  Eigen::Vector3f ground_bgr{0.50f, 0.52f, 0.53f};
  Eigen::Vector3f wall_bgr{0.78f, 0.72f, 0.64f};
  std::uint64_t seed = 0;  // texture noise
};

// A courtyard that encloses every camera (and the walk) with `clearance_mm`
// to spare, aligned with the walking direction, ground at `ground_y_mm`;
// colours picked from pale palettes with `seed`.
Backdrop LayoutBackdrop(const std::vector<Camera>& cameras, const Eigen::Vector3d& walk_center_mm,
                        const Eigen::Vector3d& walk_direction, double ground_y_mm,
                        std::uint64_t seed, double clearance_mm = 1500.0);

// The scene through `camera`'s pinhole (distortion is ignored here; callers
// apply it to the whole composited frame). `samples_per_axis`^2 rays per pixel.
cv::Mat RenderBackdrop(const Camera& camera, const Backdrop& backdrop, int samples_per_axis = 2);

// Colour (BGR) seen along the world ray origin + s * direction, s > 0.
Eigen::Vector3f BackdropRadiance(const Backdrop& backdrop, const Eigen::Vector3d& origin_mm,
                                 const Eigen::Vector3d& direction);

// Smooth value noise in [0, 1] at a 2-D point, deterministic in (seed, x, y);
// sum of `octaves` octaves (each half the scale, half the amplitude).
float FractalNoise(std::uint64_t seed, double x, double y, int octaves);

}  // namespace llctrack
