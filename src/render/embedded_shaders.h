// The shaders/*.glsl sources compiled into the library by
// cmake/embed_shaders.cmake (file name -> GLSL source).
#pragma once

#include <map>
#include <string>

namespace llctrack::internal {
const std::map<std::string, std::string>& EmbeddedShaders();
}  // namespace llctrack::internal
