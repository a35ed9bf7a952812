#include "llctrack/util/error.h"

#include <cstdio>
#include <cstdlib>

namespace llctrack {

void ThrowFileError(const std::string& path, const std::string& problem) {
  throw Error(path + ": " + problem);
}

void ThrowParseError(const std::string& path, int line, const std::string& problem) {
  throw Error(path + ":" + std::to_string(line) + ": " + problem);
}

void ThrowParseError(const std::string& path, int line, int column, const std::string& problem) {
  throw Error(path + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " + problem);
}

namespace internal {
void CheckFailed(const char* file, int line, const char* condition, const std::string& message) {
  std::fprintf(stderr, "llctrack internal error at %s:%d: check '%s' failed %s\n", file, line,
               condition, message.c_str());
  std::abort();
}
}  // namespace internal

}  // namespace llctrack
