// Cooperative handling of SIGINT/SIGTERM.
//
// Outputs are written atomically (util/atomic_file.h), so a killed run never
// leaves a partial file. Long loops additionally poll StopRequested() so they
// can stop between frames and let StagedDirectory destructors clean up; the
// handler itself only sets a flag (async-signal-safe). A second signal exits
// at once.
#pragma once

namespace llctrack {

void InstallTerminationHandlers();
bool StopRequested();
// Throws llctrack::Error("interrupted") when a stop was requested.
void ThrowIfStopRequested();

}  // namespace llctrack
