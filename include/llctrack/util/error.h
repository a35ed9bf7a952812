// Errors in llctrack come in two kinds, kept apart on purpose:
//
//  * llctrack::Error — bad user input (a file, a flag, a format). It carries a
//    one-line message naming the file, the position (line/column when there is
//    one) and the problem. The CLI catches it at the top, prints the message on
//    one line and exits with code 2 (kUserErrorExitCode).
//  * LLCTRACK_CHECK — a broken internal invariant, i.e. a bug. It aborts with
//    file:line, because no caller can recover from it.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace llctrack {

inline constexpr int kUserErrorExitCode = 2;

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// "path: problem" — for errors that concern a whole file.
[[noreturn]] void ThrowFileError(const std::string& path, const std::string& problem);

// "path:line: problem" (line is 1-based) — for parse errors.
[[noreturn]] void ThrowParseError(const std::string& path, int line, const std::string& problem);

// "path:line:column: problem" (both 1-based).
[[noreturn]] void ThrowParseError(const std::string& path, int line, int column,
                                  const std::string& problem);

namespace internal {
[[noreturn]] void CheckFailed(const char* file, int line, const char* condition,
                              const std::string& message);
}  // namespace internal

}  // namespace llctrack

// LLCTRACK_CHECK(cond) << "extra context"; aborts when cond is false.
#define LLCTRACK_CHECK(condition) \
  if (condition) {                \
  } else                          \
    ::llctrack::internal::CheckMessage(__FILE__, __LINE__, #condition).stream()

namespace llctrack::internal {
class CheckMessage {
 public:
  CheckMessage(const char* file, int line, const char* condition)
      : file_(file), line_(line), condition_(condition) {}
  [[noreturn]] ~CheckMessage() { CheckFailed(file_, line_, condition_, stream_.str()); }
  std::ostringstream& stream() { return stream_; }

 private:
  const char* file_;
  int line_;
  const char* condition_;
  std::ostringstream stream_;
};
}  // namespace llctrack::internal
