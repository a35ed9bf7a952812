// Where tests find the project's files. Tests read only the project's own
// assets/ (never ../shared), so they pass on a clean clone.
#pragma once

#include <string>

namespace llctrack::testing {
inline std::string SourcePath(const std::string& relative) {
  return std::string(LLCTRACK_SOURCE_DIR) + "/" + relative;
}
inline std::string AssetPath(const std::string& relative) { return SourcePath("assets/" + relative); }
inline std::string CliPath() { return LLCTRACK_CLI; }
}  // namespace llctrack::testing
