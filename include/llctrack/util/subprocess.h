// Running another program as a child process, for work that must survive
// the failure of one of its parts: a crash in a child is its exit status,
// not the parent's death (the experiment runs every track this way).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace llctrack {

struct ProcessResult {
  // The exit code when the child exited; -1 otherwise.
  int exit_code = -1;
  // The signal that killed the child (e.g. 11 for a segmentation fault); 0
  // when it exited.
  int signal = 0;
  // A stop was requested (util/signals.h) while it ran, and it was killed.
  bool stopped = false;

  bool Succeeded() const { return exit_code == 0; }
  // "exit code 2", "killed by signal 11 (Segmentation fault)", "stopped".
  std::string Describe() const;
};

// Runs argv[0] (a path, not searched in PATH) with the arguments argv[1..],
// stdout and stderr appended to `log_path`, and waits for it. While it runs,
// StopRequested() is polled every 50 ms; on a stop the child gets SIGTERM,
// then SIGKILL after 5 s. The child gets SIGTERM when the calling thread
// dies (prctl PR_SET_PDEATHSIG), also when this process is killed with
// SIGKILL, so it never outlives its parent. Throws llctrack::Error when the
// program cannot be started or the log cannot be opened.
ProcessResult RunProcess(const std::vector<std::string>& argv,
                         const std::filesystem::path& log_path);

// The path of the running executable (/proc/self/exe).
std::filesystem::path CurrentExecutable();

// Copies the file `executable` to `destination` (its folders created as
// needed) through a temporary file beside it that is renamed into place, so
// `destination` is always absent, the previous copy or the whole new one;
// the copy gets mode 0755. Replaces a file at `destination`. Returns
// `destination`. Throws llctrack::Error naming the file that cannot be read
// or written.
std::filesystem::path CopyExecutable(const std::filesystem::path& executable,
                                     const std::filesystem::path& destination);

}  // namespace llctrack
