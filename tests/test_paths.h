// Where tests find the project's files. Tests read only the project's own
// assets/ (never ../shared), so they pass on a clean clone.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>

namespace llctrack::testing {
inline std::string SourcePath(const std::string& relative) {
  return std::string(LLCTRACK_SOURCE_DIR) + "/" + relative;
}
inline std::string AssetPath(const std::string& relative) {
  return SourcePath("assets/" + relative);
}
inline std::string CliPath() { return LLCTRACK_CLI; }

// Scratch files of one test process: `prefix_<pid>` in the system's temp
// folder (ctest -j runs tests as parallel processes), created on first use
// and removed with its contents when the process exits. One per test file,
// as a function-local static:
//   std::string TempPath(const std::string& name) {
//     static const ProcessScratch scratch("llctrack_body_init_test");
//     return scratch.File(name);
//   }
class ProcessScratch {
 public:
  explicit ProcessScratch(const std::string& prefix)
      : dir_(std::filesystem::temp_directory_path() / (prefix + "_" + std::to_string(::getpid()))) {
  }
  ~ProcessScratch() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  ProcessScratch(const ProcessScratch&) = delete;
  ProcessScratch& operator=(const ProcessScratch&) = delete;

  // The path of `name` inside the folder (the folder is created).
  std::string File(const std::string& name) const {
    std::filesystem::create_directories(dir_);
    return (dir_ / name).string();
  }

 private:
  std::filesystem::path dir_;
};

}  // namespace llctrack::testing
