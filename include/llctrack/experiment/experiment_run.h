// One (clip, camera, method) run of an experiment (experiment/experiment.h):
// `llctrack track` as a child process, then the 15-marker score of its
// markers.csv against the clip's truth, into
//   <experiment>/runs/<clip>/<camera>/<method>/
//       track/      the track's output
//       log.txt     the track's stdout and stderr
//       eval.json   the run's record (ExperimentRun::ToJson) when it succeeded,
//       failed.json or the same with "ok": false and the error when it failed.
//       run.json    the track arguments it ran with ({"track_args": [...]})
// The folder is filled under a temporary name beside it and renamed into
// place at the end (util/atomic_file.h, StagedDirectory): a run folder is
// complete or absent, whoever writes it. `llctrack experiment` runs these on
// its own threads; `llctrack experiment-run` runs one, as a line of a plan
// written by `llctrack experiment --plan` (docs/EXPERIMENT.md, "Plans").
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "llctrack/experiment/experiment.h"

namespace llctrack {

struct ExperimentRunSpec {
  std::filesystem::path experiment;  // the experiment's output folder
  std::string clip, camera, method;  // folder names under clips/ and runs/
  // track's flags, without --out (added: the run's track/) and --threads.
  std::vector<std::string> track_args;
  int threads = 1;         // track's --threads, >= 1
  std::string executable;  // the llctrack binary

  std::filesystem::path RunDir() const { return experiment / "runs" / clip / camera / method; }
  std::filesystem::path ClipDir() const { return experiment / "clips" / clip; }
  // "<clip>/<camera>/<method>".
  std::string Name() const { return clip + "/" + camera + "/" + method; }
};

// The spec with the files its track arguments name (--model, --video,
// --camera, --background, --subject, --init, --skeleton) as absolute paths
// (extra_track_args may name one relative to the working folder).
ExperimentRunSpec WithAbsolutePaths(ExperimentRunSpec spec);

// The run's identity file in its folder (see above).
inline constexpr const char* kRunIdentityFile = "run.json";

// The record of a finished run (its eval.json), resumed = true; false when
// the run has no eval.json. Throws llctrack::Error naming the file when it is
// malformed, or run.json when the run ran with other track arguments than
// the spec's (a folder without run.json, of an older llctrack, resumes).
bool ReadFinishedRun(const ExperimentRunSpec& spec, ExperimentRun* run);

// Tracks and scores the run into its folder (see above) unless it is
// finished already (then its record, resumed). Returns false, leaving no
// folder behind, when a stop was requested (util/signals.h) while the track
// ran; otherwise the record, which says whether the run succeeded. Throws
// llctrack::Error when the folder cannot be written or track cannot start.
bool TrackAndScoreRun(const ExperimentRunSpec& spec, ExperimentRun* run);

// One line of a plan, for a POSIX shell:
//   'EXE' experiment-run --out 'EXPERIMENT' --run 'CLIP/CAMERA/METHOD' -- 'TRACK_ARG'...
// every word quoted (ShellQuote), the paths as in `spec` (absolute when it
// is); no threads (experiment-run takes them from LLCTRACK_THREADS, else 1,
// on the machine that runs the line). Throws llctrack::Error
// for a word holding a newline or a NUL, which no plan line can carry.
std::string PlanLine(const ExperimentRunSpec& spec);

// `word` quoted for a POSIX shell: in single quotes, each ' as '\''; words
// of only letters, digits and -_./:=,+@% stay as they are.
std::string ShellQuote(const std::string& word);

}  // namespace llctrack
