// The OSMesa backend of GlContext. This is the only file that calls OSMesa;
// an EGL backend would replace this file and nothing else.
#include "llctrack/render/gl_context.h"

// Prototypes for the GL calls below (glGetStringi is beyond GL 1.x).
#define GL_GLEXT_PROTOTYPES 1
#include <GL/osmesa.h>

#include <cstdlib>
#include <mutex>
#include <vector>

#include "llctrack/util/error.h"

namespace llctrack {
namespace {

// Context creation and destruction touch Mesa's process-wide state (screen,
// driver initialisation); serialising them is cheap and keeps concurrent
// GlContext construction on several threads safe.
std::mutex& BackendMutex() {
  static std::mutex mutex;
  return mutex;
}

constexpr int kRequiredMajor = 3;
constexpr int kRequiredMinor = 3;

}  // namespace

struct GlContext::Impl {
  OSMesaContext context = nullptr;
  // OSMesa needs a colour buffer to make a context current; all rendering
  // goes to framebuffer objects, so one pixel suffices.
  std::vector<unsigned char> dummy_buffer = std::vector<unsigned char>(4);
};

void PreferRasterizingOnDrawingThreads() {
  setenv("LP_NUM_THREADS", "0", /*overwrite=*/0);  // a value the user set stays
}

GlContext::GlContext() : impl_(std::make_unique<Impl>()) {
  const int attributes[] = {OSMESA_FORMAT,
                            OSMESA_RGBA,
                            OSMESA_DEPTH_BITS,
                            0,
                            OSMESA_STENCIL_BITS,
                            0,
                            OSMESA_ACCUM_BITS,
                            0,
                            OSMESA_PROFILE,
                            OSMESA_CORE_PROFILE,
                            OSMESA_CONTEXT_MAJOR_VERSION,
                            kRequiredMajor,
                            OSMESA_CONTEXT_MINOR_VERSION,
                            kRequiredMinor,
                            0};
  {
    std::lock_guard<std::mutex> lock(BackendMutex());
    impl_->context = OSMesaCreateContextAttribs(attributes, nullptr);
  }
  if (impl_->context == nullptr) {
    throw Error("OSMesa: cannot create an OpenGL " + std::to_string(kRequiredMajor) + "." +
                std::to_string(kRequiredMinor) + " core-profile context");
  }
  MakeCurrent();
  GLint major = 0, minor = 0;
  glGetIntegerv(GL_MAJOR_VERSION, &major);
  glGetIntegerv(GL_MINOR_VERSION, &minor);
  if (major * 10 + minor < kRequiredMajor * 10 + kRequiredMinor) {
    const std::string got = version();
    OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
    std::lock_guard<std::mutex> lock(BackendMutex());
    OSMesaDestroyContext(impl_->context);
    throw Error("OSMesa: got OpenGL '" + got + "', need 3.3 core or newer");
  }
}

GlContext::~GlContext() {
  if (impl_ == nullptr || impl_->context == nullptr) return;
  if (IsCurrent()) OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
  std::lock_guard<std::mutex> lock(BackendMutex());
  OSMesaDestroyContext(impl_->context);
}

void GlContext::MakeCurrent() {
  if (!OSMesaMakeCurrent(impl_->context, impl_->dummy_buffer.data(), GL_UNSIGNED_BYTE, 1, 1)) {
    throw Error("OSMesa: cannot make the OpenGL context current");
  }
}

bool GlContext::IsCurrent() const { return OSMesaGetCurrentContext() == impl_->context; }

std::string GlContext::version() const {
  LLCTRACK_CHECK(IsCurrent()) << "GlContext::version() needs the context current";
  const GLubyte* text = glGetString(GL_VERSION);
  return text ? reinterpret_cast<const char*>(text) : "";
}

std::string GlContext::renderer() const {
  LLCTRACK_CHECK(IsCurrent()) << "GlContext::renderer() needs the context current";
  const GLubyte* text = glGetString(GL_RENDERER);
  return text ? reinterpret_cast<const char*>(text) : "";
}

bool GlContext::HasExtension(const std::string& name) const {
  LLCTRACK_CHECK(IsCurrent()) << "GlContext::HasExtension() needs the context current";
  GLint count = 0;
  glGetIntegerv(GL_NUM_EXTENSIONS, &count);
  for (GLint i = 0; i < count; ++i) {
    const GLubyte* extension = glGetStringi(GL_EXTENSIONS, static_cast<GLuint>(i));
    if (extension != nullptr && name == reinterpret_cast<const char*>(extension)) return true;
  }
  return false;
}

}  // namespace llctrack
