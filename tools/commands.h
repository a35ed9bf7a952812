// Each subcommand of the `llctrack` executable lives in tools/<name>_command.cc
// and is added to the app by one Add*Command function. Commands parse flags
// and call the library; no algorithm lives here. They report user errors by
// throwing llctrack::Error, which main() turns into one line and exit code 2.
#pragma once

#include <CLI/CLI.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace llctrack::tools {

void AddBackgroundCommand(CLI::App& app);
void AddCameraImportCommand(CLI::App& app);
void AddEvalCommand(CLI::App& app);
void AddExperimentCommand(CLI::App& app);
void AddExperimentRunCommand(CLI::App& app);
void AddLearnCommand(CLI::App& app);
void AddOverlayCommand(CLI::App& app);
void AddSynthCommand(CLI::App& app);
void AddLikelihoodCompareCommand(CLI::App& app);
void AddTrackCommand(CLI::App& app);

// Throws llctrack::Error "<flag>: ..." unless `words` are flags `llctrack
// learn` accepts (in range), other than the inputs and outputs (--mocap,
// --out, --validate, --report, --latent-plot, --latent-csv) a command that
// runs learn sets itself.
void CheckLearnArguments(const std::vector<std::string>& words, const std::string& flag);

// Throws llctrack::Error "<what>: ..." unless `words` form a command line
// `llctrack track` parses: its required flags, no unknown ones, every value
// in range (files are not opened).
void CheckTrackArguments(const std::vector<std::string>& words, const std::string& what);

// Thrown by a command whose work failed although its input was good (an
// experiment with failed runs): main() prints the one line and exits 1.
class CommandFailed : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Progress on stderr. On a terminal `text` (one line, no newline) redraws the
// progress line in place; otherwise (a log file, a pipe) it is written as a
// line of its own, at most one every few seconds, and always when `last`, so
// that logs stay readable.
void ShowProgress(const std::string& text, bool last = false);
// Ends a progress line drawn in place, if one is open (before other output,
// an error's included).
void EndProgress();

}  // namespace llctrack::tools
