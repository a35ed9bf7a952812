// Instanced, layered rasterisation of tapered cylinders into label atlases.
//
// Why layers: each view gets its own layer of a GL_TEXTURE_2D_ARRAY target
// (gl_Layer from the vertex shader) and every view uses the same fixed S x S
// viewport, so a view's window coordinates are computed by exactly the same
// float operations whatever its position in the batch. Packing views side by
// side in one 2-D atlas would add a per-view pixel offset before the GL snaps
// vertices to its sub-pixel grid, and rounding at the larger coordinates could
// flip edge pixels: a tile would then differ from the same view rendered
// alone.
#include "llctrack/render/renderer.h"

#include <algorithm>
#include <cmath>

#include "llctrack/render/gl.h"
#include "llctrack/util/check_failure.h"
#include "llctrack/util/error.h"
#include "render/cylinder_mesh.h"

namespace llctrack {
namespace {

// The fixed viewport (pixels). Tile pixel (i, j) is window pixel (i, j); a
// tile may be at most this large. A power of two keeps 2 / S exact.
constexpr int kViewportSize = 8192;

// Per-instance attributes, matching cylinder_labels.vert.glsl.
struct Instance {
  float start_radius[4];
  float end_radius[4];
  float intrinsics[4];
  std::int32_t layer_label[2];
};
static_assert(sizeof(Instance) == 56, "Instance must be tightly packed");

enum AttributeLocation : GLuint {
  kUnitVertex = 0,
  kStartRadius = 1,
  kEndRadius = 2,
  kIntrinsics = 3,
  kLayerLabel = 4,
};

bool IsFiniteVector(const Eigen::Vector3d& v) { return v.allFinite(); }

void CheckCylinder(const TaperedCylinder& cylinder, size_t request, size_t index) {
  const bool radii_ok = std::isfinite(cylinder.start_radius_mm) &&
                        std::isfinite(cylinder.end_radius_mm) && cylinder.start_radius_mm >= 0.0 &&
                        cylinder.end_radius_mm >= 0.0;
  const int part = static_cast<int>(cylinder.part);
  if (!IsFiniteVector(cylinder.start_mm) || !IsFiniteVector(cylinder.end_mm) || !radii_ok ||
      part < 0 || part >= kNumBodyParts) {
    throw Error("Renderer: request " + std::to_string(request) + ", cylinder " +
                std::to_string(index) +
                ": non-finite endpoint, negative or non-finite radius, or unknown part");
  }
}

// Throws llctrack::Error for the first bad request; returns the atlas tile
// size (the largest roi width and height).
cv::Size CheckRequests(const std::vector<TileRequest>& requests, int max_tile_size) {
  cv::Size tile_size(0, 0);
  for (size_t r = 0; r < requests.size(); ++r) {
    const TileRequest& request = requests[r];
    const cv::Rect& roi = request.roi;
    if (roi.width <= 0 || roi.height <= 0 || roi.width > max_tile_size ||
        roi.height > max_tile_size) {
      throw Error("Renderer: request " + std::to_string(r) + ": roi size " +
                  std::to_string(roi.width) + "x" + std::to_string(roi.height) + " is not in 1.." +
                  std::to_string(max_tile_size));
    }
    request.camera.Validate("Renderer: request " + std::to_string(r) + " camera");
    for (size_t c = 0; c < request.body.parts.size(); ++c) {
      CheckCylinder(request.body.parts[c], r, c);
    }
    tile_size.width = std::max(tile_size.width, roi.width);
    tile_size.height = std::max(tile_size.height, roi.height);
  }
  return tile_size;
}

// A tile smaller than its layer: the layer also shows the view beyond the
// roi, which is no part of the tile, so it is set to background.
void BlankOutside(const cv::Rect& tile, const cv::Rect& layer, cv::Mat& atlas) {
  if (tile.width < layer.width) {
    atlas(cv::Rect(tile.br().x, layer.y, layer.br().x - tile.br().x, layer.height)).setTo(0);
  }
  if (tile.height < layer.height) {
    atlas(cv::Rect(layer.x, tile.br().y, tile.width, layer.br().y - tile.br().y)).setTo(0);
  }
}

}  // namespace

bool RenderOptions::Check(std::string* error) const {
  const CheckFailure fail(error);
  if (slices < 3 || slices > 4096) return fail("slices must be in 3..4096");
  if (!(std::isfinite(near_mm) && near_mm > 0.0)) return fail("near_mm must be positive");
  if (!(std::isfinite(far_mm) && far_mm > near_mm)) return fail("far_mm must exceed near_mm");
  if (max_pass_bytes <= 0) return fail("max_pass_bytes must be positive");
  return true;
}

struct Renderer::Impl {
  Impl(GlContext& context, const RenderOptions& options);
  ~Impl();

  // Grows (never shrinks) the layered target to hold width x height x layers,
  // so batches of varying size do not reallocate (and fault in) memory.
  void EnsureTarget(int width, int height, int layers);
  // Copies the top-left width x height block of the first `layers` label
  // layers of the last pass into `destination`, `layers` tiles of width x
  // height stored top to bottom.
  void ReadLabels(int width, int height, int layers, uchar* destination);
  void UploadInstances(const std::vector<TileRequest>& requests, size_t first, size_t last);
  // Clears the top-left width x height region of the first `layers` layers
  // and draws the uploaded instances.
  void DrawPass(int width, int height, int layers, size_t instance_count);

  GlContext& context;
  RenderOptions options;
  GlProgram program;
  internal::CylinderMesh mesh;
  GLuint vertex_array = 0;
  GLuint mesh_vertices = 0;
  GLuint mesh_indices = 0;
  GLuint instance_buffer = 0;
  GLuint framebuffer = 0;
  GLuint label_layers = 0;
  GLuint depth_layers = 0;
  int target_width = 0;
  int target_height = 0;
  int target_layers = 0;
  GLuint read_framebuffer = 0;  // one label layer at a time, for a pass smaller than the target
  int max_layers = 0;
  int max_tile_size = 0;
  std::vector<Instance> instances;  // reused between calls
};

Renderer::Impl::Impl(GlContext& context_in, const RenderOptions& options_in)
    : context(context_in),
      options(options_in),
      program("cylinder_labels.vert.glsl", "cylinder_labels.frag.glsl"),
      mesh(internal::MakeCylinderMesh(options_in.slices)) {
  GLint value = 0;
  glGetIntegerv(GL_MAX_ARRAY_TEXTURE_LAYERS, &value);
  max_layers = value;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &value);
  GLint viewport_limits[2] = {0, 0};
  glGetIntegerv(GL_MAX_VIEWPORT_DIMS, viewport_limits);
  LLCTRACK_CHECK(viewport_limits[0] >= kViewportSize && viewport_limits[1] >= kViewportSize)
      << "GL_MAX_VIEWPORT_DIMS below " << kViewportSize;
  max_tile_size = std::min(value, kViewportSize);

  glGenVertexArrays(1, &vertex_array);
  glBindVertexArray(vertex_array);
  glGenBuffers(1, &mesh_vertices);
  glBindBuffer(GL_ARRAY_BUFFER, mesh_vertices);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh.vertices.size() * sizeof(float) * 4),
               mesh.vertices.data(), GL_STATIC_DRAW);
  glEnableVertexAttribArray(kUnitVertex);
  glVertexAttribPointer(kUnitVertex, 4, GL_FLOAT, GL_FALSE, 0, nullptr);
  glGenBuffers(1, &mesh_indices);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, mesh_indices);  // recorded in the vertex array
  glBufferData(GL_ELEMENT_ARRAY_BUFFER,
               static_cast<GLsizeiptr>(mesh.indices.size() * sizeof(std::uint16_t)),
               mesh.indices.data(), GL_STATIC_DRAW);

  glGenBuffers(1, &instance_buffer);
  glBindBuffer(GL_ARRAY_BUFFER, instance_buffer);
  const auto stride = static_cast<GLsizei>(sizeof(Instance));
  auto float_attribute = [&](GLuint location, size_t offset) {
    glEnableVertexAttribArray(location);
    glVertexAttribPointer(location, 4, GL_FLOAT, GL_FALSE, stride,
                          reinterpret_cast<const void*>(offset));
    glVertexAttribDivisor(location, 1);
  };
  float_attribute(kStartRadius, offsetof(Instance, start_radius));
  float_attribute(kEndRadius, offsetof(Instance, end_radius));
  float_attribute(kIntrinsics, offsetof(Instance, intrinsics));
  glEnableVertexAttribArray(kLayerLabel);
  glVertexAttribIPointer(kLayerLabel, 2, GL_INT, stride,
                         reinterpret_cast<const void*>(offsetof(Instance, layer_label)));
  glVertexAttribDivisor(kLayerLabel, 1);
  glBindVertexArray(0);
  glBindBuffer(GL_ARRAY_BUFFER, 0);

  glGenFramebuffers(1, &framebuffer);
  glGenFramebuffers(1, &read_framebuffer);
  glGenTextures(1, &label_layers);
  glGenTextures(1, &depth_layers);

  program.Use();
  glUniform1f(program.UniformLocation("ndc_per_window_px"), 2.0f / kViewportSize);
  // z_ndc = A + B / z maps near -> -1 and far -> +1 (the usual GL perspective
  // depth, with clip w = z).
  const double n = options.near_mm, f = options.far_mm;
  glUniform2f(program.UniformLocation("depth_from_z"), static_cast<float>((f + n) / (f - n)),
              static_cast<float>(-2.0 * f * n / (f - n)));
  glUseProgram(0);
}

Renderer::Impl::~Impl() {
  if (!context.IsCurrent()) context.MakeCurrent();
  glDeleteFramebuffers(1, &framebuffer);
  glDeleteFramebuffers(1, &read_framebuffer);
  glDeleteTextures(1, &label_layers);
  glDeleteTextures(1, &depth_layers);
  glDeleteBuffers(1, &instance_buffer);
  glDeleteBuffers(1, &mesh_indices);
  glDeleteBuffers(1, &mesh_vertices);
  glDeleteVertexArrays(1, &vertex_array);
}

void Renderer::Impl::EnsureTarget(int width_needed, int height_needed, int layers_needed) {
  if (width_needed <= target_width && height_needed <= target_height &&
      layers_needed <= target_layers) {
    return;
  }
  const int width = std::max(width_needed, target_width);
  const int height = std::max(height_needed, target_height);
  const int layers = std::max(layers_needed, target_layers);
  glBindTexture(GL_TEXTURE_2D_ARRAY, label_layers);
  glTexImage3D(GL_TEXTURE_2D_ARRAY, 0, GL_R8UI, width, height, layers, 0, GL_RED_INTEGER,
               GL_UNSIGNED_BYTE, nullptr);
  glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glBindTexture(GL_TEXTURE_2D_ARRAY, depth_layers);
  glTexImage3D(GL_TEXTURE_2D_ARRAY, 0, GL_DEPTH_COMPONENT32F, width, height, layers, 0,
               GL_DEPTH_COMPONENT, GL_FLOAT, nullptr);
  glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glBindTexture(GL_TEXTURE_2D_ARRAY, 0);

  glBindFramebuffer(GL_FRAMEBUFFER, framebuffer);
  // Whole-array attachments make the framebuffer layered (gl_Layer selects).
  glFramebufferTexture(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, label_layers, 0);
  glFramebufferTexture(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, depth_layers, 0);
  const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  LLCTRACK_CHECK(status == GL_FRAMEBUFFER_COMPLETE) << "layered framebuffer status " << status;
  target_width = width;
  target_height = height;
  target_layers = layers;
}

void Renderer::Impl::ReadLabels(int width, int height, int layers, uchar* destination) {
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glBindTexture(GL_TEXTURE_2D_ARRAY, label_layers);
  const bool exact = width == target_width && height == target_height && layers == target_layers;
  if (exact) {
    glGetTexImage(GL_TEXTURE_2D_ARRAY, 0, GL_RED_INTEGER, GL_UNSIGNED_BYTE, destination);
  } else {
    // glGetTexImage reads whole layers of the whole array: read each layer's
    // top-left width x height block alone (tile pixel (0,0) is window pixel
    // (0,0); rows in window y, as glGetTexImage gives them), whatever larger
    // pass sized the target.
    glBindTexture(GL_TEXTURE_2D_ARRAY, 0);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, read_framebuffer);
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    for (int layer = 0; layer < layers; ++layer) {
      glFramebufferTextureLayer(GL_READ_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, label_layers, 0, layer);
      glReadPixels(0, 0, width, height, GL_RED_INTEGER, GL_UNSIGNED_BYTE,
                   destination + std::size_t{1} * layer * width * height);
    }
    glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
  }
  glBindTexture(GL_TEXTURE_2D_ARRAY, 0);
}

void Renderer::Impl::UploadInstances(const std::vector<TileRequest>& requests, size_t first,
                                     size_t last) {
  instances.clear();
  const auto radius_scale = static_cast<float>(mesh.radius_scale);
  for (size_t r = first; r < last; ++r) {
    const TileRequest& request = requests[r];
    const Camera& camera = request.camera;
    // Tile window coordinates: pixel (u, v) has its centre at
    // (u - roi.x + 0.5, v - roi.y + 0.5).
    const float intrinsics[4] = {static_cast<float>(camera.K(0, 0)),
                                 static_cast<float>(camera.K(1, 1)),
                                 static_cast<float>(camera.K(0, 2) - request.roi.x + 0.5),
                                 static_cast<float>(camera.K(1, 2) - request.roi.y + 0.5)};
    for (const TaperedCylinder& cylinder : request.body.parts) {
      const Eigen::Vector3d start = camera.R * cylinder.start_mm + camera.t;
      const Eigen::Vector3d end = camera.R * cylinder.end_mm + camera.t;
      Instance instance;
      for (int k = 0; k < 3; ++k) {
        instance.start_radius[k] = static_cast<float>(start[k]);
        instance.end_radius[k] = static_cast<float>(end[k]);
      }
      instance.start_radius[3] = static_cast<float>(cylinder.start_radius_mm) * radius_scale;
      instance.end_radius[3] = static_cast<float>(cylinder.end_radius_mm) * radius_scale;
      std::copy(intrinsics, intrinsics + 4, instance.intrinsics);
      instance.layer_label[0] = static_cast<std::int32_t>(r - first);
      instance.layer_label[1] = static_cast<int>(cylinder.part) + 1;
      instances.push_back(instance);
    }
  }
  glBindBuffer(GL_ARRAY_BUFFER, instance_buffer);
  // Orphan-and-fill: the driver need not wait for the previous pass's draw.
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(instances.size() * sizeof(Instance)),
               instances.data(), GL_STREAM_DRAW);
  glBindBuffer(GL_ARRAY_BUFFER, 0);
}

void Renderer::Impl::DrawPass(int width, int height, int layers, size_t instance_count) {
  glBindFramebuffer(GL_FRAMEBUFFER, framebuffer);
  glViewport(0, 0, kViewportSize, kViewportSize);
  // The context may be shared with other drawing code: set all state we use.
  glDisable(GL_SCISSOR_TEST);
  glDisable(GL_BLEND);
  if (options.cull_back_faces) {
    // The mesh is counter-clockwise seen from outside; image rows run down
    // window y (gl_context.h), a mirror, so front faces are clockwise here.
    glEnable(GL_CULL_FACE);
    glCullFace(GL_BACK);
    glFrontFace(GL_CW);
  } else {
    glDisable(GL_CULL_FACE);
  }
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  // Clear only the pass's region of its layers: the target keeps the largest
  // batch's size, and clearing all of it made a small pass after a large one
  // many times slower.
  const GLubyte background = 0;
  const GLfloat far_depth = 1.0f;
  glClearTexSubImage(label_layers, 0, 0, 0, 0, width, height, layers, GL_RED_INTEGER,
                     GL_UNSIGNED_BYTE, &background);
  glClearTexSubImage(depth_layers, 0, 0, 0, 0, width, height, layers, GL_DEPTH_COMPONENT, GL_FLOAT,
                     &far_depth);
  if (instance_count == 0) return;
  program.Use();
  glBindVertexArray(vertex_array);
  glDrawElementsInstanced(GL_TRIANGLES, static_cast<GLsizei>(mesh.indices.size()),
                          GL_UNSIGNED_SHORT, nullptr, static_cast<GLsizei>(instance_count));
  glBindVertexArray(0);
  glUseProgram(0);
}

Renderer::Renderer(GlContext& context, const RenderOptions& options) {
  std::string problem;
  if (!options.Check(&problem)) throw Error("RenderOptions: " + problem);
  if (!context.IsCurrent()) context.MakeCurrent();
  if (!context.HasExtension("GL_ARB_shader_viewport_layer_array")) {
    throw Error("Renderer: the OpenGL context (" + context.renderer() +
                ") lacks GL_ARB_shader_viewport_layer_array");
  }
  impl_ = std::make_unique<Impl>(context, options);
}

Renderer::~Renderer() = default;

const RenderOptions& Renderer::options() const { return impl_->options; }

RenderedView Renderer::Render(const BodyGeometry& body, const Camera& camera, int width,
                              int height) {
  std::vector<TileRequest> request(1);
  request[0].body = body;
  request[0].camera = ScaleCamera(camera, width, height);
  request[0].roi = cv::Rect(0, 0, width, height);
  TileAtlas atlas = RenderTiles(request);
  RenderedView view;
  view.labels = atlas.labels;
  view.silhouette = SilhouetteFromLabels(view.labels);
  return view;
}

void Renderer::DrawTiles(const std::vector<TileRequest>& requests,
                         const std::function<void(const LabelLayers&)>& per_pass) {
  Impl& impl = *impl_;
  const cv::Size tile_size = CheckRequests(requests, impl.max_tile_size);
  if (requests.empty()) return;
  const int width = tile_size.width, height = tile_size.height;
  if (!impl.context.IsCurrent()) impl.context.MakeCurrent();
  const std::int64_t layer_bytes = std::int64_t{width} * height * 5;  // R8UI + 32F depth
  const auto layers_per_pass = static_cast<size_t>(
      std::clamp<std::int64_t>(impl.options.max_pass_bytes / layer_bytes, 1, impl.max_layers));
  for (size_t first = 0; first < requests.size(); first += layers_per_pass) {
    const size_t last = std::min(requests.size(), first + layers_per_pass);
    impl.EnsureTarget(width, height, static_cast<int>(last - first));
    impl.UploadInstances(requests, first, last);
    impl.DrawPass(width, height, static_cast<int>(last - first), impl.instances.size());
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    per_pass(LabelLayers{impl.label_layers, first, last - first, width, height});
  }
}

TileAtlas Renderer::RenderTiles(const std::vector<TileRequest>& requests) {
  TileAtlas atlas;
  RenderTiles(requests, &atlas);
  return atlas;
}

void Renderer::RenderTiles(const std::vector<TileRequest>& requests, TileAtlas* atlas) {
  const cv::Size tile_size = CheckRequests(requests, impl_->max_tile_size);
  const int width = tile_size.width, height = tile_size.height;
  const int rows = height * static_cast<int>(requests.size());
  const size_t bytes = static_cast<size_t>(rows) * static_cast<size_t>(width);
  if (atlas->storage.empty() || atlas->storage.total() < bytes) {
    atlas->storage.create(1, static_cast<int>(std::max<size_t>(bytes, 1)), CV_8UC1);
  }
  // Every byte of the atlas is read back below (each pass's layers are whole
  // width x height tiles), so the storage needs no clearing first.
  // A view that shares the storage's reference count, so that it outlives
  // the atlas when copied out (Render).
  atlas->labels = bytes == 0 ? cv::Mat(rows, width, CV_8UC1)
                             : atlas->storage.colRange(0, static_cast<int>(bytes)).reshape(1, rows);
  atlas->tiles.clear();
  atlas->passes = 0;
  // One read-back for all layers of a pass, into the atlas rows.
  DrawTiles(requests, [&](const LabelLayers& layers) {
    impl_->ReadLabels(width, height, static_cast<int>(layers.count),
                      atlas->labels.ptr(static_cast<int>(layers.first) * height));
    ++atlas->passes;
  });
  for (size_t r = 0; r < requests.size(); ++r) {
    const cv::Rect tile(0, static_cast<int>(r) * height, requests[r].roi.width,
                        requests[r].roi.height);
    BlankOutside(tile, cv::Rect(0, tile.y, width, height), atlas->labels);
    atlas->tiles.push_back(tile);
  }
}

cv::Mat SilhouetteFromLabels(const cv::Mat& labels) {
  cv::Mat silhouette;
  cv::compare(labels, 0, silhouette, cv::CMP_GT);  // 255 where true
  return silhouette;
}

}  // namespace llctrack
