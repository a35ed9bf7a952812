// What the running binary was built from, fixed when it was built (by
// cmake/build_info.cmake), so that it holds wherever the binary is copied.
#pragma once

#include <string>

namespace llctrack {

struct BuildInfo {
  std::string version;  // the project's version (CMake's PROJECT_VERSION)
  // The git commit (40 hex digits) of the source tree at build time; where the
  // source is no git work tree, the LLCTRACK_COMMIT CMake variable, else
  // "unknown".
  std::string commit;
  // The work tree had changes to tracked files at build time (only with a
  // commit from git).
  bool dirty = false;
};

const BuildInfo& CurrentBuild();

}  // namespace llctrack
