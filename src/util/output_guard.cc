#include "llctrack/util/output_guard.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "llctrack/util/error.h"

namespace llctrack {
namespace fs = std::filesystem;
namespace {

// Absolute, with symbolic links and "." / ".." resolved as far as the path
// exists, and no trailing separator.
fs::path Normalize(const fs::path& path) {
  std::error_code ec;
  fs::path normal = fs::weakly_canonical(fs::absolute(path, ec), ec);
  if (ec) normal = fs::absolute(path).lexically_normal();
  if (normal.has_parent_path() && normal.filename().empty()) normal = normal.parent_path();
  return normal;
}

// True when `inner` is `outer` or lies inside it (both normalised).
bool IsWithin(const fs::path& inner, const fs::path& outer) {
  auto i = inner.begin();
  for (auto o = outer.begin(); o != outer.end(); ++o, ++i) {
    if (i == inner.end() || *i != *o) return false;
  }
  return true;
}

std::string Quoted(const std::string& flag, const fs::path& path) {
  return flag + " " + path.string();
}

// The pid written in a lock file, or "?".
std::string LockOwner(int fd) {
  char buffer[32] = {};
  const ssize_t n = ::pread(fd, buffer, sizeof(buffer) - 1, 0);
  std::string text = n > 0 ? std::string(buffer, static_cast<size_t>(n)) : std::string();
  text.erase(std::remove(text.begin(), text.end(), '\n'), text.end());
  return text.empty() ? "?" : text;
}

}  // namespace

std::string OutputMarkerName(const std::string& command) { return ".llctrack-" + command; }

void WriteOutputMarker(const fs::path& folder, const std::string& command) {
  const fs::path marker = folder / OutputMarkerName(command);
  const int fd = ::open(marker.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) ThrowFileError(marker.string(), std::string("cannot write: ") + std::strerror(errno));
  ::close(fd);
}

OutputGuard::OutputGuard(std::string command, std::vector<GuardedInput> inputs)
    : command_(std::move(command)) {
  for (GuardedInput& input : inputs) {
    if (input.path.empty()) continue;
    input.path = Normalize(input.path);
    inputs_.push_back(std::move(input));
  }
}

OutputGuard::~OutputGuard() {
  for (const Lock& lock : locks_) {
    ::unlink(lock.path.c_str());  // while held: a waiting opener re-checks the inode
    ::close(lock.fd);
  }
  std::error_code ec;
  for (auto it = created_folders_.rbegin(); it != created_folders_.rend(); ++it) {
    if (fs::is_empty(*it, ec)) fs::remove(*it, ec);
  }
}

void OutputGuard::CheckNotAnInput(const std::string& flag, const fs::path& path,
                                  bool folder) const {
  for (const GuardedInput& input : inputs_) {
    if (input.path == path) {
      throw Error(Quoted(flag, path) + ": is also the input " + input.flag +
                  "; it would be overwritten (choose another " + flag + ")");
    }
    if (folder && IsWithin(input.path, path)) {
      throw Error(Quoted(flag, path) + ": holds the input " + input.flag + " (" +
                  input.path.string() + "), which would be lost (choose another " + flag + ")");
    }
  }
  for (const fs::path& output : outputs_) {
    if (IsWithin(output, path) || IsWithin(path, output)) {
      throw Error(Quoted(flag, path) + ": overlaps another output of this command (" +
                  output.string() + ")");
    }
  }
}

void OutputGuard::AddFile(const std::string& flag, const fs::path& given) {
  if (given.empty()) return;
  const fs::path path = Normalize(given);
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (fs::is_directory(status)) {
    throw Error(Quoted(flag, given) + ": is a folder; give the name of a file to write");
  }
  if (fs::exists(status) && !fs::is_regular_file(status)) {
    throw Error(Quoted(flag, given) + ": exists and is not a regular file");
  }
  CheckNotAnInput(flag, path, /*folder=*/false);
  const fs::path parent = path.parent_path();
  if (!fs::is_directory(parent, ec)) {
    throw Error(Quoted(flag, given) + ": its folder " + parent.string() + " does not exist");
  }
  if (::access(parent.c_str(), W_OK) != 0) {
    throw Error(Quoted(flag, given) + ": its folder " + parent.string() + " is not writable");
  }
  TakeLock(flag, path);
  outputs_.push_back(path);
}

void OutputGuard::AddFolder(const std::string& flag, const fs::path& given,
                            const std::vector<std::string>& legacy_signatures) {
  if (given.empty()) return;
  const fs::path path = Normalize(given);
  if (path == path.root_path()) throw Error(Quoted(flag, given) + ": cannot write to the root");
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (fs::exists(status) && !fs::is_directory(status)) {
    throw Error(Quoted(flag, given) +
                ": is an existing file, not a folder; it would be replaced (choose another " +
                flag + ")");
  }
  CheckNotAnInput(flag, path, /*folder=*/true);
  if (fs::is_directory(status) && !fs::is_empty(path, ec)) {
    bool previous_output = fs::exists(path / OutputMarkerName(command_), ec);
    for (const std::string& signature : legacy_signatures) {
      previous_output = previous_output || fs::exists(path / signature, ec);
    }
    if (!previous_output) {
      throw Error(Quoted(flag, given) + ": is a folder that is not an output of llctrack " +
                  command_ + " (no " + OutputMarkerName(command_) +
                  " in it) and is not empty; its contents would be lost (choose another " + flag +
                  " or an empty folder)");
    }
  }
  // The folders above it: an existing file on the way is an error now, not
  // after the work; missing ones are made (and removed again when unused).
  std::vector<fs::path> missing;
  for (fs::path up = path.parent_path(); !up.empty(); up = up.parent_path()) {
    const fs::file_status up_status = fs::status(up, ec);
    if (fs::is_directory(up_status)) break;
    if (fs::exists(up_status)) {
      throw Error(Quoted(flag, given) + ": " + up.string() + " is a file, not a folder");
    }
    missing.push_back(up);
    if (up == up.parent_path()) break;
  }
  for (auto it = missing.rbegin(); it != missing.rend(); ++it) {
    fs::create_directory(*it, ec);
    if (ec)
      throw Error(Quoted(flag, given) + ": cannot create " + it->string() + ": " + ec.message());
    created_folders_.push_back(*it);
  }
  if (::access(path.parent_path().c_str(), W_OK) != 0) {
    throw Error(Quoted(flag, given) + ": its folder " + path.parent_path().string() +
                " is not writable");
  }
  TakeLock(flag, path);
  outputs_.push_back(path);
}

void OutputGuard::TakeLock(const std::string& flag, const fs::path& path) {
  const fs::path lock_path =
      path.parent_path() / ("." + path.filename().string() + ".llctrack-lock");
  for (;;) {
    const int fd = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) {
      throw Error(Quoted(flag, path) + ": cannot create its lock file " + lock_path.string() +
                  ": " + std::strerror(errno));
    }
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int error = errno;
      const std::string owner = LockOwner(fd);
      ::close(fd);
      if (error == EWOULDBLOCK) {
        throw Error(Quoted(flag, path) + ": another llctrack (pid " + owner +
                    ") is writing it now (lock " + lock_path.filename().string() + ")");
      }
      throw Error(Quoted(flag, path) + ": cannot lock " + lock_path.string() + ": " +
                  std::strerror(error));
    }
    // The owner before us may have removed the file between our open and
    // our flock: then we hold a lock on a name nobody else sees; retry.
    struct stat held {
    }, named{};
    if (::fstat(fd, &held) != 0 || ::stat(lock_path.c_str(), &named) != 0 ||
        held.st_ino != named.st_ino || held.st_dev != named.st_dev) {
      ::close(fd);
      continue;
    }
    const std::string pid = std::to_string(::getpid()) + "\n";
    if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, pid.data(), pid.size(), 0) < 0) {
      // The pid is only for the message of a concurrent run; the lock holds.
    }
    locks_.push_back({lock_path, fd});
    return;
  }
}

}  // namespace llctrack
