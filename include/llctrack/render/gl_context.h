// Headless OpenGL for llctrack: a context, GLSL programs from shaders/, and
// an offscreen framebuffer with read-back to cv::Mat.
//
// Backend: OSMesa (Mesa's software rasteriser, llvmpipe): no display, no GPU.
// Every OSMesa call lives in src/render/gl_context.cc, so another backend
// (EGL) can replace it without touching the rendering code.
//
// Threads: a GlContext is current on one thread at a time and Mesa's OSMesa
// contexts must not be shared between threads. Use one GlContext per thread:
// create it on the thread that renders with it, and create, use and destroy
// every GL object (GlProgram, Framebuffer, Renderer) on that thread while the
// context is current. Contexts on different threads render concurrently.
//
// Drawing your own meshes (e.g. the synthetic-video module's shaded person):
//
//   GlContext context;                                   // current on this thread
//   GlProgram program("synth_mesh.vert.glsl", "synth_mesh.frag.glsl");
//   Framebuffer target(width, height, Framebuffer::Color::kRgba8);
//   target.Bind();                                       // also sets the viewport
//   glClearColor(...); glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
//   program.Use(); ... glDrawElements(...);              // GL calls via render/gl.h
//   cv::Mat rgba = target.ReadColor();                   // row 0 = GL window row 0
//
// Read-back rows come in GL window order (row 0 = window y 0 = the bottom of
// NDC). A projection that sends image row v to NDC y = (2 v + 1) / height - 1
// (image row 0 at NDC bottom) therefore gives top-down images with no flip;
// the renderer (renderer.h) uses this convention. It mirrors y, so triangle
// winding flips: with face culling, swap GL_CCW/GL_CW.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>

namespace llctrack {

class GlContext {
 public:
  // Creates an OpenGL 3.3+ core-profile context and makes it current on the
  // calling thread. Throws llctrack::Error when no such context can be made.
  GlContext();
  // Destroys the context (releasing it from this thread if current). GL
  // objects made with it must be destroyed before.
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  // Makes this context current on the calling thread (needed only when one
  // thread alternates between contexts).
  void MakeCurrent();
  bool IsCurrent() const;

  // GL_VERSION and GL_RENDERER strings, e.g. "4.5 (Core Profile) Mesa 22.3.6",
  // "llvmpipe (LLVM 15.0.6, 256 bits)".
  std::string version() const;
  std::string renderer() const;
  // Whether the context supports the named GL extension.
  bool HasExtension(const std::string& name) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Asks llvmpipe to rasterise on the thread that draws instead of on a pool
// of its own, by setting LP_NUM_THREADS=0 unless the environment already sets
// it; effective only before the process's first GlContext. For programs
// that draw many small tiles from several threads at once (the raster
// likelihood with render_threads > 1): there llvmpipe's pool only adds hand-
// offs between threads, while a large frame (the synthetic videos) gains from
// it (docs/decisions/render_llvmpipe_threads.md).
void PreferRasterizingOnDrawingThreads();

// GLSL source of shaders/<file_name> (e.g. "cylinder_labels.vert.glsl"):
// read from the "shaders" folder beside the running binary when that folder
// holds the file (so shaders can be edited without rebuilding), else the copy
// embedded at build time. Throws llctrack::Error when neither exists.
std::string LoadShaderSource(const std::string& file_name);

// A linked GLSL program built from shader files (LoadShaderSource). Needs a
// current context; owns the GL program object. Compile and link errors throw
// llctrack::Error "shaders/<file>: compile error: <first line of the log>".
class GlProgram {
 public:
  // A compute program (needs OpenGL 4.3 or GL_ARB_compute_shader).
  explicit GlProgram(const std::string& compute_file);
  GlProgram(const std::string& vertex_file, const std::string& fragment_file);
  // With a geometry shader stage between them.
  GlProgram(const std::string& vertex_file, const std::string& geometry_file,
            const std::string& fragment_file);
  ~GlProgram();
  GlProgram(GlProgram&& other) noexcept;
  GlProgram& operator=(GlProgram&& other) noexcept;
  GlProgram(const GlProgram&) = delete;
  GlProgram& operator=(const GlProgram&) = delete;

  unsigned int id() const { return program_; }  // a GLuint
  void Use() const;                             // glUseProgram
  // glGetUniformLocation; -1 when the program has no such active uniform.
  int UniformLocation(const std::string& name) const;

 private:
  unsigned int program_ = 0;
};

// An offscreen render target: one colour texture and a 32-bit float depth
// buffer, width x height pixels. Needs a current context; owns its GL objects.
class Framebuffer {
 public:
  enum class Color {
    kRgba8,    // GL_RGBA8; ReadColor() -> CV_8UC4 in R, G, B, A order
    kRgba32f,  // GL_RGBA32F; ReadColor() -> CV_32FC4 in R, G, B, A order
    kR8ui,     // GL_R8UI (integer; fragment output uint); ReadColor() -> CV_8UC1
  };
  // Throws llctrack::Error for a non-positive size or one above the
  // context's maximum texture size.
  Framebuffer(int width, int height, Color color = Color::kRgba8);
  ~Framebuffer();
  Framebuffer(const Framebuffer&) = delete;
  Framebuffer& operator=(const Framebuffer&) = delete;

  int width() const { return width_; }
  int height() const { return height_; }
  Color color() const { return color_; }
  unsigned int framebuffer_id() const { return framebuffer_; }  // a GLuint
  unsigned int color_texture_id() const { return color_texture_; }

  // Binds as the draw and read framebuffer and sets the viewport to it.
  void Bind() const;
  // The colour attachment, rows in GL window order (see the file comment).
  cv::Mat ReadColor() const;
  // The depth buffer, CV_32FC1 window depth in [0, 1], same row order.
  cv::Mat ReadDepth() const;

 private:
  int width_ = 0;
  int height_ = 0;
  Color color_ = Color::kRgba8;
  unsigned int framebuffer_ = 0;
  unsigned int color_texture_ = 0;
  unsigned int depth_texture_ = 0;
};

}  // namespace llctrack
