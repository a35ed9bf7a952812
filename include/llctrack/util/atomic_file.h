// Atomic output: nothing half-written is ever left behind.
//
// Every output file is written to a temporary name in the destination folder
// and renamed into place (rename(2) is atomic within one file system), so a
// reader — or a run killed by SIGINT/SIGTERM — sees either the previous
// complete file or the new complete file, never a partial one.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

namespace llctrack {

// Writes `contents` to `path` atomically. Throws llctrack::Error naming the
// path when the folder is missing or not writable.
void WriteFileAtomically(const std::filesystem::path& path, const std::string& contents);

// For writers that need a file name (cv::imwrite, cv::VideoWriter, ...):
// calls write(temporary_path) with a temporary name in the same folder that
// keeps `path`'s extension, then renames it to `path`. The temporary is
// removed when write throws.
void WriteAtomicallyWith(const std::filesystem::path& path,
                         const std::function<void(const std::filesystem::path&)>& write);

// A temporary sibling of a destination folder, filled by the caller and
// renamed into place by Commit(). Destroyed without Commit(), it removes the
// temporary folder, so a failed run leaves no partial output folder.
class StagedDirectory {
 public:
  explicit StagedDirectory(std::filesystem::path destination);
  ~StagedDirectory();
  StagedDirectory(const StagedDirectory&) = delete;
  StagedDirectory& operator=(const StagedDirectory&) = delete;

  // Where to write the contents until Commit().
  const std::filesystem::path& path() const { return staging_; }
  // Replaces `destination` (if it exists) with the staged folder.
  void Commit();

 private:
  std::filesystem::path destination_;
  std::filesystem::path staging_;
  bool committed_ = false;
};

// Reads a whole file; throws llctrack::Error "path: cannot open" when missing.
std::string ReadFileToString(const std::filesystem::path& path);

}  // namespace llctrack
