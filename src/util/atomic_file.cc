#include "llctrack/util/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "llctrack/util/error.h"

namespace llctrack {
namespace fs = std::filesystem;

namespace {

// Unique within the process (counter) and across processes (pid).
fs::path TemporarySibling(const fs::path& path, const std::string& tag) {
  static std::atomic<unsigned> counter{0};
  const std::string name = "." + path.filename().string() + "." + tag + "-" +
                           std::to_string(::getpid()) + "-" + std::to_string(counter++);
  fs::path sibling = path.parent_path() / name;
  return sibling;
}

fs::path TemporaryFileFor(const fs::path& path) {
  fs::path tmp = TemporarySibling(path, "tmp");
  tmp += path.extension();  // writers such as cv::imwrite pick the format by extension
  return tmp;
}

void RenameOrThrow(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::rename(from, to, ec);
  if (ec) {
    const std::string why = ec.message();  // before remove_all resets ec
    fs::remove_all(from, ec);
    ThrowFileError(to.string(), "cannot move output into place: " + why);
  }
}

}  // namespace

void WriteFileAtomically(const fs::path& path, const std::string& contents) {
  WriteAtomicallyWith(path, [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) ThrowFileError(path.string(), "cannot write (folder missing or not writable)");
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.flush();
    if (!out) ThrowFileError(path.string(), "write failed (disk full?)");
  });
}

void WriteAtomicallyWith(const fs::path& path, const std::function<void(const fs::path&)>& write) {
  const fs::path tmp = TemporaryFileFor(path);
  try {
    write(tmp);
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
  if (!fs::exists(tmp)) ThrowFileError(path.string(), "the writer produced no file");
  RenameOrThrow(tmp, path);
}

StagedDirectory::StagedDirectory(fs::path destination) : destination_(std::move(destination)) {
  if (destination_.filename().empty()) destination_ = destination_.parent_path();
  const fs::path parent =
      destination_.parent_path().empty() ? fs::path(".") : destination_.parent_path();
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) ThrowFileError(parent.string(), "cannot create folder: " + ec.message());
  staging_ = TemporarySibling(parent / destination_.filename(), "staging");
  fs::create_directory(staging_, ec);
  if (ec) ThrowFileError(destination_.string(), "cannot create staging folder: " + ec.message());
}

StagedDirectory::~StagedDirectory() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
}

void StagedDirectory::Commit() {
  std::error_code ec;
  if (fs::exists(destination_)) {
    // Move the old folder aside first so the swap leaves no mixed state.
    const fs::path old = TemporarySibling(destination_, "old");
    fs::rename(destination_, old, ec);
    if (ec)
      ThrowFileError(destination_.string(), "cannot replace existing output: " + ec.message());
    fs::rename(staging_, destination_, ec);
    if (ec) {
      const std::string why = ec.message();
      fs::rename(old, destination_, ec);  // the previous output back in place
      ThrowFileError(destination_.string(), "cannot move output into place: " + why);
    }
    fs::remove_all(old, ec);
  } else {
    RenameOrThrow(staging_, destination_);
  }
  committed_ = true;
}

std::string ReadFileToString(const fs::path& path) {
  std::error_code ec;
  // An ifstream opens a folder, and reads it as an empty file.
  if (fs::is_directory(path, ec)) ThrowFileError(path.string(), "is a folder, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowFileError(path.string(), std::string("cannot open: ") + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace llctrack
