// Output safety: the checks every command makes on its output paths before
// any work, and a lock that keeps two runs from writing one output at once.
//
// A command builds one OutputGuard from the inputs it will read, adds each
// output path it will write (a file, or a folder it replaces or fills), and
// keeps the guard alive until it is done. Each Add*() throws llctrack::Error
// "<flag> <path>: <problem>" (one line) when the output
//   * is one of the inputs, or (a folder) holds one of them;
//   * is a folder where a file is to be written, or a file where a folder is;
//   * is an existing, non-empty folder without the command's marker file
//     (OutputMarkerName): only a previous output of the same command may be
//     replaced or resumed, so a folder of the user's own files is never lost;
//   * is being written by another running llctrack (its lock is held).
// The lock is a file beside the output, ".<name>.llctrack-lock", holding the
// pid of its owner and flock(2)-ed for the guard's life; a lock left by a
// killed run is not held by anyone and is taken over. The guard removes the
// lock file, and the folders it had to create for it when they stayed empty,
// when it is destroyed: a failed run leaves nothing behind.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace llctrack {

// ".llctrack-<command>": the empty file that marks a folder as an output of
// `llctrack <command>`. Folder writers put it into every folder they make.
std::string OutputMarkerName(const std::string& command);

// Writes the marker of `command` into `folder` (which exists). Throws
// llctrack::Error naming the folder when it cannot be written.
void WriteOutputMarker(const std::filesystem::path& folder, const std::string& command);

// An input path and the flag (or description) it came from, for messages.
struct GuardedInput {
  std::string flag;  // e.g. "--video", "the .asf beside --mocap"
  std::filesystem::path path;
};

class OutputGuard {
 public:
  // `command` names the marker that folder outputs must carry; `inputs` are
  // every file or folder the command reads (empty paths are ignored).
  OutputGuard(std::string command, std::vector<GuardedInput> inputs);
  ~OutputGuard();
  OutputGuard(const OutputGuard&) = delete;
  OutputGuard& operator=(const OutputGuard&) = delete;

  // A file the command writes (replaced atomically when it exists). Its
  // folder must exist. An empty path is ignored.
  void AddFile(const std::string& flag, const std::filesystem::path& path);
  // A folder the command writes. It may be missing (its parents are created),
  // empty, or a previous output: it holds OutputMarkerName(command), or, for
  // folders written before markers existed, one of `legacy_signatures` (file
  // names such a folder always holds). An empty path is ignored.
  void AddFolder(const std::string& flag, const std::filesystem::path& path,
                 const std::vector<std::string>& legacy_signatures = {});

 private:
  struct Lock {
    std::filesystem::path path;
    int fd = -1;
  };
  void CheckNotAnInput(const std::string& flag, const std::filesystem::path& path,
                       bool folder) const;
  void TakeLock(const std::string& flag, const std::filesystem::path& path);

  std::string command_;
  std::vector<GuardedInput> inputs_;  // canonical paths
  std::vector<std::filesystem::path> outputs_;
  std::vector<Lock> locks_;
  std::vector<std::filesystem::path> created_folders_;  // in creation order
};

}  // namespace llctrack
