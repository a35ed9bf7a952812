// Draws a ColoredMesh through a camera's pinhole with OpenGL, headless, on
// the render module's GlContext (render/gl_context.h) with the shaders
// shaders/synth_mesh.vert.glsl and shaders/synth_mesh.frag.glsl.
//
// Shading: colour * (ambient + (1 - ambient) * max(0, n . l)) per fragment
// (Lambert + ambient) with one directional light; depth-tested; no culling
// (the person's primitives overlap, and the near plane may cut one).
// Distortion is not drawn (the caller warps the finished frame).
//
// Images: CV_32FC4, channels B, G, R, coverage (1 where the mesh covers the
// pixel centre, 0 elsewhere, where B = G = R = 0 too, so averaging pixels
// gives premultiplied colour); top-down (row 0 = the image's top row).
//
// Threads: the renderer owns its GlContext, so create and use it on one thread.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <opencv2/core.hpp>

#include "llctrack/camera/camera.h"
#include "llctrack/synth/body_mesh.h"

namespace llctrack {

class MeshRenderer {
 public:
  // Creates the OpenGL context and compiles the program. Throws
  // llctrack::Error when no context can be made or the shaders fail.
  MeshRenderer();
  ~MeshRenderer();
  MeshRenderer(const MeshRenderer&) = delete;
  MeshRenderer& operator=(const MeshRenderer&) = delete;

  // The shaded mesh as seen by `camera`, camera.width x camera.height pixels
  // (one offscreen target per image size is kept between calls).
  // light_direction: unit world vector towards the light.
  cv::Mat Render(const ColoredMesh& mesh, const Camera& camera,
                 const Eigen::Vector3d& light_direction, double ambient);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The OpenGL clip-from-world matrix (column vectors) that puts world point X
// at the camera's pinhole pixel (u, v) (OpenCV conventions, skew included):
//   x_ndc = (2 u + 1) / width - 1,   y_ndc = (2 v + 1) / height - 1,
// i.e. image row 0 at the bottom of NDC, which is the first row read back
// (render/gl_context.h), so images need no flip. Depth: z_cam = near_mm -> -1,
// far_mm -> +1.
Eigen::Matrix4d GlClipFromWorld(const Camera& camera, double near_mm, double far_mm);

}  // namespace llctrack
