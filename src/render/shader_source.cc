// Shader lookup (beside the binary, else embedded) and GLSL program linking.
#include <filesystem>
#include <system_error>
#include <utility>
#include <vector>

#include "llctrack/render/gl.h"
#include "llctrack/render/gl_context.h"
#include "llctrack/util/atomic_file.h"
#include "llctrack/util/error.h"
#include "render/embedded_shaders.h"

namespace llctrack {
namespace {

namespace fs = std::filesystem;

fs::path ShaderFolderBesideBinary() {
  std::error_code ec;
  const fs::path executable = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return {};
  return executable.parent_path() / "shaders";
}

std::string FirstLine(const std::string& text) {
  const size_t start = text.find_first_not_of(" \n\r\t");
  if (start == std::string::npos) return "(no log)";
  return text.substr(start, text.find('\n', start) - start);
}

std::string ShaderLog(GLuint shader) {
  GLint length = 0;
  glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &length);
  std::vector<char> log(static_cast<size_t>(std::max(length, 1)), '\0');
  glGetShaderInfoLog(shader, static_cast<GLsizei>(log.size()), nullptr, log.data());
  return log.data();
}

std::string ProgramLog(GLuint program) {
  GLint length = 0;
  glGetProgramiv(program, GL_INFO_LOG_LENGTH, &length);
  std::vector<char> log(static_cast<size_t>(std::max(length, 1)), '\0');
  glGetProgramInfoLog(program, static_cast<GLsizei>(log.size()), nullptr, log.data());
  return log.data();
}

GLuint CompileShader(GLenum stage, const std::string& file_name) {
  const std::string source = LoadShaderSource(file_name);
  const GLuint shader = glCreateShader(stage);
  const char* text = source.c_str();
  glShaderSource(shader, 1, &text, nullptr);
  glCompileShader(shader);
  GLint ok = GL_FALSE;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (ok != GL_TRUE) {
    const std::string log = ShaderLog(shader);
    glDeleteShader(shader);
    ThrowFileError("shaders/" + file_name, "compile error: " + FirstLine(log));
  }
  return shader;
}

GLuint LinkProgram(const std::vector<std::pair<GLenum, std::string>>& stages) {
  std::vector<GLuint> shaders;
  try {
    for (const auto& [stage, file] : stages) shaders.push_back(CompileShader(stage, file));
  } catch (...) {
    for (GLuint shader : shaders) glDeleteShader(shader);
    throw;
  }
  const GLuint program = glCreateProgram();
  for (GLuint shader : shaders) glAttachShader(program, shader);
  glLinkProgram(program);
  for (GLuint shader : shaders) {
    glDetachShader(program, shader);
    glDeleteShader(shader);
  }
  GLint ok = GL_FALSE;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (ok != GL_TRUE) {
    const std::string log = ProgramLog(program);
    glDeleteProgram(program);
    std::string names;
    for (const auto& stage : stages) names += (names.empty() ? "" : " + ") + stage.second;
    ThrowFileError("shaders/" + names, "link error: " + FirstLine(log));
  }
  return program;
}

}  // namespace

std::string LoadShaderSource(const std::string& file_name) {
  const fs::path folder = ShaderFolderBesideBinary();
  std::error_code ec;
  if (!folder.empty() && fs::is_regular_file(folder / file_name, ec)) {
    return ReadFileToString(folder / file_name);
  }
  const auto& embedded = internal::EmbeddedShaders();
  const auto found = embedded.find(file_name);
  if (found == embedded.end()) {
    ThrowFileError("shaders/" + file_name,
                   "no such shader (neither beside the binary nor embedded at build time)");
  }
  return found->second;
}

GlProgram::GlProgram(const std::string& compute_file)
    : program_(LinkProgram({{GL_COMPUTE_SHADER, compute_file}})) {}

GlProgram::GlProgram(const std::string& vertex_file, const std::string& fragment_file)
    : program_(
          LinkProgram({{GL_VERTEX_SHADER, vertex_file}, {GL_FRAGMENT_SHADER, fragment_file}})) {}

GlProgram::GlProgram(const std::string& vertex_file, const std::string& geometry_file,
                     const std::string& fragment_file)
    : program_(LinkProgram({{GL_VERTEX_SHADER, vertex_file},
                            {GL_GEOMETRY_SHADER, geometry_file},
                            {GL_FRAGMENT_SHADER, fragment_file}})) {}

GlProgram::~GlProgram() {
  if (program_ != 0) glDeleteProgram(program_);
}

GlProgram::GlProgram(GlProgram&& other) noexcept : program_(std::exchange(other.program_, 0)) {}

GlProgram& GlProgram::operator=(GlProgram&& other) noexcept {
  if (this != &other) {
    if (program_ != 0) glDeleteProgram(program_);
    program_ = std::exchange(other.program_, 0);
  }
  return *this;
}

void GlProgram::Use() const { glUseProgram(program_); }

int GlProgram::UniformLocation(const std::string& name) const {
  return glGetUniformLocation(program_, name.c_str());
}

}  // namespace llctrack
