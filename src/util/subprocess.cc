#include "llctrack/util/subprocess.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <thread>

#include "llctrack/util/atomic_file.h"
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
  std::vector<char*> args;
  for (const std::string& arg : argv) args.push_back(const_cast<char*>(arg.c_str()));
  args.push_back(nullptr);
  const pid_t parent = ::getpid();
  int error_pipe[2];
  if (::pipe2(error_pipe, O_CLOEXEC) != 0) {
    ::close(log_fd);
    ThrowFileError(argv[0], std::string("cannot start: ") + ::strerror(errno));
  }
  const pid_t pid = ::fork();
  if (pid == 0) {
    // Only async-signal-safe calls until exec. The child gets SIGTERM when
    // the thread that started it dies, even by SIGKILL, so no child outlives
    // the run that waits for it; SIGTERM lets it remove its staging folder.
    ::close(error_pipe[0]);
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(127);  // the parent died before prctl
    ::dup2(log_fd, STDOUT_FILENO);
    ::dup2(log_fd, STDERR_FILENO);
    ::execve(argv[0].c_str(), args.data(), environ);
    const int exec_error = errno;
    (void)!::write(error_pipe[1], &exec_error, sizeof(exec_error));
    ::_exit(127);
  }
  const int fork_error = errno;
  ::close(error_pipe[1]);
  ::close(log_fd);
  if (pid < 0) {
    ::close(error_pipe[0]);
    ThrowFileError(argv[0], std::string("cannot start: ") + ::strerror(fork_error));
  }
  int exec_error = 0;
  ssize_t n;
  do {
    n = ::read(error_pipe[0], &exec_error, sizeof(exec_error));
  } while (n < 0 && errno == EINTR);
  ::close(error_pipe[0]);
  if (n == static_cast<ssize_t>(sizeof(exec_error))) {
    ::waitpid(pid, nullptr, 0);
    ThrowFileError(argv[0], std::string("cannot start: ") + ::strerror(exec_error));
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

std::filesystem::path CopyExecutable(const std::filesystem::path& executable,
                                     const std::filesystem::path& destination) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(destination.parent_path(), ec);
  if (ec) ThrowFileError(destination.parent_path().string(), "cannot create: " + ec.message());
  WriteAtomicallyWith(destination, [&](const fs::path& tmp) {
    std::error_code copy_error;
    if (!fs::copy_file(executable, tmp, fs::copy_options::overwrite_existing, copy_error)) {
      ThrowFileError(executable.string(),
                     "cannot copy to " + destination.string() + ": " + copy_error.message());
    }
    fs::permissions(tmp, fs::perms(0755), copy_error);
    if (copy_error) {
      ThrowFileError(destination.string(), "cannot make executable: " + copy_error.message());
    }
  });
  return destination;
}

}  // namespace llctrack
