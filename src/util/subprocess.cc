#include "llctrack/util/subprocess.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <thread>

#include "llctrack/util/error.h"
#include "llctrack/util/signals.h"

extern char** environ;

namespace llctrack {
namespace {

// Waits for `pid`; on a stop request terminates it (SIGTERM, then SIGKILL).
int WaitPolling(pid_t pid, bool* stopped) {
  using Clock = std::chrono::steady_clock;
  Clock::time_point terminated_at{};
  for (;;) {
    int status = 0;
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) return status;
    if (done < 0 && errno != EINTR) return status;
    if (StopRequested()) {
      if (!*stopped) {
        *stopped = true;
        terminated_at = Clock::now();
        ::kill(pid, SIGTERM);
      } else if (Clock::now() - terminated_at > std::chrono::seconds(5)) {
        ::kill(pid, SIGKILL);
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

}  // namespace

std::string ProcessResult::Describe() const {
  if (stopped) return "stopped";
  if (signal != 0) {
    return "killed by signal " + std::to_string(signal) + " (" + ::strsignal(signal) + ")";
  }
  return "exit code " + std::to_string(exit_code);
}

ProcessResult RunProcess(const std::vector<std::string>& argv,
                         const std::filesystem::path& log_path) {
  LLCTRACK_CHECK(!argv.empty());
  const int log_fd = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (log_fd < 0)
    ThrowFileError(log_path.string(), std::string("cannot open: ") + ::strerror(errno));
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, log_fd, STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, log_fd, STDERR_FILENO);
  std::vector<char*> args;
  for (const std::string& arg : argv) args.push_back(const_cast<char*>(arg.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int spawn_error =
      ::posix_spawn(&pid, argv[0].c_str(), &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(log_fd);
  if (spawn_error != 0) {
    ThrowFileError(argv[0], std::string("cannot start: ") + ::strerror(spawn_error));
  }
  ProcessResult result;
  const int status = WaitPolling(pid, &result.stopped);
  if (WIFEXITED(status)) result.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) result.signal = WTERMSIG(status);
  return result;
}

std::filesystem::path CurrentExecutable() {
  return std::filesystem::read_symlink("/proc/self/exe");
}

}  // namespace llctrack
