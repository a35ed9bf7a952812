// Rasterises posed cylinder bodies (body/cylinder.h) into part-label and
// silhouette images with OpenGL (headless, see gl_context.h).
//
// Each tapered cylinder is one instance of a tessellated unit mesh (side +
// both caps); all cylinders of all requested views are drawn by ONE instanced
// draw call per pass, with the per-instance data (endpoints in the camera
// frame, radii, intrinsics, label, layer) in an instance buffer.
//
// Camera model: the undistorted pinhole (K, R, t) of llctrack::Camera; lens
// distortion is NOT drawn. Callers undistort observed images (or compare in
// undistorted pixel coordinates) before matching against these renders.
// Pixel (u, v) of an output image is the pinhole pixel with centre (u, v)
// (OpenCV's convention); images are top-down (row 0 = top). A pixel is covered
// when its centre is inside a projected triangle (GL rasterisation rules).
// Labels: the visible (nearest to the camera, depth-tested) part's
// BodyPart + 1; 0 is background. Silhouettes: 255 where any part is visible.
//
// Geometry nearer than near_mm (camera z) is clipped away, so a body partly
// behind the camera renders its visible remainder correctly (with
// RenderOptions::cull_back_faces off, see there).
//
// Determinism: a view's pixels depend only on its own request (body, camera,
// region), never on the other requests of the batch, its position in the
// batch, the batch size or the pass split: each view is rasterised in its own
// layer of a layered framebuffer with identical transforms (see renderer.cc).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "llctrack/body/cylinder.h"
#include "llctrack/camera/camera.h"
#include "llctrack/render/gl_context.h"

namespace llctrack {

struct RenderOptions {
  // Facets around each cylinder. The facet polygon's circumradius is enlarged
  // so its mean projected width equals the true circle's (perimeter match).
  // Each cylinder has 4 * slices triangles; in llvmpipe the time per view is
  // about proportional to the triangle count.
  int slices = 24;
  // Depth range, camera z in mm. Body parts nearer than near_mm are clipped.
  double near_mm = 50.0;
  double far_mm = 100000.0;
  // Skip the faces turned away from the camera (about half the triangles,
  // and the triangle count is what costs in llvmpipe). Each cylinder is a
  // closed convex mesh, so this changes nothing when the camera is outside
  // every part; turn it off if a part can contain the camera or be cut by the
  // near plane, whose cut would otherwise show the (culled) interior as a hole.
  bool cull_back_faces = true;
  // Memory for one pass (label + depth layers, 5 bytes per pixel); bigger
  // batches are split into several passes (each one draw + one read-back).
  // The renderer keeps its largest target between calls (destroy it to free).
  std::int64_t max_pass_bytes = std::int64_t{512} << 20;

  bool Check(std::string* error) const;
};

struct RenderedView {
  cv::Mat silhouette;  // CV_8UC1, 0 or 255
  cv::Mat labels;      // CV_8UC1, BodyPart + 1, 0 = background
};

// One view of the batched atlas path: the pinhole image of `body` seen by
// `camera`, cropped to `roi` (pixels of `camera`'s image; it may extend past
// the image, pixels outside the image are rendered too). The tile is
// roi.width x roi.height pixels; tile pixel (i, j) = image pixel
// (roi.x + i, roi.y + j). Scale the camera first (ScaleCamera) to render at
// another resolution.
struct TileRequest {
  BodyGeometry body;
  Camera camera;
  cv::Rect roi;
};

struct TileAtlas {
  cv::Mat labels;               // CV_8UC1; pixels outside every tile are 0
  std::vector<cv::Rect> tiles;  // tiles[i]: where request i lies in `labels`
  int passes = 0;               // draw + read-back passes used
  cv::Mat storage;  // the bytes `labels` lies in (RenderTiles into an atlas reuses them)

  // Request i's label tile (a view into `labels`, no copy).
  cv::Mat Tile(int i) const { return labels(tiles.at(static_cast<size_t>(i))); }
};

// The label layers of one GL pass of Renderer::DrawTiles, left on the GL side
// for a pass that reads them in place (e.g. a compute shader): requests
// [first, first + count) occupy layers 0 .. count - 1 of `texture` (a
// GL_TEXTURE_2D_ARRAY of GL_R8UI labels, window rows = tile rows), request
// first + i's tile at the top-left of layer i. Texels of a layer beyond its
// tile's roi show the view beyond the roi, not background; layers and texels
// past `count` or the pass's width x height are stale.
struct LabelLayers {
  unsigned int texture = 0;  // a GLuint
  size_t first = 0;
  size_t count = 0;
  int width = 0;   // the pass's layer region: the largest roi width ...
  int height = 0;  // ... and height of the requests
};

class Renderer {
 public:
  // Compiles the shaders and makes the GL objects in `context`, which must be
  // current on the calling thread and outlive the renderer; use the renderer
  // on that thread only. Throws llctrack::Error when the options fail Check()
  // or the context lacks GL_ARB_shader_viewport_layer_array.
  explicit Renderer(GlContext& context, const RenderOptions& options = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  const RenderOptions& options() const;

  // The whole image of `camera` scaled to width x height (ScaleCamera).
  // Equal, pixel for pixel, to RenderTiles of the scaled camera with
  // roi = (0, 0, width, height).
  RenderedView Render(const BodyGeometry& body, const Camera& camera, int width, int height);

  // Every request rendered into one atlas: requests laid out top to bottom,
  // request i at tiles[i] = (0, i * H, roi_i.width, roi_i.height) with H the
  // largest roi height (W the largest width is the atlas width). All requests
  // of a pass are drawn by one instanced draw call and read back by one
  // glGetTexImage of the layered target. Throws llctrack::Error for an empty
  // roi, one larger than the GL limits, or a cylinder with a non-finite
  // endpoint or a negative or non-finite radius.
  TileAtlas RenderTiles(const std::vector<TileRequest>& requests);
  // The same into *atlas, whose storage it reuses when large enough (no
  // allocation batch after batch); earlier views of atlas->labels see the
  // new labels.
  void RenderTiles(const std::vector<TileRequest>& requests, TileAtlas* atlas);

  // The drawing of RenderTiles without the read-back: after each GL pass
  // (every pass has the same layer region, at most the renderer's layer
  // limit of layers), per_pass(layers) runs with the context current and may
  // read the layers; the next pass overwrites them. Same errors as
  // RenderTiles; nothing is drawn for an empty request list.
  void DrawTiles(const std::vector<TileRequest>& requests,
                 const std::function<void(const LabelLayers&)>& per_pass);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// label != 0 -> 255, for a labels image or atlas.
cv::Mat SilhouetteFromLabels(const cv::Mat& labels);

}  // namespace llctrack
