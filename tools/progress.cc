// Progress lines on stderr (commands.h, ShowProgress).
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>

#include "commands.h"

namespace llctrack::tools {
namespace {

// A log's progress line at most this often, seconds.
constexpr double kLogIntervalS = 5.0;

// What this process has drawn so far (the command line runs one command).
struct ProgressState {
  bool line_open = false;  // a line drawn in place, not yet ended
  bool logged = false;     // a log line written
  std::chrono::steady_clock::time_point last_log;
};

ProgressState& State() {
  static ProgressState state;
  return state;
}

bool StderrIsTerminal() {
  static const bool terminal = isatty(fileno(stderr)) == 1;
  return terminal;
}

}  // namespace

void ShowProgress(const std::string& text, bool last) {
  ProgressState& state = State();
  if (StderrIsTerminal()) {
    std::fprintf(stderr, "\r%s", text.c_str());
    state.line_open = true;
    if (last) EndProgress();
    return;
  }
  const auto now = std::chrono::steady_clock::now();
  if (!last && state.logged &&
      std::chrono::duration<double>(now - state.last_log).count() < kLogIntervalS) {
    return;
  }
  std::fprintf(stderr, "%s\n", text.c_str());
  state.logged = true;
  state.last_log = now;
}

void EndProgress() {
  ProgressState& state = State();
  if (state.line_open) std::fputc('\n', stderr);
  state.line_open = false;
}

}  // namespace llctrack::tools
