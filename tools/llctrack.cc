// llctrack: monocular 3-D tracking of walking people with a coordinated
// mixture of factor analyzers (Li, Yang, Sclaroff, Tian).
#include <cstdio>
#include <exception>
#include <string>

#include "commands.h"
#include "llctrack/util/build_info.h"
#include "llctrack/util/error.h"
#include "llctrack/util/signals.h"
#include "llctrack/util/video_io.h"

namespace {

// "llctrack: error: MESSAGE" on a line of its own, the message on one line.
int ReportError(const char* message) {
  std::string line = message;
  for (char& c : line) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  llctrack::tools::EndProgress();
  std::fprintf(stderr, "llctrack: error: %s\n", line.c_str());
  return llctrack::kUserErrorExitCode;
}

}  // namespace

int main(int argc, char** argv) {
  llctrack::QuietFfmpegLogging();  // the commands report unreadable videos themselves
  CLI::App app{
      "llctrack: track the 3-D pose of a walking person from one calibrated camera.\n"
      "Learn a latent walking model from motion capture, synthesise test videos,\n"
      "track with a multiple hypothesis tracker in the latent space, and evaluate."};
  app.require_subcommand(1);
  const llctrack::BuildInfo& build = llctrack::CurrentBuild();
  app.set_version_flag("--version", "llctrack " + build.version + " (commit " + build.commit +
                                        (build.dirty ? ", with uncommitted changes" : "") + ")");
  llctrack::tools::AddLearnCommand(app);
  llctrack::tools::AddEvalCommand(app);
  llctrack::tools::AddExperimentCommand(app);
  llctrack::tools::AddExperimentRunCommand(app);
  llctrack::tools::AddOverlayCommand(app);
  llctrack::tools::AddSynthCommand(app);
  llctrack::tools::AddLikelihoodCompareCommand(app);
  llctrack::tools::AddTrackCommand(app);
  llctrack::tools::AddCameraImportCommand(app);
  llctrack::tools::AddBackgroundCommand(app);

  // An option given an empty value ("--camera ''", an unset shell variable)
  // would read as one not given, or as a file named "": refused for every
  // command before its work.
  for (CLI::App* command : app.get_subcommands([](CLI::App*) { return true; })) {
    command->parse_complete_callback([command] {
      for (const CLI::Option* option : command->get_options()) {
        if (!option->nonpositional() || option->count() == 0) continue;
        for (const std::string& value : option->results()) {
          if (value.empty()) {
            throw llctrack::Error(option->get_name() +
                                  ": empty value (give a value, or leave the option out)");
          }
        }
      }
    });
  }

  llctrack::InstallTerminationHandlers();
  // CLI11 would only say "A subcommand is required" for a misspelt one.
  if (argc >= 2 && argv[1][0] != '-') {
    try {
      app.get_subcommand(argv[1]);
    } catch (const CLI::OptionNotFound&) {
      std::string known;
      for (const CLI::App* command : app.get_subcommands([](CLI::App*) { return true; }))
        known += (known.empty() ? "" : ", ") + command->get_name();
      return ReportError(
          ("unknown command '" + std::string(argv[1]) + "' (" + known + ")").c_str());
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // One line like every other user error (CLI11's own exit() adds a second).
    return ReportError(e.what());
  } catch (const llctrack::tools::CommandFailed& e) {
    ReportError(e.what());
    return 1;
  } catch (const llctrack::Error& e) {
    return ReportError(e.what());
  } catch (const std::exception& e) {
    return ReportError(e.what());
  }
  return 0;
}
