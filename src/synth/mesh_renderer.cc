#include "llctrack/synth/mesh_renderer.h"

#include <map>
#include <utility>

#include "llctrack/render/gl.h"
#include "llctrack/render/gl_context.h"
#include "llctrack/util/error.h"

namespace llctrack {

namespace {
constexpr double kNearMm = 50.0;
constexpr double kFarMm = 200000.0;
}  // namespace

Eigen::Matrix4d GlClipFromWorld(const Camera& camera, double near_mm, double far_mm) {
  const double w = camera.width, h = camera.height;
  const Eigen::Matrix3d& K = camera.K;
  // x_ndc = (2u + 1)/w - 1 with u = (fx x + s y)/z + cx, written as rows over
  // camera (x, y, z, 1) with clip w = z; likewise for v.
  Eigen::Matrix4d clip_from_camera = Eigen::Matrix4d::Zero();
  clip_from_camera.row(0) << 2.0 * K(0, 0) / w, 2.0 * K(0, 1) / w, (2.0 * K(0, 2) + 1.0 - w) / w, 0;
  clip_from_camera.row(1) << 0, 2.0 * K(1, 1) / h, (2.0 * K(1, 2) + 1.0 - h) / h, 0;
  clip_from_camera.row(2) << 0, 0, (far_mm + near_mm) / (far_mm - near_mm),
      -2.0 * far_mm * near_mm / (far_mm - near_mm);
  clip_from_camera.row(3) << 0, 0, 1, 0;
  Eigen::Matrix4d camera_from_world = Eigen::Matrix4d::Identity();
  camera_from_world.topLeftCorner<3, 3>() = camera.R;
  camera_from_world.topRightCorner<3, 1>() = camera.t;
  return clip_from_camera * camera_from_world;
}

struct MeshRenderer::Impl {
  GlContext context;  // first member: built first, destroyed last
  GlProgram program{"synth_mesh.vert.glsl", "synth_mesh.frag.glsl"};
  std::map<std::pair<int, int>, std::unique_ptr<Framebuffer>> targets;  // by (width, height)
  GLuint vertex_array = 0;
  GLuint buffers[4] = {0, 0, 0, 0};  // positions, normals, colours, indices
  GLint clip_from_world = program.UniformLocation("clip_from_world");
  GLint light_direction = program.UniformLocation("light_direction");
  GLint ambient = program.UniformLocation("ambient");

  Impl() {
    glGenVertexArrays(1, &vertex_array);
    glBindVertexArray(vertex_array);
    glGenBuffers(4, buffers);
    for (GLuint attribute = 0; attribute < 3; ++attribute) {
      glBindBuffer(GL_ARRAY_BUFFER, buffers[attribute]);
      glEnableVertexAttribArray(attribute);
      glVertexAttribPointer(attribute, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
    }
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, buffers[3]);
    glBindVertexArray(0);
  }

  ~Impl() {
    context.MakeCurrent();
    targets.clear();
    glDeleteBuffers(4, buffers);
    glDeleteVertexArrays(1, &vertex_array);
  }

  Framebuffer& TargetFor(int width, int height) {
    std::unique_ptr<Framebuffer>& target = targets[{width, height}];
    if (!target)
      target = std::make_unique<Framebuffer>(width, height, Framebuffer::Color::kRgba32f);
    return *target;
  }

  static void Upload(GLuint buffer, GLenum target, const void* data, size_t bytes) {
    glBindBuffer(target, buffer);
    glBufferData(target, static_cast<GLsizeiptr>(bytes), data, GL_STREAM_DRAW);
  }

  cv::Mat Render(const ColoredMesh& mesh, const Camera& camera, const Eigen::Vector3d& light,
                 double ambient_level) {
    if (!context.IsCurrent()) context.MakeCurrent();
    Framebuffer& target = TargetFor(camera.width, camera.height);
    target.Bind();
    glClearColor(0.0f, 0.0f, 0.0f, 0.0f);
    glClearDepth(1.0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDisable(GL_CULL_FACE);
    glDisable(GL_BLEND);
    program.Use();
    const Eigen::Matrix4f clip = GlClipFromWorld(camera, kNearMm, kFarMm).cast<float>();
    glUniformMatrix4fv(clip_from_world, 1, GL_FALSE, clip.data());  // Eigen is column-major
    const Eigen::Vector3f l = light.normalized().cast<float>();
    glUniform3f(light_direction, l.x(), l.y(), l.z());
    glUniform1f(ambient, static_cast<float>(ambient_level));
    glBindVertexArray(vertex_array);
    const size_t vertex_bytes = mesh.positions.size() * sizeof(Eigen::Vector3f);
    Upload(buffers[0], GL_ARRAY_BUFFER, mesh.positions.data(), vertex_bytes);
    Upload(buffers[1], GL_ARRAY_BUFFER, mesh.normals.data(), vertex_bytes);
    Upload(buffers[2], GL_ARRAY_BUFFER, mesh.colors.data(), vertex_bytes);
    Upload(buffers[3], GL_ELEMENT_ARRAY_BUFFER, mesh.indices.data(),
           mesh.indices.size() * sizeof(std::uint32_t));
    glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(mesh.indices.size()), GL_UNSIGNED_INT,
                   nullptr);
    glBindVertexArray(0);
    const GLenum error = glGetError();
    if (error != GL_NO_ERROR)
      throw Error("OpenGL error " + std::to_string(error) + " while drawing the synthetic person");
    return target.ReadColor();  // B, G, R, coverage: the shader writes BGR into RGB
  }
};

MeshRenderer::MeshRenderer() : impl_(std::make_unique<Impl>()) {}
MeshRenderer::~MeshRenderer() = default;

cv::Mat MeshRenderer::Render(const ColoredMesh& mesh, const Camera& camera,
                             const Eigen::Vector3d& light_direction, double ambient) {
  LLCTRACK_CHECK(mesh.positions.size() == mesh.normals.size() &&
                 mesh.positions.size() == mesh.colors.size())
      << "mesh attribute arrays differ in length";
  return impl_->Render(mesh, camera, light_direction, ambient);
}

}  // namespace llctrack
