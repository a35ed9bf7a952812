#include "llctrack/util/signals.h"

#include <unistd.h>

#include <csignal>

#include "llctrack/util/error.h"

namespace llctrack {
namespace {
volatile std::sig_atomic_t g_stop_requested = 0;  // the one process-wide flag a signal may set

extern "C" void OnTerminationSignal(int signal_number) {
  if (g_stop_requested) _exit(128 + signal_number);
  g_stop_requested = 1;
}
}  // namespace

void InstallTerminationHandlers() {
  struct sigaction action {};
  action.sa_handler = OnTerminationSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

bool StopRequested() { return g_stop_requested != 0; }

void ThrowIfStopRequested() {
  if (StopRequested()) throw Error("interrupted by signal; no partial outputs were kept");
}

}  // namespace llctrack
