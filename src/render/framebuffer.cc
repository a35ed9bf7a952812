#include <sstream>

#include "llctrack/render/gl.h"
#include "llctrack/render/gl_context.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

struct ColorFormat {
  GLenum internal_format;
  GLenum format;
  GLenum type;
  int cv_type;
};

ColorFormat FormatOf(Framebuffer::Color color) {
  switch (color) {
    case Framebuffer::Color::kRgba8:
      return {GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE, CV_8UC4};
    case Framebuffer::Color::kRgba32f:
      return {GL_RGBA32F, GL_RGBA, GL_FLOAT, CV_32FC4};
    case Framebuffer::Color::kR8ui:
      return {GL_R8UI, GL_RED_INTEGER, GL_UNSIGNED_BYTE, CV_8UC1};
  }
  LLCTRACK_CHECK(false) << "unknown Framebuffer::Color";
  return {};
}

GLuint MakeTexture(GLenum internal_format, GLenum format, GLenum type, int width, int height) {
  GLuint texture = 0;
  glGenTextures(1, &texture);
  glBindTexture(GL_TEXTURE_2D, texture);
  // Integer textures cannot be filtered; nearest is also what read-back wants.
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexImage2D(GL_TEXTURE_2D, 0, static_cast<GLint>(internal_format), width, height, 0, format,
               type, nullptr);
  glBindTexture(GL_TEXTURE_2D, 0);
  return texture;
}

}  // namespace

Framebuffer::Framebuffer(int width, int height, Color color)
    : width_(width), height_(height), color_(color) {
  GLint max_size = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_size);
  if (width <= 0 || height <= 0 || width > max_size || height > max_size) {
    throw Error("Framebuffer: size " + std::to_string(width) + "x" + std::to_string(height) +
                " is not in 1.." + std::to_string(max_size));
  }
  const ColorFormat format = FormatOf(color);
  color_texture_ = MakeTexture(format.internal_format, format.format, format.type, width, height);
  depth_texture_ = MakeTexture(GL_DEPTH_COMPONENT32F, GL_DEPTH_COMPONENT, GL_FLOAT, width, height);
  glGenFramebuffers(1, &framebuffer_);
  glBindFramebuffer(GL_FRAMEBUFFER, framebuffer_);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, color_texture_, 0);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, depth_texture_, 0);
  const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  if (status != GL_FRAMEBUFFER_COMPLETE) {
    glDeleteFramebuffers(1, &framebuffer_);
    glDeleteTextures(1, &color_texture_);
    glDeleteTextures(1, &depth_texture_);
    std::ostringstream message;
    message << "Framebuffer: incomplete (status 0x" << std::hex << status << ")";
    throw Error(message.str());
  }
}

Framebuffer::~Framebuffer() {
  glDeleteFramebuffers(1, &framebuffer_);
  glDeleteTextures(1, &color_texture_);
  glDeleteTextures(1, &depth_texture_);
}

void Framebuffer::Bind() const {
  glBindFramebuffer(GL_FRAMEBUFFER, framebuffer_);
  glViewport(0, 0, width_, height_);
}

cv::Mat Framebuffer::ReadColor() const {
  const ColorFormat format = FormatOf(color_);
  cv::Mat image(height_, width_, format.cv_type);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, framebuffer_);
  glReadBuffer(GL_COLOR_ATTACHMENT0);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, width_, height_, format.format, format.type, image.data);
  return image;
}

cv::Mat Framebuffer::ReadDepth() const {
  cv::Mat depth(height_, width_, CV_32FC1);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, framebuffer_);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, width_, height_, GL_DEPTH_COMPONENT, GL_FLOAT, depth.data);
  return depth;
}

}  // namespace llctrack
